// raypick-render, run as a program on a glTF scene the test writes (a ground, six cubes, three
// pyramids and a camera): its ID image is coloured exactly where rp_pick_ids finds an object
// through the file's camera, its depth image grey there, and it counts the objects it saw.
#include "support.hpp"
#include "test_files.hpp"

#include <nlohmann/json.hpp>

#define STB_IMAGE_IMPLEMENTATION
#include <stb/stb_image.h>

#include <glm/gtc/quaternion.hpp>

#include <algorithm>
#include <filesystem>
#include <cstring>
#include <set>

using namespace rptest;

namespace {

// The camera's placement: at (0, 6, 14), turned down toward the origin.
const float kCameraPitch = -std::atan2(6.0f, 14.0f);

// Writes the demo scene; returns its node count with a mesh (each an object). textured: its
// meshes share a material with a PNG texture, as most real files have.
int write_demo(const std::string& path, bool with_camera = true, bool textured = false) {
  using nlohmann::json;
  std::string buffer;
  json accessors = json::array(), views = json::array(), meshes = json::array();
  auto add_mesh = [&](const std::vector<float>& v, const std::vector<uint16_t>& idx) {
    glm::vec3 lo(INFINITY), hi(-INFINITY);
    for (size_t i = 0; i < v.size(); i += 3) {
      lo = glm::min(lo, glm::vec3(v[i], v[i + 1], v[i + 2]));
      hi = glm::max(hi, glm::vec3(v[i], v[i + 1], v[i + 2]));
    }
    const size_t at = buffer.size();
    buffer.append(reinterpret_cast<const char*>(v.data()), v.size() * 4);
    views.push_back({{"buffer", 0}, {"byteOffset", at}, {"byteLength", v.size() * 4}});
    accessors.push_back({{"bufferView", views.size() - 1},
                         {"componentType", 5126},
                         {"count", v.size() / 3},
                         {"type", "VEC3"},
                         {"min", {lo.x, lo.y, lo.z}},
                         {"max", {hi.x, hi.y, hi.z}}});
    const size_t iat = buffer.size();
    buffer.append(reinterpret_cast<const char*>(idx.data()), idx.size() * 2);
    while (buffer.size() % 4) buffer.push_back(0);
    views.push_back({{"buffer", 0}, {"byteOffset", iat}, {"byteLength", idx.size() * 2}});
    accessors.push_back(
        {{"bufferView", views.size() - 1}, {"componentType", 5123}, {"count", idx.size()}, {"type", "SCALAR"}});
    json primitive = {{"attributes", {{"POSITION", accessors.size() - 2}}}, {"indices", accessors.size() - 1}};
    if (textured) primitive["material"] = 0;
    meshes.push_back({{"primitives", {primitive}}});
  };
  add_mesh({-10, 0, -10, 10, 0, -10, 10, 0, 10, -10, 0, 10}, {0, 2, 1, 0, 3, 2});  // ground, facing up
  std::vector<float> cube;
  for (int i = 0; i < 8; ++i)
    cube.insert(cube.end(), {i & 1 ? 0.5f : -0.5f, i & 2 ? 1.0f : 0.0f, i & 4 ? 0.5f : -0.5f});
  add_mesh(cube, {0, 2, 3, 0, 3, 1, 4, 5, 7, 4, 7, 6, 0, 1, 5, 0, 5, 4,
                  2, 6, 7, 2, 7, 3, 0, 4, 6, 0, 6, 2, 1, 3, 7, 1, 7, 5});
  add_mesh({-0.6f, 0, -0.6f, 0.6f, 0, -0.6f, 0.6f, 0, 0.6f, -0.6f, 0, 0.6f, 0, 1.6f, 0},
           {0, 1, 4, 1, 2, 4, 2, 3, 4, 3, 0, 4, 0, 2, 1, 0, 3, 2});
  json nodes = json::array();
  nodes.push_back({{"mesh", 0}});
  for (int i = 0; i < 6; ++i) {
    const float a = 6.2831853f * float(i) / 6.0f;
    const glm::quat q = glm::angleAxis(a, glm::vec3(0, 1, 0));
    nodes.push_back({{"mesh", 1},
                     {"translation", {5 * std::cos(a), 0, 5 * std::sin(a)}},
                     {"rotation", {q.x, q.y, q.z, q.w}},
                     {"scale", {1 + 0.2f * float(i), 1 + 0.3f * float(i % 3), 1}}});
  }
  for (int i = 0; i < 3; ++i)
    nodes.push_back({{"mesh", 2}, {"translation", {-2.0f + 2.0f * float(i), 0, -1.5f + float(i)}}});
  const glm::quat pitch = glm::angleAxis(kCameraPitch, glm::vec3(1, 0, 0));
  if (with_camera)
    nodes.push_back({{"camera", 0}, {"translation", {0, 6, 14}}, {"rotation", {pitch.x, pitch.y, pitch.z, pitch.w}}});
  json scene_nodes = json::array();
  for (size_t i = 0; i < nodes.size(); ++i) scene_nodes.push_back(i);
  const json file = {
      {"asset", {{"version", "2.0"}}},
      {"scene", 0},
      {"scenes", {{{"nodes", scene_nodes}}}},
      {"nodes", nodes},
      {"meshes", meshes},
      {"cameras", {{{"type", "perspective"}, {"perspective", {{"yfov", 0.8}, {"znear", 0.1}, {"zfar", 100.0}}}}}},
      {"accessors", accessors},
      {"bufferViews", views},
      {"buffers", {{{"byteLength", buffer.size()}, {"uri", data_uri(buffer)}}}}};
  json written = file;
  if (textured) {
    written["materials"] = {{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}};
    written["textures"] = {{{"source", 0}}};
    written["images"] = {{{"uri",
                           "data:image/png;base64,iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mP8z8BQDwAEhQ"
                           "GAhKmMIQAAAABJRU5ErkJggg=="}}};
  }
  write_file(path, written.dump());
  return 10;
}

// The program's output, stdout and stderr, after a newline (so that a line can be found whole).
std::string run(const std::string& arguments, int& status) {
  std::string output;
  status = run_command(std::string(RAYPICK_RENDER) + " " + arguments, output);
  return "\n" + output;
}

}  // namespace

TEST(RaypickRender, IdImageMatchesRpPickThroughTheFilesCamera) {
  const TempDir temp("render-test");
  const std::filesystem::path& dir = temp.path();
  const std::string scene_path = (dir / "render-demo.gltf").string();
  const int objects = write_demo(scene_path);
  const std::string ids_png = (dir / "ids.png").string(), depth_png = (dir / "depth.png").string();
  int status = 0;
  const std::string out =
      run(scene_path + " --output " + ids_png + " --depth " + depth_png + " --size 240x135", status);
  ASSERT_EQ(status, 0) << out;
  int w = 0, h = 0, channels = 0, dw = 0, dh = 0, dc = 0;
  stbi_uc* ids = stbi_load(ids_png.c_str(), &w, &h, &channels, 3);
  stbi_uc* depth = stbi_load(depth_png.c_str(), &dw, &dh, &dc, 1);
  ASSERT_TRUE(ids && depth);
  ASSERT_EQ(w, 240);
  ASSERT_EQ(h, 135);
  ASSERT_EQ(dw, 240);
  // The same picks through the file's camera, from the test.
  Context context;
  Scene scene(context);
  rp_gltf_desc desc = {0, 0, nullptr, nullptr, nullptr, nullptr, 0, 0};
  ASSERT_EQ(rp_scene_add_gltf(scene, scene_path.c_str(), &desc, nullptr), RP_OK) << rp_last_error();
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const glm::mat4 world = glm::translate(glm::mat4(1), glm::vec3(0, 6, 14)) *
                          glm::mat4_cast(glm::angleAxis(kCameraPitch, glm::vec3(1, 0, 0)));
  const rp_camera camera =
      make_camera(glm::inverse(world), glm::perspective(0.8f, 240.0f / 135.0f, 0.1f, 100.0f), 240, 135);
  std::vector<float> xy;
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) xy.insert(xy.end(), {i + 0.5f, j + 0.5f});
  std::vector<rp_id> picked(xy.size() / 2);
  ASSERT_EQ(rp_pick_ids(scene, &camera, xy.data(), picked.size(), picked.data(), nullptr), RP_OK);
  std::set<rp_id> seen;
  size_t mismatched = 0;
  for (size_t p = 0; p < picked.size(); ++p) {
    const stbi_uc* c = &ids[3 * p];
    const bool coloured = c[0] | c[1] | c[2];
    mismatched += coloured != (picked[p] != RP_INVALID_ID) || (depth[p] != 0) != coloured;
    if (picked[p] != RP_INVALID_ID) seen.insert(picked[p]);
  }
  EXPECT_LE(mismatched, 0u) << "pixels coloured where rp_pick_ids misses, or black where it hits";
  EXPECT_EQ(int(seen.size()), objects);
  EXPECT_NE(out.find(std::to_string(seen.size()) + " distinct objects visible"), std::string::npos) << out;
  // The nearest hit is white in the depth image.
  EXPECT_EQ(*std::max_element(depth, depth + size_t(w) * size_t(h)), 255);
  stbi_image_free(ids);
  stbi_image_free(depth);
  // Without a camera in the file: a view framing the scene's bounds sees every object; and --eye/--target.
  const std::string uncamera = (dir / "render-demo-no-camera.gltf").string();
  write_demo(uncamera, false);
  // (found in the output, not equal to it: a sanitizer may add notes of its own)
  EXPECT_NE(run(uncamera + " --output " + ids_png + " --size 320x180", status)
                .find("\n" + std::to_string(objects) + " distinct objects visible\n"),
            std::string::npos);
  EXPECT_EQ(status, 0);
  EXPECT_NE(run(scene_path + " --output " + ids_png + " --eye 0,20,0.1 --target 0,0,0 --size 64x64", status)
                .find(" distinct objects visible"),
            std::string::npos);
  EXPECT_EQ(status, 0);
  // A file with textures: the tool reads its cameras as the library reads the file, images
  // undecoded, and frames the bounds the library loaded: the same images as without textures.
  const std::string textured = (dir / "render-demo-textured.gltf").string();
  const std::string textured_uncamera = (dir / "render-demo-textured-no-camera.gltf").string();
  write_demo(textured, true, true);
  write_demo(textured_uncamera, false, true);
  const std::string plain_png = (dir / "plain.png").string(), textured_png = (dir / "textured.png").string();
  const struct {
    std::string plain, textured, options;
  } pairs[] = {{scene_path, textured, " --camera 0 --size 160x90"},
               {uncamera, textured_uncamera, " --size 160x90"}};
  for (const auto& pair : pairs) {
    const std::string plain_out = run(pair.plain + " --output " + plain_png + pair.options, status);
    ASSERT_EQ(status, 0) << plain_out;
    const std::string textured_out = run(pair.textured + " --output " + textured_png + pair.options, status);
    ASSERT_EQ(status, 0) << textured_out;
    EXPECT_NE(textured_out.find("\n" + std::to_string(objects) + " distinct objects visible\n"), std::string::npos)
        << textured_out;
    int pw = 0, ph = 0, pc = 0, tw = 0, th = 0, tc = 0;
    stbi_uc* plain_image = stbi_load(plain_png.c_str(), &pw, &ph, &pc, 3);
    stbi_uc* textured_image = stbi_load(textured_png.c_str(), &tw, &th, &tc, 3);
    ASSERT_TRUE(plain_image && textured_image);
    ASSERT_EQ(pw * ph, tw * th);
    EXPECT_EQ(std::memcmp(plain_image, textured_image, size_t(pw) * size_t(ph) * 3), 0) << pair.textured;
    stbi_image_free(plain_image);
    stbi_image_free(textured_image);
  }
  // Bad arguments and files: a message and a failing status.
  EXPECT_NE(run(scene_path, status).find("--output are required"), std::string::npos);
  EXPECT_NE(status, 0);
  EXPECT_NE(run((dir / "missing.gltf").string() + " --output " + ids_png, status).find("raypick-render: "),
            std::string::npos);
  EXPECT_NE(status, 0);
  EXPECT_NE(run(scene_path + " --output " + ids_png + " --camera 3", status).find("no camera 3"), std::string::npos);
  EXPECT_NE(status, 0);
  EXPECT_NE(run(scene_path + " --output " + ids_png + " --size 0x5", status).find("--size must be"), std::string::npos);
  EXPECT_NE(status, 0);
}

// glTF nodes take masks and ignore lists like any object: the demo scene's ground (node 0) is
// left out of picks and marquees by a mask or by an ignore list.
TEST(GltfNodes, TakeMasksAndIgnoreLists) {
  const TempDir temp("gltf-mask-test");
  const std::filesystem::path& dir = temp.path();
  const std::string path = (dir / "demo.gltf").string();
  write_demo(path);
  Context context;
  Scene scene(context);
  const rp_gltf_desc desc = {100, 0, nullptr, nullptr, nullptr, nullptr, 0, 0};
  ASSERT_EQ(rp_scene_add_gltf(scene, path.c_str(), &desc, nullptr), RP_OK) << rp_last_error();
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const glm::mat4 world = glm::translate(glm::mat4(1), glm::vec3(0, 6, 14)) *
                          glm::mat4_cast(glm::angleAxis(kCameraPitch, glm::vec3(1, 0, 0)));
  const rp_camera camera = make_camera(glm::inverse(world), glm::perspective(0.8f, 2.0f, 0.1f, 100.0f), 200, 100);
  std::vector<float> xy;
  for (int j = 0; j < 100; j += 2)
    for (int i = 0; i < 200; i += 2) xy.insert(xy.end(), {i + 0.5f, j + 0.5f});
  auto ground_seen = [&](const rp_query* query) {
    std::vector<rp_id> ids(xy.size() / 2);
    EXPECT_EQ(rp_pick_ids(scene, &camera, xy.data(), ids.size(), ids.data(), query), RP_OK);
    return std::count(ids.begin(), ids.end(), rp_id(100));
  };
  auto ground_selected = [&](const rp_query* query) {
    const float rect[4] = {0, 0, 200, 100};
    rp_id ids[16];
    size_t count = 0;
    EXPECT_EQ(rp_select_rect(scene, &camera, rect, RP_SELECT_TOUCHING, query, ids, 16, &count), RP_OK);
    return std::find(ids, ids + std::min<size_t>(count, 16), rp_id(100)) != ids + std::min<size_t>(count, 16);
  };
  EXPECT_GT(ground_seen(nullptr), 1000);
  EXPECT_TRUE(ground_selected(nullptr));
  ASSERT_EQ(rp_scene_set_mask(scene, 100, 2), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  rp_query query{};
  query.mask = 1;
  EXPECT_EQ(ground_seen(&query), 0);
  EXPECT_FALSE(ground_selected(&query));
  query.mask = 2;
  EXPECT_GT(ground_seen(&query), 1000);
  const rp_id ground = 100;
  query = rp_query{};
  query.ignore = &ground;
  query.ignore_count = 1;
  EXPECT_EQ(ground_seen(&query), 0);
  EXPECT_FALSE(ground_selected(&query));
}
