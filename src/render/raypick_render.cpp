// raypick-render: an ID image of a glTF scene, made by calling rp_pick_grid over every pixel centre, and
// optionally a depth image. The visual check a person can run on their own file.
//
//   raypick-render SCENE.gltf|.glb --output ids.png [--depth depth.png] [--size WxH]
//                  [--camera N | --eye x,y,z --target x,y,z] [--fov DEG]
//
// The camera is the file's glTF camera N (default 0) where the file has one, else a view framing
// the scene's bounds (or --eye/--target). Only raypick's public API (the scene and its bounds),
// tinygltf for the file's cameras, stb_image_write for the PNGs.
#include "gltf/tinygltf_config.hpp"

#include <raypick/raypick.h>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <tiny_gltf.h>

#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STBI_WRITE_NO_STDIO_FAILURE_MESSAGES
#include <stb/stb_image_write.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <set>
#include <string>
#include <vector>

namespace {

struct Options {
  std::string scene, output, depth;
  int width = 960, height = 540;
  int camera = -1;  // -1: camera 0 if there is one
  bool eye_given = false, target_given = false;
  glm::vec3 eye{0}, target{0};
  float fov = 60.0f;
  bool fov_given = false;
};

int usage(const char* why) {
  std::fprintf(stderr,
               "raypick-render: %s\n"
               "usage: raypick-render SCENE.gltf|.glb --output ids.png [--depth depth.png] [--size WxH]\n"
               "                      [--camera N | --eye x,y,z --target x,y,z] [--fov DEG]\n",
               why);
  return 2;
}

bool parse_vec3(const char* text, glm::vec3& out) {
  return std::sscanf(text, "%f,%f,%f", &out.x, &out.y, &out.z) == 3 && std::isfinite(out.x + out.y + out.z);
}

// The world matrix of every node of the default scene (identity for nodes not in it).
std::vector<glm::dmat4> world_matrices(const tinygltf::Model& model) {
  std::vector<glm::dmat4> world(model.nodes.size(), glm::dmat4(1.0));
  std::vector<int> seen(model.nodes.size(), 0);
  auto local = [&](const tinygltf::Node& node) {
    if (node.matrix.size() == 16) return glm::make_mat4(node.matrix.data());
    glm::dmat4 m(1.0);
    if (node.translation.size() == 3) m = glm::translate(m, glm::make_vec3(node.translation.data()));
    if (node.rotation.size() == 4)
      m *= glm::mat4_cast(glm::dquat(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]));
    if (node.scale.size() == 3) m = glm::scale(m, glm::make_vec3(node.scale.data()));
    return m;
  };
  std::vector<std::pair<int, glm::dmat4>> stack;
  const int scene = model.defaultScene >= 0 ? model.defaultScene : 0;
  if (scene < int(model.scenes.size()))
    for (int root : model.scenes[size_t(scene)].nodes) stack.push_back({root, glm::dmat4(1.0)});
  while (!stack.empty()) {
    const auto [index, parent] = stack.back();
    stack.pop_back();
    if (index < 0 || size_t(index) >= model.nodes.size() || seen[size_t(index)]++)
      continue;  // raypick checks the graph
    world[size_t(index)] = parent * local(model.nodes[size_t(index)]);
    for (int child : model.nodes[size_t(index)].children) stack.push_back({child, world[size_t(index)]});
  }
  return world;
}

// The box around everything the library loaded (compressed geometry included), from its
// nodes' ids: base_id 0 + node index; nodes the scene does not reach leave gaps.
bool scene_bounds(rp_scene scene, size_t node_count, glm::dvec3& lo, glm::dvec3& hi) {
  lo = glm::dvec3(INFINITY);
  hi = glm::dvec3(-INFINITY);
  size_t found = 0;
  for (rp_id id = 0; found < node_count && id != RP_INVALID_ID; ++id) {
    if (!rp_scene_contains(scene, id)) continue;
    ++found;
    float min[3], max[3];
    if (rp_scene_bounds(scene, id, min, max) != RP_OK || !(min[0] <= max[0])) continue;
    lo = glm::min(lo, glm::dvec3(min[0], min[1], min[2]));
    hi = glm::max(hi, glm::dvec3(max[0], max[1], max[2]));
  }
  return lo.x <= hi.x;
}

// Images are not decoded: only the cameras are read here, as the library reads the file.
bool skip_image(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
  return true;
}

// A stable colour per id: the id's bits mixed into a hue, bright and saturated.
void id_colour(rp_id id, float rgb[3]) {
  uint64_t h = (id + 0x632BE59BD9B4E019ull) * 0x9E3779B97F4A7C15ull;  // id 0 is no special case
  h ^= h >> 31;
  h *= 0xBF58476D1CE4E5B9ull;
  h ^= h >> 29;
  const float hue = float(h % 3600) / 600.0f;  // 0..6
  const float x = 1.0f - std::fabs(std::fmod(hue, 2.0f) - 1.0f);
  const int sector = int(hue) % 6;
  const float r[6] = {1, x, 0, 0, x, 1}, g[6] = {x, 1, 1, x, 0, 0}, b[6] = {0, 0, x, 1, 1, x};
  const float lift = 0.25f + 0.15f * float((h >> 20) % 4) / 3.0f;  // some lightness apart for like hues
  rgb[0] = lift + (1 - lift) * r[sector];
  rgb[1] = lift + (1 - lift) * g[sector];
  rgb[2] = lift + (1 - lift) * b[sector];
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--output" && has_value) {
      o.output = argv[++i];
    } else if (arg == "--depth" && has_value) {
      o.depth = argv[++i];
    } else if (arg == "--size" && has_value) {
      if (std::sscanf(argv[++i], "%dx%d", &o.width, &o.height) != 2 || o.width < 1 || o.height < 1 || o.width > 16384 ||
          o.height > 16384)
        return usage("--size must be WxH, each 1 to 16384");
    } else if (arg == "--camera" && has_value) {
      o.camera = std::atoi(argv[++i]);
      if (o.camera < 0) return usage("--camera must be a camera index >= 0");
    } else if (arg == "--eye" && has_value) {
      if (!parse_vec3(argv[++i], o.eye)) return usage("--eye must be x,y,z");
      o.eye_given = true;
    } else if (arg == "--target" && has_value) {
      if (!parse_vec3(argv[++i], o.target)) return usage("--target must be x,y,z");
      o.target_given = true;
    } else if (arg == "--fov" && has_value) {
      o.fov = float(std::atof(argv[++i]));
      o.fov_given = true;
      if (!(o.fov > 0 && o.fov < 180)) return usage("--fov must be between 0 and 180 degrees");
    } else if (!arg.empty() && arg[0] != '-' && o.scene.empty()) {
      o.scene = arg;
    } else {
      return usage(("unknown or incomplete argument " + arg).c_str());
    }
  }
  if (o.scene.empty() || o.output.empty()) return usage("a scene file and --output are required");
  if (o.eye_given != o.target_given) return usage("--eye and --target go together");
  if (o.eye_given && o.camera >= 0) return usage("--camera and --eye/--target exclude each other");

  rp_context context = nullptr;
  rp_scene scene = nullptr;
  rp_gltf_info info;
  if (rp_context_create(nullptr, &context) != RP_OK || rp_scene_create(context, &scene) != RP_OK ||
      rp_scene_add_gltf(scene, o.scene.c_str(), nullptr, &info) != RP_OK || rp_scene_commit(scene) != RP_OK) {
    std::fprintf(stderr, "raypick-render: %s\n", rp_last_error());
    rp_scene_destroy(scene);
    rp_context_destroy(context);
    return 1;
  }

  // The file again, for its cameras (raypick has checked and loaded it already), read with the
  // library's image policy; a file tinygltf alone cannot read (compressed geometry without
  // fallback data) is framed by its bounds unless a camera was asked for.
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(skip_image, nullptr);
  std::string error, warning;
  const bool binary = o.scene.size() > 4 && o.scene.compare(o.scene.size() - 4, 4, ".glb") == 0;
  if (!(binary ? loader.LoadBinaryFromFile(&model, &error, &warning, o.scene)
               : loader.LoadASCIIFromFile(&model, &error, &warning, o.scene))) {
    model = tinygltf::Model();
    while (!error.empty() && error.back() == '\n') error.pop_back();
    if (o.camera >= 0) {
      std::fprintf(stderr, "raypick-render: cannot read the cameras of %s: %s\n", o.scene.c_str(), error.c_str());
      rp_scene_destroy(scene);
      rp_context_destroy(context);
      return 1;
    }
    if (!o.eye_given)
      std::fprintf(stderr, "raypick-render: cannot read the cameras of %s (%s); framing its bounds\n",
                   o.scene.c_str(), error.c_str());
  }
  const std::vector<glm::dmat4> world = world_matrices(model);
  const float aspect = float(o.width) / float(o.height);
  glm::mat4 view, projection;
  int camera_node = -1;
  if (!o.eye_given) {
    const int wanted = o.camera >= 0 ? o.camera : 0;
    for (size_t n = 0; n < model.nodes.size() && camera_node < 0; ++n)
      if (model.nodes[n].camera == wanted) camera_node = int(n);
    if (o.camera >= 0 && (camera_node < 0 || size_t(wanted) >= model.cameras.size())) {
      std::fprintf(stderr, "raypick-render: the file has no camera %d placed by a node\n", wanted);
      rp_scene_destroy(scene);
      rp_context_destroy(context);
      return 1;
    }
  }
  const tinygltf::Camera* gltf_camera =
      camera_node >= 0 ? &model.cameras[size_t(model.nodes[size_t(camera_node)].camera)] : nullptr;
  if (gltf_camera) {
    view = glm::mat4(glm::inverse(world[size_t(camera_node)]));
    if (gltf_camera->type == "orthographic") {
      const auto& c = gltf_camera->orthographic;
      const float ymag = float(c.ymag), xmag = ymag * aspect;  // the image's aspect, not the file's
      projection = glm::ortho(-xmag, xmag, -ymag, ymag, float(c.znear), float(c.zfar));
    } else {
      const auto& c = gltf_camera->perspective;
      const float fov = o.fov_given ? glm::radians(o.fov) : float(c.yfov);
      const float znear = c.znear > 0 ? float(c.znear) : 0.01f;
      projection = c.zfar > c.znear ? glm::perspective(fov, aspect, znear, float(c.zfar))
                                    : glm::infinitePerspective(fov, aspect, znear);
    }
  } else {
    glm::dvec3 lo, hi;
    if (!scene_bounds(scene, info.node_count, lo, hi)) lo = glm::dvec3(-1), hi = glm::dvec3(1);  // nothing to hit
    const glm::vec3 centre((lo + hi) * 0.5);
    const float radius = std::max(float(glm::length(hi - lo)) * 0.5f, 1e-3f);
    const float fov = glm::radians(o.fov);
    glm::vec3 eye = o.eye, target = o.target;
    if (!o.eye_given) {  // from the front, above and to the right, far enough to hold the bounds
      target = centre;
      eye = centre + glm::normalize(glm::vec3(0.6f, 0.45f, 1.0f)) * (radius / std::sin(fov * 0.5f) * 1.05f);
    }
    const glm::vec3 forward = glm::normalize(target - eye);
    const glm::vec3 up = std::fabs(forward.y) > 0.99f ? glm::vec3(0, 0, -1) : glm::vec3(0, 1, 0);
    view = glm::lookAt(eye, target, up);
    const float distance = glm::length(target - eye);
    projection =
        glm::perspective(fov, aspect, std::max(distance - 2 * radius, distance * 1e-3f), distance + 2 * radius);
  }
  rp_camera camera;
  std::memcpy(camera.view, glm::value_ptr(view), sizeof camera.view);
  std::memcpy(camera.projection, glm::value_ptr(projection), sizeof camera.projection);
  camera.viewport[0] = camera.viewport[1] = 0;
  camera.viewport[2] = float(o.width);
  camera.viewport[3] = float(o.height);
  camera.flags = 0;

  const size_t pixels = size_t(o.width) * size_t(o.height);
  std::vector<rp_hit> hits(pixels);
  const rp_result picked = rp_pick_grid(scene, &camera, 0, 0, uint32_t(o.width), uint32_t(o.height), hits.data(), nullptr);
  if (picked != RP_OK) std::fprintf(stderr, "raypick-render: %s\n", rp_last_error());
  rp_scene_destroy(scene);
  rp_context_destroy(context);
  if (picked != RP_OK) return 1;
  std::vector<uint8_t> rgb(3 * pixels, 0), grey(pixels, 0);
  std::set<rp_id> visible;
  float nearest = INFINITY, farthest = 0;
  for (const rp_hit& h : hits)
    if (h.id != RP_INVALID_ID) nearest = std::min(nearest, h.distance), farthest = std::max(farthest, h.distance);
  for (size_t p = 0; p < pixels; ++p) {
    const rp_hit& h = hits[p];
    if (h.id == RP_INVALID_ID) continue;
    visible.insert(h.id);
    rp_ray ray;
    float facing = 1;
    const float x = float(p % size_t(o.width)) + 0.5f, y = float(p / size_t(o.width)) + 0.5f;
    if (rp_camera_ray(&camera, x, y, &ray) == RP_OK)  // the normal faces the ray
      facing = -(h.normal[0] * ray.direction[0] + h.normal[1] * ray.direction[1] + h.normal[2] * ray.direction[2]);
    const float shade = 0.45f + 0.55f * std::clamp(facing, 0.0f, 1.0f);
    float colour[3];
    id_colour(h.id, colour);
    for (int k = 0; k < 3; ++k) rgb[3 * p + size_t(k)] = uint8_t(std::lround(255.0f * colour[k] * shade));
    // Near is white, far a dark grey, so that the farthest hit still differs from the background.
    const float t = farthest > nearest ? (h.distance - nearest) / (farthest - nearest) : 0.0f;
    grey[p] = uint8_t(std::lround(255.0f - 200.0f * t));
  }
  if (!stbi_write_png(o.output.c_str(), o.width, o.height, 3, rgb.data(), o.width * 3)) {
    std::fprintf(stderr, "raypick-render: could not write %s\n", o.output.c_str());
    return 1;
  }
  if (!o.depth.empty() && !stbi_write_png(o.depth.c_str(), o.width, o.height, 1, grey.data(), o.width)) {
    std::fprintf(stderr, "raypick-render: could not write %s\n", o.depth.c_str());
    return 1;
  }
  std::printf("%zu distinct objects visible\n", visible.size());
  return 0;
}
