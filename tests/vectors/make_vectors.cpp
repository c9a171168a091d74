// Writes the test vectors in this directory (format: README.md): scenes, cameras of every
// convention raypick supports, clicks and world rays, each with what the double-precision
// reference of tests/reference.hpp says it must hit. Deterministic: the same files on every
// machine and compiler (every draw of the generator in a sequenced order), so that a test can
// regenerate them and compare.
// Usage: make_vectors DIRECTORY
#include "../reference.hpp"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>

using namespace rptest;
using ojson = nlohmann::ordered_json;

namespace {

// Scene values on a 1/1024 grid and clicks on a 1/16 px grid: exact in float and in double, and
// short in decimal, so that every reader of the JSON gets the very values the reference used.
float dyadic(float v, float step = 1.0f / 1024) { return std::round(v / step) * step; }

// Expected distances and tolerances, to the digits that matter.
double digits(double v, int significant) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*g", significant, v);
  return std::strtod(text, nullptr);
}

ojson vec3_json(const float* v) { return ojson::array({v[0], v[1], v[2]}); }

ojson scenery_json(const Scenery& s) {
  ojson out;
  out["spheres"] = ojson::array();
  for (const rp_sphere& x : s.spheres)
    out["spheres"].push_back({{"center", vec3_json(x.center)}, {"radius", x.radius}, {"id", x.id}});
  out["aabbs"] = ojson::array();
  for (const rp_aabb& x : s.aabbs)
    out["aabbs"].push_back({{"min", vec3_json(x.min)}, {"max", vec3_json(x.max)}, {"id", x.id}});
  out["obbs"] = ojson::array();
  for (const rp_obb& x : s.obbs)
    out["obbs"].push_back({{"center", vec3_json(x.center)},
                           {"half_extents", vec3_json(x.half_extents)},
                           {"rotation", {x.rotation[0], x.rotation[1], x.rotation[2], x.rotation[3]}},
                           {"id", x.id}});
  out["meshes"] = ojson::array();
  for (const Scenery::Mesh& m : s.meshes)
    out["meshes"].push_back({{"vertices", m.vertices}, {"triangles", m.indices}, {"id", m.id}});
  return out;
}

// Every value of a scenery on the grid; OBB rotations re-derived from the rounded quaternions.
void snap(Scenery& s) {
  for (rp_sphere& x : s.spheres) {
    for (float& c : x.center) c = dyadic(c);
    x.radius = std::max(dyadic(x.radius), 1.0f / 1024);
  }
  for (rp_aabb& x : s.aabbs)
    for (int k = 0; k < 3; ++k) x.min[k] = dyadic(x.min[k]), x.max[k] = dyadic(x.max[k]);
  for (size_t i = 0; i < s.obbs.size(); ++i) {
    rp_obb& x = s.obbs[i];
    for (float& c : x.center) c = dyadic(c);
    for (float& h : x.half_extents) h = dyadic(h);
    for (float& q : x.rotation) q = dyadic(q);
    const glm::dquat dq(x.rotation[3], x.rotation[0], x.rotation[1], x.rotation[2]);
    s.obb_axes[i] = glm::mat3_cast(dq / glm::length(dq));
  }
  for (Scenery::Mesh& m : s.meshes)
    for (float& v : m.vertices) v = dyadic(v);
}

struct Instance {
  glm::dmat4 world;
  rp_id id;
  float transform[16];
};

// Reference candidates of the world's objects and of every instance's members, in world units.
std::vector<Candidate> trace_all(const Reference& world, const Reference& prototype,
                                 const std::vector<Instance>& instances, dvec3 o, dvec3 d, double tmin, double tmax) {
  d = glm::normalize(d);
  std::vector<Candidate> out = world.trace(o, d, tmin, tmax);
  for (const Instance& instance : instances) {
    const glm::dmat4 inverse = glm::inverse(instance.world);
    const dvec3 lo(inverse * glm::dvec4(o, 1.0)), ld(glm::dmat3(inverse) * d);
    const double s = glm::length(ld);
    for (Candidate c : prototype.trace(lo, ld / s, tmin * s, tmax * s)) {
      c.t /= s;
      c.id = instance.id;
      out.push_back(c);
    }
  }
  return out;
}

double tolerance_at(double t, const dvec3& o) { return 1e-4 * (t + 1.0 + 0.1 * glm::length(o)); }

// What a ray must hit: the reference's nearest definite hit (or a miss), and, where a near-tie or
// a graze makes another answer as good, those answers too.
ojson expectation(const std::vector<Candidate>& candidates, const dvec3& o, size_t& near_ties) {
  const Candidate* nearest = nullptr;
  for (const Candidate& c : candidates)
    if (!c.ambiguous && (!nearest || c.t < nearest->t)) nearest = &c;
  ojson e;
  if (nearest) {
    e["id"] = nearest->id;
    e["distance"] = digits(nearest->t, 10);
    e["tolerance"] = digits(tolerance_at(nearest->t, o), 3);
  } else {
    e["id"] = nullptr;
  }
  ojson also = ojson::array();
  for (const Candidate& c : candidates) {
    if (&c == nearest) continue;
    if (nearest && !(c.t <= nearest->t + tolerance_at(c.t, o) && (c.ambiguous || c.id != nearest->id))) continue;
    const ojson alternative = {
        {"id", c.id}, {"distance", digits(c.t, 10)}, {"tolerance", digits(tolerance_at(c.t, o), 3)}};
    if (std::find(also.begin(), also.end(), alternative) == also.end()) also.push_back(alternative);
  }
  e["near_tie"] = !also.empty();
  if (!also.empty()) {
    e["also"] = also;
    ++near_ties;
  }
  return e;
}

ojson camera_json(const CameraCase& c) {
  ojson out = {{"name", c.name},
               {"view", std::vector<float>(c.camera.view, c.camera.view + 16)},
               {"projection", std::vector<float>(c.camera.projection, c.camera.projection + 16)},
               {"viewport", std::vector<float>(c.camera.viewport, c.camera.viewport + 4)},
               {"flags", c.camera.flags}};
  return out;
}

ojson camera_rays(const CameraCase& c, size_t index) {
  ojson out = ojson::array();
  const float* vp = c.camera.viewport;
  const float xs[] = {vp[0], vp[0] + vp[2], vp[0] + vp[2] / 2, vp[0], vp[0] + vp[2]};
  const float ys[] = {vp[1], vp[1], vp[1] + vp[3] / 2, vp[1] + vp[3], vp[1] + vp[3]};
  for (int k = 0; k < 5; ++k) {
    dvec3 origin, direction;
    double tmax;
    reference_camera_ray(c, xs[k], ys[k], origin, direction, tmax);
    out.push_back({{"camera", index},
                   {"x", xs[k]},
                   {"y", ys[k]},
                   {"expect",
                    {{"origin", {digits(origin.x, 10), digits(origin.y, 10), digits(origin.z, 10)}},
                     {"direction", {digits(direction.x, 10), digits(direction.y, 10), digits(direction.z, 10)}},
                     {"tmax", c.infinite ? ojson(nullptr) : ojson(digits(tmax, 10))},
                     {"tolerance", digits(1e-5 * (1 + glm::length(origin)), 3)}}}});
  }
  return out;
}

struct Counts {
  size_t cases = 0, near_ties = 0;
};

// The document's sections and the scene's lists one item per line: readable, diffable, compact.
void print(std::ostream& out, const ojson& value, int depth) {
  const std::string indent(size_t(depth) * 2, ' '), inner(size_t(depth + 1) * 2, ' ');
  if (value.is_object() && depth < 2) {
    out << "{";
    bool first = true;
    for (auto it = value.begin(); it != value.end(); ++it) {
      out << (first ? "\n" : ",\n") << inner << ojson(it.key()).dump() << ": ";
      print(out, it.value(), depth + 1);
      first = false;
    }
    out << "\n" << indent << "}";
  } else if (value.is_array() && depth < 3 && !value.empty() && value[0].is_object()) {
    out << "[";
    for (size_t i = 0; i < value.size(); ++i) out << (i ? ",\n" : "\n") << inner << value[i].dump();
    out << "\n" << indent << "]";
  } else {
    out << value.dump();
  }
}

void write(const std::string& path, const ojson& document) {
  std::ofstream out(path);
  print(out, document, 0);
  out << "\n";
}

// A random scene (tests/reference.hpp's scenery, plus instances of a prototype under random
// rotations, non-uniform and mirroring scales), the nine camera conventions, clicks and rays.
Counts random_file(const std::string& path, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  auto uniform = [&](float a, float b) { return a + (b - a) * unit(rng); };
  Scenery world = random_scenery(rng);
  snap(world);
  Scenery prototype;
  prototype.spheres.push_back({{0, 0, 0}, 1.5f, 0});
  prototype.aabbs.push_back({{1, -1, -1}, {3, 1, 0.5f}, 1});
  prototype.obbs.push_back({{-2, 1, 0}, {1, 0.5f, 0.25f}, {0.25f, 0.5f, 0, 0.8125f}, 2});
  prototype.obb_axes.push_back(glm::dmat3(1));
  prototype.meshes.push_back({{0, 2, 0, 2, 3, 0, -1, 3.5f, 1, 0, 2, 2}, {0, 1, 2, 0, 2, 3}, 3});
  snap(prototype);
  std::vector<Instance> instances;
  for (int i = 0; i < 12; ++i) {
    const glm::vec3 axis = glm::normalize(glm::vec3{uniform(-1, 1), uniform(-1, 1), uniform(-1, 1)} + 1e-3f);
    glm::vec3 scale{uniform(0.5f, 2.5f), uniform(0.5f, 2.5f), uniform(0.5f, 2.5f)};
    if (i % 4 == 3) scale.x = -scale.x;  // a mirrored placement
    glm::mat4 m = glm::translate(glm::mat4(1), glm::vec3{uniform(-35, 35), uniform(-35, 35), uniform(-35, 35)});
    m = glm::scale(glm::rotate(m, uniform(0, 6.2831853f), axis), scale);
    Instance instance;
    for (int k = 0; k < 16; ++k) instance.transform[k] = dyadic(glm::value_ptr(m)[k], 1.0f / 65536);
    instance.world = glm::dmat4(glm::make_mat4(instance.transform));
    instance.id = 1000 + rp_id(i);
    instances.push_back(instance);
  }
  const Reference world_reference(world), prototype_reference(prototype);

  Counts counts;
  ojson document;
  document["format"] = "raypick test vectors 1";
  document["name"] = path.substr(path.find_last_of('/') + 1);
  document["description"] =
      "A random scene of spheres, boxes, oriented boxes, meshes and instances; 250 clicks through each of nine "
      "cameras and 500 world rays, with what a double-precision brute force says they hit.";
  ojson scene = scenery_json(world);
  ojson proto = scenery_json(prototype);
  scene["prototypes"] = ojson::array({proto});
  scene["instances"] = ojson::array();
  for (const Instance& instance : instances)
    scene["instances"].push_back({{"prototype", 0},
                                  {"transform", std::vector<float>(instance.transform, instance.transform + 16)},
                                  {"id", instance.id}});
  document["scene"] = scene;
  document["cameras"] = ojson::array();
  document["camera_rays"] = ojson::array();
  document["clicks"] = ojson::array();
  for (int kind = 0; kind < kCameraKinds; ++kind) {
    const CameraCase camera = random_camera(rng, kind);
    document["cameras"].push_back(camera_json(camera));
    for (const ojson& r : camera_rays(camera, size_t(kind))) document["camera_rays"].push_back(r), ++counts.cases;
    const float* vp = camera.camera.viewport;
    for (int i = 0; i < 250; ++i) {
      const float x = dyadic(vp[0] + uniform(-0.05f, 1.05f) * vp[2], 1.0f / 16);
      const float y = dyadic(vp[1] + uniform(-0.05f, 1.05f) * vp[3], 1.0f / 16);
      dvec3 o, d;
      double tmax;
      reference_camera_ray(camera, x, y, o, d, tmax);
      const auto candidates = trace_all(world_reference, prototype_reference, instances, o, d, 0.0, tmax);
      document["clicks"].push_back(
          {{"camera", kind}, {"x", x}, {"y", y}, {"expect", expectation(candidates, o, counts.near_ties)}});
      ++counts.cases;
    }
  }
  document["rays"] = ojson::array();
  for (int i = 0; i < 500; ++i) {
    const glm::vec3 from{dyadic(uniform(-60, 60)), dyadic(uniform(-60, 60)), dyadic(uniform(-60, 60))};
    const glm::vec3 toward{uniform(-30, 30), uniform(-30, 30), uniform(-30, 30)};
    glm::vec3 d = toward - from;
    for (int k = 0; k < 3; ++k) d[k] = dyadic(d[k]);
    if (glm::length(d) == 0) d = glm::vec3(0, 0, -1);
    const float tmin = i % 5 == 1 ? dyadic(uniform(0, 20)) : 0.0f;
    const float tmax = i % 7 == 2 ? dyadic(uniform(20, 80)) : INFINITY;
    const auto candidates =
        trace_all(world_reference, prototype_reference, instances, dvec3(from), dvec3(d), tmin, tmax);
    document["rays"].push_back({{"origin", {from.x, from.y, from.z}},
                                {"direction", {d.x, d.y, d.z}},
                                {"tmin", tmin},
                                {"tmax", std::isinf(tmax) ? ojson(nullptr) : ojson(tmax)},
                                {"expect", expectation(candidates, dvec3(from), counts.near_ties)}});
    ++counts.cases;
  }
  write(path, document);
  return counts;
}

// The tutorial's own cases (../shared/reference's ray-casting tutorial): its camera at the origin
// looking down -Z (90 degrees, 100 x 100, near 0.1, far 100), the centre click's ray [0, 0, -1],
// spheres of one size with one farther away behind the others (only the nearest is picked), a
// ray cast from inside a sphere, and the ground plane that boxes are dragged over.
Counts tutorial_file(const std::string& path) {
  Scenery s;
  s.spheres = {{{0, 0, -5}, 1, 1}, {{2.5f, 0, -5}, 1, 2}, {{-2.5f, 0, -5}, 1, 3}, {{0, 0, -12}, 1, 4}};
  const Reference reference(s);
  Counts counts;
  std::vector<CameraCase> cameras(2);
  for (int k = 0; k < 2; ++k) {
    cameras[k].camera = make_camera(glm::mat4(1.0f), glm::perspective(glm::radians(90.0f), 1.0f, 0.1f, 100.0f), 100,
                                    100, k ? RP_CAMERA_Y_UP : 0);
    cameras[k].near_depth = -1;
    cameras[k].far_depth = 1;
    cameras[k].infinite = false;
    cameras[k].name = k ? "tutorial, y up" : "tutorial";
  }
  ojson document;
  document["format"] = "raypick test vectors 1";
  document["name"] = "tutorial.json";
  document["description"] =
      "The ray-casting tutorial's cases: the centre click's ray is [0, 0, -1]; four spheres of radius 1, one behind "
      "the others, of which only the nearest is picked; a ray from inside a sphere meets it where it leaves; the "
      "ground plane y = -1 under the mouse.";
  ojson scene = scenery_json(s);
  scene["prototypes"] = ojson::array();
  scene["instances"] = ojson::array();
  document["scene"] = scene;
  document["cameras"] = ojson::array({camera_json(cameras[0]), camera_json(cameras[1])});
  document["camera_rays"] = ojson::array();
  for (size_t k = 0; k < 2; ++k)
    for (const ojson& r : camera_rays(cameras[k], k)) document["camera_rays"].push_back(r), ++counts.cases;
  document["clicks"] = ojson::array();
  // The centre (sphere 1, 3.9 from the near plane, sphere 4 hidden behind it), sphere 2's centre,
  // the gap between spheres 1 and 2, a corner, and the same in y-up pixels.
  const float clicks[][2] = {{50, 50}, {75, 50}, {25, 50}, {62.5f, 50}, {50, 42}, {0, 0}, {99.9375f, 50}};
  for (size_t k = 0; k < 2; ++k)
    for (const auto& xy : clicks) {
      dvec3 o, d;
      double tmax;
      reference_camera_ray(cameras[k], xy[0], xy[1], o, d, tmax);
      document["clicks"].push_back({{"camera", k},
                                    {"x", xy[0]},
                                    {"y", xy[1]},
                                    {"expect", expectation(reference.trace(o, d, 0, tmax), o, counts.near_ties)}});
      ++counts.cases;
    }
  document["rays"] = ojson::array();
  struct WorldRay {
    glm::vec3 o, d;
  };
  // From inside sphere 1 (it leaves at distance 1), from the eye (sphere 1 at 4), away from every
  // sphere (a miss), and through the gap between 1 and 4 and sphere 2 edge-on.
  const WorldRay rays[] = {{{0, 0, -5}, {0, 0, -1}},
                           {{0, 0, 0}, {0, 0, -1}},
                           {{0, 0, 0}, {0, 0, 1}},
                           {{0, 3, -5}, {0, -1, 0}},
                           {{2.5f, 0, 0}, {0, 0, -1}}};
  for (const WorldRay& r : rays) {
    document["rays"].push_back(
        {{"origin", {r.o.x, r.o.y, r.o.z}},
         {"direction", {r.d.x, r.d.y, r.d.z}},
         {"tmin", 0},
         {"tmax", nullptr},
         {"expect", expectation(reference.trace(dvec3(r.o), dvec3(r.d), 0, INFINITY), dvec3(r.o), counts.near_ties)}});
    ++counts.cases;
  }
  // Dragging over the ground y = -1 (plane {0, 1, 0, 1}) and y = 0 ({0, 1, 0, 0}).
  document["plane_clicks"] = ojson::array();
  const float planes[][4] = {{0, 1, 0, 1}, {0, 1, 0, 0}};
  const float plane_clicks[][2] = {{50, 75}, {25, 75}, {50, 25}, {50, 50}, {90, 99}};
  for (const auto& plane : planes)
    for (const auto& xy : plane_clicks) {
      dvec3 o, d;
      double tmax;
      reference_camera_ray(cameras[0], xy[0], xy[1], o, d, tmax);
      const dvec3 n(plane[0], plane[1], plane[2]);
      const double along = glm::dot(n, d), t = along != 0 ? -(glm::dot(n, o) + plane[3]) / along : -1;
      ojson expect;
      if (t >= 0 && t <= tmax) {
        const dvec3 p = o + t * d;
        expect = {{"point", {digits(p.x, 10), digits(p.y, 10), digits(p.z, 10)}},
                  {"tolerance", digits(1e-5 * (1 + glm::length(p)), 3)}};
      } else {
        expect = {{"point", nullptr}};
      }
      document["plane_clicks"].push_back({{"camera", 0},
                                          {"plane", {plane[0], plane[1], plane[2], plane[3]}},
                                          {"x", xy[0]},
                                          {"y", xy[1]},
                                          {"expect", expect}});
      ++counts.cases;
    }
  write(path, document);
  return counts;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s DIRECTORY\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  Counts total;
  auto add = [&](const Counts& c) {
    total.cases += c.cases;
    total.near_ties += c.near_ties;
  };
  add(tutorial_file(dir + "/tutorial.json"));
  for (uint64_t k = 1; k <= 4; ++k) add(random_file(dir + "/random-" + std::to_string(k) + ".json", 1400 + k));
  std::printf("%zu cases, %zu of them near-ties or grazes, in 5 files\n", total.cases, total.near_ties);
  return 0;
}
