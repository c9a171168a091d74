// libFuzzer target: the bytes decode to a sequence of raypick calls with hostile values (NaN,
// infinities, 1e30, denormals, values beyond Embree's range, duplicate ids, RP_INVALID_ID):
// adds of every kind, updates, removes, set_enabled, set_transform, instances of prototypes,
// commits, and small picks and intersects. A simple model says which ids exist and are enabled,
// and what every call must return; every return code must match it, and every hit must name an
// object that is enabled at the last commit.
// Inputs of version 2 start with the byte kVersion2 and decode two more calls: rp_scene_set_mask
// (every hit and selection of a masked query must share a bit with its object's committed mask)
// and rp_select_rect with decoded rectangles, modes (unknown ones too), masks and capacities,
// whose VISIBLE answer must be rp_pick_ids' ids at the rectangle's pixel centres. Version 3
// (kVersion3) adds the large-world calls: rp_scene_set_origin (valid origins near the objects'
// coordinates, non-finite ones, and one out of range while objects exist), rp_scene_add_instance_d
// and rp_scene_set_transform_d (the same transforms in double, and one only a double holds), and
// picks that ask for the origin they traced, which must be the one last committed. Version 4
// (kVersion4) adds capsules, cylinders and their tapered kinds (adds and updates, degenerate ones
// included) and custom
// shapes whose callbacks give bad boxes, throw, or answer NaN and out-of-range hits. Version 5
// (kVersion5) adds points and lines (adds and updates, with hostile positions, indices and radii),
// picks and world rays with a pixel cone, and rp_closest_points with hostile points and limits.
// Version 6 (kVersion6) adds meshes as engines hold them: 16-bit indices, and RP_MESH_SHARED
// arrays (kept for the run's life, as the lifetime rule asks).
// Inputs that do not start with a version byte decode as before, so the saved regressions replay
// as they were found.
#include <raypick/raypick.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

[[noreturn]] void mismatch(const std::string& what) {
  std::fprintf(stderr, "api fuzzer: %s (last error: %s)\n", what.c_str(), rp_last_error());
  std::abort();
}

void expect(rp_result got, rp_result wanted, const char* call) {
  if (got != wanted)
    mismatch(std::string(call) + " returned " + rp_result_string(got) + ", the model says " + rp_result_string(wanted));
}

// Reads the fuzzer's bytes; past the end, zeros.
class Bytes {
 public:
  Bytes(const uint8_t* data, size_t size) : data_(data), size_(size) {}
  bool done() const { return at_ >= size_; }
  uint8_t byte() { return at_ < size_ ? data_[at_++] : 0; }
  size_t below(size_t n) { return n ? byte() % n : 0; }

 private:
  const uint8_t* data_;
  size_t size_, at_ = 0;
};

constexpr uint8_t kVersion2 = 0xB2;
constexpr uint8_t kVersion3 = 0xB3;
constexpr uint8_t kVersion4 = 0xB4;
constexpr uint8_t kVersion5 = 0xB5;
constexpr uint8_t kVersion6 = 0xB6;
constexpr float kInf = std::numeric_limits<float>::infinity();
const float kNaN = std::numeric_limits<float>::quiet_NaN();
// Coordinates: ordinary, large, a denormal, and invalid ones (non-finite, beyond 1.844e18).
const float kCoordinates[] = {0.0f, 1.0f, -3.5f, 20.0f, -100.0f, 1e6f, 1e-40f, 1e30f, kNaN, kInf, -kInf, 5e18f};
// Sizes (radii, half extents): valid ones, then 0 and invalid ones.
const float kSizes[] = {0.5f, 2.0f, 1e3f, 1e-40f, 0.0f, -1.0f, kNaN, kInf, 1e30f};

bool finite(float v) { return std::isfinite(v); }
bool within(double lo, double hi) { return lo >= -1.844e18 && hi <= 1.844e18; }

// Ids from a small pool, so that duplicates and unknown ids are common; RP_INVALID_ID too.
rp_id pick_id(Bytes& in) {
  const size_t k = in.below(18);
  return k == 17 ? RP_INVALID_ID : rp_id(k);
}

enum class Kind {
  sphere,
  aabb,
  obb,
  mesh,
  instance,
  capsule,
  cylinder,
  custom,
  tapered_capsule,
  tapered_cylinder,
  points,
  lines
};

// What a fuzzed engine's custom shape does: a box about a centre, and hits that misbehave by mode
// (0 a sphere of radius 1, 1 throws, 2 NaN, 3 before tmin, 4 a zero normal).
struct CustomEngine {
  float center[3] = {0, 0, 0};
  float size = 1;
  int mode = 0;
  static int bounds(void* user, size_t, float lo[3], float hi[3]) {
    const CustomEngine& e = *static_cast<const CustomEngine*>(user);
    for (int k = 0; k < 3; ++k) lo[k] = e.center[k] - e.size, hi[k] = e.center[k] + e.size;
    return 1;
  }
  static int intersect(void* user, size_t, const float o[3], const float d[3], float tmin, float tmax, float* t,
                       float normal[3]) {
    const CustomEngine& e = *static_cast<const CustomEngine*>(user);
    if (e.mode == 1) throw std::runtime_error("engine bug");
    double f[3], dd = 0, fd = 0, ff = 0;
    for (int k = 0; k < 3; ++k) {
      f[k] = double(o[k]) - e.center[k];
      dd += double(d[k]) * d[k], fd += f[k] * d[k], ff += f[k] * f[k];
    }
    const double disc = fd * fd - dd * (ff - 1);
    if (!(disc >= 0) || !(dd > 0)) return 0;
    const double root = (-fd - std::sqrt(disc)) / dd;
    *t = e.mode == 2 ? kNaN : e.mode == 3 ? tmin - 1 : float(root);
    if (e.mode == 0 && !(root >= tmin && root <= tmax)) return 0;
    for (int k = 0; k < 3; ++k) normal[k] = e.mode == 4 ? 0.0f : float(f[k] + root * d[k]);
    return 1;
  }
};

// Layer masks a version-2 input sets and queries with.
const uint32_t kMasks[] = {0xFFFFFFFFu, 0, 1, 2, 3, 0x80000000u};

struct Object {
  explicit Object(Kind k = Kind::sphere) : kind(k) {}
  Kind kind;
  bool enabled = true;
  float lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};  // bounds of a mesh's vertices, for placements
  // A mesh's triangles (for new vertices) and the transform it was last placed by (-1: none).
  size_t vertex_count = 0;
  std::vector<uint32_t> indices;
  int transform = -1;
  uint32_t mask = 0xFFFFFFFFu;
};

struct Model {
  std::map<rp_id, Object> objects;    // what exists now
  std::set<rp_id> committed_enabled;  // what a pick may hit
  std::map<rp_id, uint32_t> committed_masks;
  bool committed = false;
  double origin[3] = {0, 0, 0}, committed_origin[3] = {0, 0, 0};
};

// The transforms set_transform and instances are given: valid ones first, then invalid ones.
void transform_of(size_t k, float m[16]) {
  for (int i = 0; i < 16; ++i) m[i] = (i % 5 == 0) ? 1.0f : 0.0f;
  switch (k) {
    case 0: break;  // identity
    case 1:
      m[12] = 10;
      m[13] = -4;
      m[14] = 2;
      break;                                 // a translation
    case 2: m[0] = m[5] = m[10] = 3; break;  // a scale
    case 3:
      m[0] = 0;
      m[1] = 1;
      m[4] = -1;
      m[5] = 0;
      break;                                      // a rotation
    case 4: m[0] = m[5] = m[10] = 1e-12f; break;  // shrinks too much: invalid placement
    case 5: m[12] = 5e18f; break;                 // placed beyond the range
    case 6: m[5] = 0; break;                      // singular
    case 7: m[3] = 0.5f; break;                   // projective
    default: m[6] = kNaN; break;                  // not finite
  }
}
bool transform_well_formed(size_t k) { return k <= 5 || k == 9; }  // finite, affine and invertible (9: in double)
bool placement_valid(size_t k, const float lo[3], const float hi[3]) {
  if (k == 4 || k == 5) return false;
  if (k == 2)
    for (int a = 0; a < 3; ++a)
      if (!within(3.0 * lo[a], 3.0 * hi[a])) return false;
  if (k == 1) {
    const double t[3] = {10, -4, 2};
    for (int a = 0; a < 3; ++a)
      if (!within(lo[a] + t[a], hi[a] + t[a])) return false;
  }
  return true;
}

class Run {
 public:
  Run(rp_context context, int version) : version_(version) {
    if (rp_scene_create(context, &scene_) != RP_OK) mismatch("rp_scene_create failed");
    // Two prototypes: a unit sphere and box, and one never committed.
    rp_prototype_create(context, &prototype_);
    const rp_sphere ball = {{0, 0, 0}, 1, 0};
    const rp_aabb box = {{-1, -1, -1}, {1, 1, 1}, 0};
    rp_prototype_add_spheres(prototype_, &ball, 1);
    rp_prototype_add_aabbs(prototype_, &box, 1);
    if (rp_prototype_commit(prototype_) != RP_OK) mismatch("rp_prototype_commit failed");
    rp_prototype_create(context, &uncommitted_);
  }
  ~Run() {
    rp_prototype_destroy(prototype_);
    rp_prototype_destroy(uncommitted_);
    rp_scene_destroy(scene_);
  }

  void step(Bytes& in) {
    switch (in.below(version_ >= 5 ? 33 : version_ >= 4 ? 29 : version_ >= 3 ? 22 : version_ >= 2 ? 19 : 16)) {
      case 0: add_spheres(in); break;
      case 1: add_aabbs(in); break;
      case 2: add_obbs(in); break;
      case 3: add_mesh(in); break;
      case 4: update_spheres(in); break;
      case 5: update_aabbs(in); break;
      case 6: remove(in); break;
      case 7: set_enabled(in); break;
      case 8: set_transform(in); break;
      case 9: add_instance(in); break;
      case 10:
      case 11: commit(); break;
      case 12: pick(in); break;
      case 14: update_mesh_vertices(in); break;
      case 15: ask(in); break;
      case 16: set_mask(in); break;
      case 17:
      case 18: select(in); break;
      case 19: set_origin(in); break;
      case 20: add_instance(in, true); break;
      case 21: set_transform(in, true); break;
      case 22: add_swept(in, false); break;
      case 23: add_swept(in, true); break;
      case 24: update_swept(in); break;
      case 25: add_custom(in); break;
      case 26: update_custom(in); break;
      case 27: add_tapered(in, false); break;
      case 28: add_tapered(in, true); break;
      case 29: add_wires(in, false); break;
      case 30: add_wires(in, true); break;
      case 31: closest(in); break;
      case 32: cone_rays(in); break;
      default: intersect(in); break;
    }
  }

 private:
  // The result an add of these ids must give once its values are valid.
  rp_result ids_result(const std::vector<rp_id>& ids) const {
    std::set<rp_id> seen;
    for (rp_id id : ids)
      if (id == RP_INVALID_ID || model_.objects.count(id) || !seen.insert(id).second) return RP_ERROR_INVALID_OPERATION;
    return RP_OK;
  }
  rp_result update_result(const std::vector<rp_id>& ids, Kind kind) const {
    std::set<rp_id> seen;
    for (rp_id id : ids) {
      auto it = model_.objects.find(id);
      if (it == model_.objects.end() || it->second.kind != kind || !seen.insert(id).second)
        return RP_ERROR_INVALID_OPERATION;
    }
    return RP_OK;
  }
  void added(const std::vector<rp_id>& ids, Kind kind) {
    for (rp_id id : ids) model_.objects[id] = Object(kind);
  }

  rp_sphere sphere(Bytes& in, bool& valid) {
    rp_sphere s;
    for (float& c : s.center) c = kCoordinates[in.below(12)];
    s.radius = kSizes[in.below(9)];
    s.id = pick_id(in);
    valid =
        valid && finite(s.center[0]) && finite(s.center[1]) && finite(s.center[2]) && finite(s.radius) && s.radius > 0;
    for (int k = 0; k < 3 && valid; ++k) valid = within(double(s.center[k]) - s.radius, double(s.center[k]) + s.radius);
    return s;
  }
  rp_aabb aabb(Bytes& in, bool& valid) {
    rp_aabb b;
    for (int k = 0; k < 3; ++k) {
      b.min[k] = kCoordinates[in.below(12)];
      b.max[k] = in.below(4) == 0 ? b.min[k] - 1.0f : b.min[k] + kSizes[in.below(4)];  // sometimes min > max
    }
    b.id = pick_id(in);
    for (int k = 0; k < 3; ++k)
      valid = valid && finite(b.min[k]) && finite(b.max[k]) && b.min[k] <= b.max[k] && within(b.min[k], b.max[k]);
    return b;
  }

  // One to three shapes made by make(in, valid), added by add(scene, shapes, n) as `call`.
  template <class Shape, class Make, class Add>
  void add_shapes(Bytes& in, const Make& make, const Add& add, Kind kind, const char* call) {
    const size_t n = 1 + in.below(3);
    std::vector<Shape> shapes;
    std::vector<rp_id> ids;
    bool valid = true;
    for (size_t i = 0; i < n; ++i) {
      shapes.push_back(make(in, valid));
      ids.push_back(shapes.back().id);
    }
    const rp_result wanted = valid ? ids_result(ids) : RP_ERROR_INVALID_ARGUMENT;
    expect(add(scene_, shapes.data(), n), wanted, call);
    if (wanted == RP_OK) added(ids, kind);
  }
  void add_spheres(Bytes& in) {
    add_shapes<rp_sphere>(
        in, [this](Bytes& b, bool& valid) { return sphere(b, valid); }, rp_scene_add_spheres, Kind::sphere,
        "rp_scene_add_spheres");
  }
  void add_aabbs(Bytes& in) {
    add_shapes<rp_aabb>(
        in, [this](Bytes& b, bool& valid) { return aabb(b, valid); }, rp_scene_add_aabbs, Kind::aabb,
        "rp_scene_add_aabbs");
  }
  void add_obbs(Bytes& in) {
    rp_obb b;
    bool valid = true;
    for (float& c : b.center) c = kCoordinates[in.below(12)];
    for (float& h : b.half_extents) h = kSizes[in.below(9)];
    const float quaternions[4][4] = {{0, 0, 0, 1}, {0.3f, 0.1f, 0, 2}, {0, 0, 0, 0}, {kNaN, 0, 0, 1}};
    const size_t q = in.below(4);
    std::memcpy(b.rotation, quaternions[q], sizeof b.rotation);
    b.id = pick_id(in);
    for (int k = 0; k < 3; ++k)
      valid = valid && finite(b.center[k]) && finite(b.half_extents[k]) && b.half_extents[k] >= 0;
    valid = valid && q < 2;
    // A rotated box reaches at most its half diagonal from its center; these stay far inside
    // the range or far outside it (5e18, 1e30), so the exact reach does not matter here.
    for (int k = 0; k < 3 && valid; ++k) {
      const double reach = double(b.half_extents[0]) + b.half_extents[1] + b.half_extents[2];
      valid = within(b.center[k] - reach, b.center[k] + reach);
    }
    const rp_result wanted = valid ? ids_result({b.id}) : RP_ERROR_INVALID_ARGUMENT;
    expect(rp_scene_add_obbs(scene_, &b, 1), wanted, "rp_scene_add_obbs");
    if (wanted == RP_OK) added({b.id}, Kind::obb);
  }
  // A capsule or cylinder: ends from the coordinates (often equal), a radius from the sizes.
  template <class Swept>
  Swept swept(Bytes& in, bool cylinder, bool& valid) {
    Swept s;
    for (float& c : s.a) c = kCoordinates[in.below(12)];
    for (int k = 0; k < 3; ++k) s.b[k] = in.below(2) ? s.a[k] : kCoordinates[in.below(12)];
    s.radius = kSizes[in.below(9)];
    s.id = pick_id(in);
    for (int k = 0; k < 3; ++k) valid = valid && finite(s.a[k]) && finite(s.b[k]);
    valid = valid && finite(s.radius) && s.radius > 0;
    for (int k = 0; k < 3 && valid; ++k)
      valid = within(std::min(s.a[k], s.b[k]) - double(s.radius), std::max(s.a[k], s.b[k]) + double(s.radius));
    if (cylinder && valid) {  // an axis whose squared half length is a normal float
      float hh = 0;
      for (int k = 0; k < 3; ++k) hh += (0.5f * s.b[k] - 0.5f * s.a[k]) * (0.5f * s.b[k] - 0.5f * s.a[k]);
      valid = hh >= std::numeric_limits<float>::min();
    }
    return s;
  }
  void add_swept(Bytes& in, bool cylinder) {
    if (cylinder)
      add_shapes<rp_cylinder>(
          in, [this](Bytes& b, bool& valid) { return swept<rp_cylinder>(b, true, valid); }, rp_scene_add_cylinders,
          Kind::cylinder, "rp_scene_add_cylinders");
    else
      add_shapes<rp_capsule>(
          in, [this](Bytes& b, bool& valid) { return swept<rp_capsule>(b, false, valid); }, rp_scene_add_capsules,
          Kind::capsule, "rp_scene_add_capsules");
  }
  // A tapered capsule or cylinder: radii from the sizes (0 and negative ones too), ends as swept's.
  template <class Tapered>
  Tapered tapered(Bytes& in, bool cylinder, bool& valid) {
    Tapered s;
    for (float& c : s.a) c = kCoordinates[in.below(12)];
    for (int k = 0; k < 3; ++k) s.b[k] = in.below(2) ? s.a[k] : kCoordinates[in.below(12)];
    s.radius_a = kSizes[in.below(9)];
    s.radius_b = kSizes[in.below(9)];
    s.id = pick_id(in);
    for (int k = 0; k < 3; ++k) valid = valid && finite(s.a[k]) && finite(s.b[k]);
    valid = valid && finite(s.radius_a) && finite(s.radius_b) && s.radius_a >= 0 && s.radius_b >= 0 &&
            (s.radius_a > 0 || s.radius_b > 0);
    const double reach = std::max(s.radius_a, s.radius_b);
    for (int k = 0; k < 3 && valid; ++k)
      valid = within(std::min(s.a[k], s.b[k]) - reach, std::max(s.a[k], s.b[k]) + reach);
    if (cylinder && valid) {
      float hh = 0;
      for (int k = 0; k < 3; ++k) hh += (0.5f * s.b[k] - 0.5f * s.a[k]) * (0.5f * s.b[k] - 0.5f * s.a[k]);
      valid = hh >= std::numeric_limits<float>::min();
    }
    return s;
  }
  void add_tapered(Bytes& in, bool cylinder) {
    if (cylinder)
      add_shapes<rp_tapered_cylinder>(
          in, [this](Bytes& b, bool& valid) { return tapered<rp_tapered_cylinder>(b, true, valid); },
          rp_scene_add_tapered_cylinders, Kind::tapered_cylinder, "rp_scene_add_tapered_cylinders");
    else
      add_shapes<rp_tapered_capsule>(
          in, [this](Bytes& b, bool& valid) { return tapered<rp_tapered_capsule>(b, false, valid); },
          rp_scene_add_tapered_capsules, Kind::tapered_capsule, "rp_scene_add_tapered_capsules");
  }
  void update_swept(Bytes& in) {
    const bool cylinder = in.below(2);
    bool valid = true;
    if (cylinder) {
      const rp_cylinder c = swept<rp_cylinder>(in, true, valid);
      const rp_result wanted = valid ? update_result({c.id}, Kind::cylinder) : RP_ERROR_INVALID_ARGUMENT;
      expect(rp_scene_update_cylinders(scene_, &c, 1), wanted, "rp_scene_update_cylinders");
    } else {
      const rp_capsule c = swept<rp_capsule>(in, false, valid);
      const rp_result wanted = valid ? update_result({c.id}, Kind::capsule) : RP_ERROR_INVALID_ARGUMENT;
      expect(rp_scene_update_capsules(scene_, &c, 1), wanted, "rp_scene_update_capsules");
    }
  }
  // One or two primitives of the fuzzed engine, whose box is valid or not and whose hits behave
  // by the mode decoded here.
  void add_custom(Bytes& in) {
    CustomEngine& engine = engines_[in.below(2)];
    for (float& c : engine.center) c = kCoordinates[in.below(12)];
    engine.size = kSizes[in.below(9)];
    engine.mode = int(in.below(5));
    const size_t n = 1 + in.below(2);
    std::vector<rp_id> ids;
    for (size_t i = 0; i < n; ++i) ids.push_back(pick_id(in));
    bool valid = finite(engine.size) && engine.size >= 0;
    for (int k = 0; k < 3 && valid; ++k)
      valid = finite(engine.center[k]) && finite(engine.center[k] - engine.size) &&
              finite(engine.center[k] + engine.size) &&
              within(double(engine.center[k] - engine.size), double(engine.center[k] + engine.size));
    const rp_custom_desc desc = {n, ids.data(), &engine, CustomEngine::bounds, CustomEngine::intersect, nullptr};
    // The ids are checked before any bounds are asked for.
    const rp_result by_ids = ids_result(ids);
    const rp_result wanted = by_ids != RP_OK ? by_ids : valid ? RP_OK : RP_ERROR_INVALID_ARGUMENT;
    expect(rp_scene_add_custom(scene_, &desc), wanted, "rp_scene_add_custom");
    if (wanted == RP_OK) added(ids, Kind::custom);
  }
  // Asks for the boxes again, after the engines may have changed (to invalid boxes too).
  void update_custom(Bytes& in) {
    const rp_id id = pick_id(in);
    const rp_result by_id = update_result({id}, Kind::custom);
    std::vector<rp_id> ids = {id};
    const rp_result result = rp_scene_update_custom(scene_, ids.data(), 1);
    if (by_id != RP_OK) return expect(result, by_id, "rp_scene_update_custom");
    if (result != RP_OK && result != RP_ERROR_INVALID_ARGUMENT)
      mismatch(std::string("rp_scene_update_custom returned ") + rp_result_string(result));
  }
  void add_mesh(Bytes& in) {
    const size_t vertex_count = in.below(5);
    std::vector<float> vertices;
    bool valid = true;
    float lo[3] = {kInf, kInf, kInf}, hi[3] = {-kInf, -kInf, -kInf};
    for (size_t v = 0; v < vertex_count; ++v)
      for (int k = 0; k < 3; ++k) {
        // Mostly small coordinates, so that triangles stay within the span Embree traces.
        const float c = in.below(4) ? kCoordinates[in.below(6)] : kCoordinates[in.below(12)];
        vertices.push_back(c);
        valid = valid && finite(c) && within(c, c);
        lo[k] = std::fmin(lo[k], c);
        hi[k] = std::fmax(hi[k], c);
      }
    const size_t triangles = in.below(3);
    std::vector<uint32_t> indices;
    for (size_t i = 0; i < 3 * triangles; ++i) {
      indices.push_back(uint32_t(in.below(vertex_count + 1)));  // vertex_count itself is out of range
      valid = valid && indices.back() < vertex_count;
    }
    for (size_t t = 0; t < triangles && valid; ++t)
      for (int k = 0; k < 3; ++k) {
        float a = vertices[3 * indices[3 * t] + k], b = vertices[3 * indices[3 * t + 1] + k],
              c = vertices[3 * indices[3 * t + 2] + k];
        valid = valid && double(std::fmax(a, std::fmax(b, c))) - double(std::fmin(a, std::fmin(b, c))) <= 1e9;
      }
    rp_mesh mesh = {vertices.empty() ? nullptr : vertices.data(), vertex_count, 0,
                    indices.empty() ? nullptr : indices.data(),   triangles,    pick_id(in), nullptr, 0};
    // Version 6: the same mesh with 16-bit indices, or shared (its arrays padded for Embree's
    // 16-byte loads and kept until the run ends, after the scene).
    const uint32_t layout = version_ >= 6 ? uint32_t(in.below(3)) : 0u;
    if (layout == 1) {
      std::vector<uint16_t>& narrow = kept_narrow_.emplace_back(indices.begin(), indices.end());
      mesh.indices = nullptr;
      mesh.indices16 = narrow.empty() ? nullptr : narrow.data();
    } else if (layout == 2) {
      std::vector<float>& kept = kept_vertices_.emplace_back(vertices);
      kept.push_back(0.0f);
      mesh.vertices = vertices.empty() ? nullptr : kept.data();
      mesh.indices = indices.empty() ? nullptr : kept_indices_.emplace_back(indices).data();
      mesh.flags = RP_MESH_SHARED;
    }
    const rp_result wanted = valid ? ids_result({mesh.id}) : RP_ERROR_INVALID_ARGUMENT;
    expect(rp_scene_add_mesh(scene_, &mesh), wanted, "rp_scene_add_mesh");
    if (wanted == RP_OK) {
      Object& object = model_.objects[mesh.id] = Object(Kind::mesh);
      for (int k = 0; k < 3; ++k) {
        object.lo[k] = vertex_count ? lo[k] : 0.0f;
        object.hi[k] = vertex_count ? hi[k] : 0.0f;
      }
      object.vertex_count = vertex_count;
      object.indices = indices;
    }
  }
  // Points or lines (or, for an id of that kind, their update), with hostile positions, indices
  // and radii.
  void add_wires(Bytes& in, bool lines) {
    const size_t vertex_count = in.below(6);
    std::vector<float> positions;
    bool valid = true;
    float lo[3] = {kInf, kInf, kInf}, hi[3] = {-kInf, -kInf, -kInf};
    for (size_t v = 0; v < vertex_count; ++v)
      for (int k = 0; k < 3; ++k) {
        const float c = in.below(4) ? kCoordinates[in.below(6)] : kCoordinates[in.below(12)];
        positions.push_back(c);
        valid = valid && finite(c) && within(c, c);
        lo[k] = std::fmin(lo[k], c);
        hi[k] = std::fmax(hi[k], c);
      }
    const float pixel_radius = in.below(3) ? float(in.below(8)) : kSizes[in.below(9)];
    const float world_radius = in.below(2) ? 0.0f : kSizes[in.below(9)];
    valid = valid && finite(pixel_radius) && pixel_radius >= 0 && pixel_radius <= 64 && finite(world_radius) &&
            world_radius >= 0 && (pixel_radius > 0 || world_radius > 0) && within(-world_radius, world_radius);
    for (int k = 0; k < 3 && valid && vertex_count; ++k)
      valid = within(double(lo[k]) - world_radius, double(hi[k]) + world_radius);
    std::vector<uint32_t> indices;
    const bool indexed = lines && in.below(2);
    const uint32_t strip = lines ? uint32_t(in.below(3) == 0 ? 2 : in.below(2)) : 0;  // 2 is invalid
    if (indexed)
      for (size_t i = 0, n = in.below(6); i < n; ++i) {
        indices.push_back(uint32_t(in.below(vertex_count + 1)));
        valid = valid && indices.back() < vertex_count;
      }
    const size_t entries = indexed ? indices.size() : vertex_count;
    if (lines) valid = valid && strip <= 1 && (strip == 1 || entries % 2 == 0);
    const rp_id id = pick_id(in);
    auto it = model_.objects.find(id);
    const Kind kind = lines ? Kind::lines : Kind::points;
    const bool update = in.below(3) == 0;
    rp_result wanted;
    if (update)  // checked as an add checks them first, then the id
      wanted = !valid                                                ? RP_ERROR_INVALID_ARGUMENT
               : it == model_.objects.end() || it->second.kind != kind ? RP_ERROR_INVALID_OPERATION
               : it->second.transform >= 0 && vertex_count && !placement_valid(size_t(it->second.transform), lo, hi)
                   ? RP_ERROR_INVALID_ARGUMENT
                   : RP_OK;
    else
      wanted = valid ? ids_result({id}) : RP_ERROR_INVALID_ARGUMENT;
    const float* at = positions.empty() ? nullptr : positions.data();
    rp_result got;
    if (lines) {
      static const uint32_t no_index = 0;  // an indexed object with no indices: no segments
      const rp_lines l = {at, vertex_count, 0, indexed ? (indices.empty() ? &no_index : indices.data()) : nullptr,
                          indices.size(), strip, pixel_radius, world_radius, id};
      got = update ? rp_scene_update_lines(scene_, &l) : rp_scene_add_lines(scene_, &l);
    } else {
      const rp_points p = {at, vertex_count, 0, pixel_radius, world_radius, id};
      got = update ? rp_scene_update_points(scene_, &p) : rp_scene_add_points(scene_, &p);
    }
    expect(got, wanted, update ? "rp_scene_update_points/lines" : "rp_scene_add_points/lines");
    if (wanted != RP_OK) return;
    Object& object = update ? it->second : (model_.objects[id] = Object(kind));
    for (int k = 0; k < 3; ++k) {
      object.lo[k] = vertex_count ? lo[k] : 0.0f;
      object.hi[k] = vertex_count ? hi[k] : 0.0f;
    }
    object.vertex_count = vertex_count;
  }
  // rp_closest_points at hostile points and limits: finite hits on enabled objects in the mask.
  void closest(Bytes& in) {
    const size_t n = in.below(5);
    std::vector<float> points;
    for (size_t i = 0; i < 3 * n; ++i) points.push_back(in.below(4) ? kCoordinates[in.below(6)] : kCoordinates[in.below(12)]);
    const float limits[] = {kInf, 10.0f, 1e-30f, 0.0f, -1.0f, kNaN};
    const float max_distance = limits[in.below(6)];
    rp_query query = {};
    query.mask = in.below(2) ? 0 : kMasks[in.below(4)];
    std::vector<rp_hit> hits(n);
    const rp_result got = rp_closest_points(scene_, points.empty() ? nullptr : points.data(), n, max_distance,
                                            hits.data(), &query);
    expect(got, max_distance > 0 ? RP_OK : RP_ERROR_INVALID_ARGUMENT, "rp_closest_points");
    if (got != RP_OK) return;
    check_hits(hits, query.mask);
    for (const rp_hit& hit : hits)
      if (hit.id != RP_INVALID_ID && !(hit.distance >= 0 && hit.distance <= max_distance))
        mismatch("rp_closest_points: a distance beyond the limit");
  }
  // World rays with a pixel cone, hostile ones included.
  void cone_rays(Bytes& in) {
    rp_ray ray = {{kCoordinates[in.below(6)], kCoordinates[in.below(6)], 50.0f},
                  {0, 0, -1},
                  0,
                  in.below(2) ? kInf : kCoordinates[in.below(12)]};
    rp_query query = {};
    const float widths[] = {0.0f, 0.01f, 1.0f, 1e30f, -1.0f, kNaN, kInf};
    query.pixel_width = widths[in.below(7)];
    query.pixel_spread = widths[in.below(7)];
    const bool valid = finite(query.pixel_width) && query.pixel_width >= 0 && finite(query.pixel_spread) &&
                       query.pixel_spread >= 0;
    rp_hit hit;
    const rp_result got = rp_intersect(scene_, &ray, 1, &hit, &query);
    expect(got, valid ? RP_OK : RP_ERROR_INVALID_ARGUMENT, "rp_intersect with a cone");
    if (got == RP_OK) check_hits({hit});
  }
  // New vertices for a mesh (mostly its own count), valid or not, placed or not.
  void update_mesh_vertices(Bytes& in) {
    const rp_id id = pick_id(in);
    auto it = model_.objects.find(id);
    const bool mesh = it != model_.objects.end() && it->second.kind == Kind::mesh;
    const size_t own = mesh ? it->second.vertex_count : 3;
    const size_t vertex_count = in.below(8) ? own : own + 1;
    std::vector<float> vertices;
    bool valid = vertex_count == own;
    float lo[3] = {kInf, kInf, kInf}, hi[3] = {-kInf, -kInf, -kInf};
    for (size_t v = 0; v < vertex_count; ++v)
      for (int k = 0; k < 3; ++k) {
        const float c = in.below(4) ? kCoordinates[in.below(6)] : kCoordinates[in.below(12)];
        vertices.push_back(c);
        valid = valid && finite(c) && within(c, c);
        lo[k] = std::fmin(lo[k], c);
        hi[k] = std::fmax(hi[k], c);
      }
    if (mesh && valid) {
      const std::vector<uint32_t>& t = it->second.indices;
      for (size_t i = 0; i + 2 < t.size() && valid; i += 3)
        for (int k = 0; k < 3; ++k) {
          const float a = vertices[3 * t[i] + k], b = vertices[3 * t[i + 1] + k], c = vertices[3 * t[i + 2] + k];
          valid = valid && double(std::fmax(a, std::fmax(b, c))) - double(std::fmin(a, std::fmin(b, c))) <= 1e9;
        }
      if (!vertex_count)
        for (int k = 0; k < 3; ++k) lo[k] = hi[k] = 0.0f;
      if (valid && it->second.transform >= 0) valid = placement_valid(size_t(it->second.transform), lo, hi);
    }
    const rp_result wanted = !mesh ? RP_ERROR_INVALID_OPERATION : valid ? RP_OK : RP_ERROR_INVALID_ARGUMENT;
    expect(rp_scene_update_mesh_vertices(scene_, id, vertices.empty() ? nullptr : vertices.data(), vertex_count, 0),
           wanted, "rp_scene_update_mesh_vertices");
    if (wanted == RP_OK)
      for (int k = 0; k < 3; ++k) {
        it->second.lo[k] = lo[k];
        it->second.hi[k] = hi[k];
      }
  }
  // What the registry says of an id: contained as the model has it, and a box with min <= max
  // (or empty) that contains a mesh's vertices when it is not placed.
  void ask(Bytes& in) {
    const rp_id id = pick_id(in);
    auto it = model_.objects.find(id);
    const bool known = it != model_.objects.end();
    if (rp_scene_contains(scene_, id) != (known ? 1 : 0)) mismatch("rp_scene_contains disagrees with the model");
    float lo[3], hi[3];
    expect(rp_scene_bounds(scene_, id, lo, hi), known ? RP_OK : RP_ERROR_INVALID_OPERATION, "rp_scene_bounds");
    if (!known) return;
    for (int k = 0; k < 3; ++k) {
      const bool empty = lo[k] == kInf && hi[k] == -kInf;
      if (!empty && !(lo[k] <= hi[k])) mismatch("rp_scene_bounds: min > max");
    }
    rp_scene_info info;
    if (rp_scene_stats(scene_, &info, sizeof info) != RP_OK) mismatch("rp_scene_stats failed");
    const size_t counted = info.spheres + info.aabbs + info.obbs + info.meshes + info.instances + info.capsules +
                           info.cylinders + info.custom + info.tapered_capsules + info.tapered_cylinders +
                           info.points + info.lines;  // meshes counts triangle meshes only
    if (counted != model_.objects.size()) mismatch("rp_scene_stats counts other objects than the model");
  }
  void update_spheres(Bytes& in) {
    const size_t n = 1 + in.below(2);
    std::vector<rp_sphere> spheres;
    std::vector<rp_id> ids;
    bool valid = true;
    for (size_t i = 0; i < n; ++i) {
      spheres.push_back(sphere(in, valid));
      ids.push_back(spheres.back().id);
    }
    const rp_result wanted = valid ? update_result(ids, Kind::sphere) : RP_ERROR_INVALID_ARGUMENT;
    expect(rp_scene_update_spheres(scene_, spheres.data(), n), wanted, "rp_scene_update_spheres");
  }
  void update_aabbs(Bytes& in) {
    bool valid = true;
    const rp_aabb box = aabb(in, valid);
    const rp_result wanted = valid ? update_result({box.id}, Kind::aabb) : RP_ERROR_INVALID_ARGUMENT;
    expect(rp_scene_update_aabbs(scene_, &box, 1), wanted, "rp_scene_update_aabbs");
  }
  void remove(Bytes& in) {
    const rp_id id = pick_id(in);
    const bool known = model_.objects.count(id) > 0;
    expect(rp_scene_remove(scene_, id), known ? RP_OK : RP_ERROR_INVALID_OPERATION, "rp_scene_remove");
    model_.objects.erase(id);
  }
  void set_enabled(Bytes& in) {
    const rp_id id = pick_id(in);
    const bool enabled = in.below(2) != 0;
    auto it = model_.objects.find(id);
    expect(rp_scene_set_enabled(scene_, id, enabled), it != model_.objects.end() ? RP_OK : RP_ERROR_INVALID_OPERATION,
           "rp_scene_set_enabled");
    if (it != model_.objects.end()) it->second.enabled = enabled;
  }
  // Origins near the objects' coordinates (which then all stay in range), non-finite ones, and one
  // from which every object would lie out of Embree's range (used only while an object has a
  // coordinate: a mesh, points or lines without vertices lie nowhere, so no origin is too far).
  void set_origin(Bytes& in) {
    const double origins[6][3] = {{0, 0, 0},    {20, -100, 1e6}, {1e6, 1e6, -1e6},
                                  {kNaN, 0, 0}, {0, kInf, 0},    {5e18, 0, 0}};
    size_t k = in.below(6);
    const bool somewhere = std::any_of(model_.objects.begin(), model_.objects.end(), [](const auto& entry) {
      const Object& o = entry.second;
      const bool by_vertices = o.kind == Kind::mesh || o.kind == Kind::points || o.kind == Kind::lines;
      return !by_vertices || o.vertex_count > 0;
    });
    if (k == 5 && !somewhere) k = 0;
    const rp_result wanted = k >= 3 ? RP_ERROR_INVALID_ARGUMENT : RP_OK;
    expect(rp_scene_set_origin(scene_, origins[k]), wanted, "rp_scene_set_origin");
    if (wanted == RP_OK) std::memcpy(model_.origin, origins[k], sizeof model_.origin);
  }
  // transform_of in double (k < 9), or a translation only a double holds (k = 9).
  static void transform_of_d(size_t k, double m[16]) {
    float f[16];
    transform_of(k < 9 ? k : 0, f);
    for (int i = 0; i < 16; ++i) m[i] = f[i];
    if (k == 9) m[12] = 1e7 + 0.125;
  }
  void set_transform(Bytes& in, bool in_double = false) {
    const rp_id id = pick_id(in);
    const size_t k = in_double ? in.below(10) : in.below(9);
    float m[16];
    double md[16];
    transform_of(k < 9 ? k : 0, m);
    transform_of_d(k, md);
    rp_result wanted = RP_OK;
    auto it = model_.objects.find(id);
    if (!transform_well_formed(k)) {
      wanted = RP_ERROR_INVALID_ARGUMENT;
    } else if (it == model_.objects.end() ||
               (it->second.kind != Kind::mesh && it->second.kind != Kind::instance && it->second.kind != Kind::points &&
                it->second.kind != Kind::lines)) {
      wanted = RP_ERROR_INVALID_OPERATION;
    } else {
      const float unit_lo[3] = {-1, -1, -1}, unit_hi[3] = {1, 1, 1};
      const bool mesh = it->second.kind != Kind::instance;
      wanted = placement_valid(k, mesh ? it->second.lo : unit_lo, mesh ? it->second.hi : unit_hi)
                   ? RP_OK
                   : RP_ERROR_INVALID_ARGUMENT;
    }
    if (in_double)
      expect(rp_scene_set_transform_d(scene_, id, md), wanted, "rp_scene_set_transform_d");
    else
      expect(rp_scene_set_transform(scene_, id, m), wanted, "rp_scene_set_transform");
    if (wanted == RP_OK && it->second.kind != Kind::instance) it->second.transform = int(k);
  }
  void add_instance(Bytes& in, bool in_double = false) {
    const rp_id id = pick_id(in);
    const size_t k = in_double ? in.below(10) : in.below(9);
    const bool committed = in.below(4) != 0;
    float m[16];
    double md[16];
    transform_of(k < 9 ? k : 0, m);
    transform_of_d(k, md);
    const float unit_lo[3] = {-1, -1, -1}, unit_hi[3] = {1, 1, 1};
    rp_result wanted = RP_OK;
    if (!transform_well_formed(k))
      wanted = RP_ERROR_INVALID_ARGUMENT;
    else if (!committed)
      wanted = RP_ERROR_INVALID_OPERATION;
    else if (ids_result({id}) != RP_OK)
      wanted = RP_ERROR_INVALID_OPERATION;
    else if (!placement_valid(k, unit_lo, unit_hi))
      wanted = RP_ERROR_INVALID_ARGUMENT;
    if (in_double)
      expect(rp_scene_add_instance_d(scene_, committed ? prototype_ : uncommitted_, md, id), wanted,
             "rp_scene_add_instance_d");
    else
      expect(rp_scene_add_instance(scene_, committed ? prototype_ : uncommitted_, m, id), wanted,
             "rp_scene_add_instance");
    if (wanted == RP_OK) added({id}, Kind::instance);
  }
  void set_mask(Bytes& in) {
    const rp_id id = pick_id(in);
    const uint32_t mask = kMasks[in.below(6)];
    auto it = model_.objects.find(id);
    expect(rp_scene_set_mask(scene_, id, mask), it != model_.objects.end() ? RP_OK : RP_ERROR_INVALID_OPERATION,
           "rp_scene_set_mask");
    if (it != model_.objects.end()) it->second.mask = mask;
  }
  // rp_select_rect with decoded arguments on the orthographic camera of pick(), and a masked pick
  // of the same clicks.
  void select(Bytes& in) {
    const rp_camera camera = ortho_camera(float(in.below(200)));
    float rect[4];
    for (float& v : rect) v = in.below(4) ? float(in.below(96)) - 16.0f : kCoordinates[in.below(12)];
    // 3 is unknown, yet within the enum's range: C++ may not load a value outside it (-1, say).
    const int mode_value = int(in.below(4));
    const rp_select_mode mode = static_cast<rp_select_mode>(mode_value);
    rp_query query{};
    query.mask = kMasks[in.below(6)];
    const size_t capacity = in.below(4) * 3;
    const double width = std::fabs(double(rect[2]) - rect[0]), height = std::fabs(double(rect[3]) - rect[1]);
    // VISIBLE picks every pixel centre: only on rectangles of a few thousand (the refusal of too
    // many is a bad-input test of its own).
    if (mode_value == RP_SELECT_VISIBLE && !((width + 1) * (height + 1) <= 65536.0)) return;
    std::vector<rp_id> ids(capacity + 1, 12345);
    size_t count = 99;
    const rp_result result =
        rp_select_rect(scene_, &camera, rect, mode, &query, capacity ? ids.data() : nullptr, capacity, &count);
    bool finite = true;
    for (float v : rect) finite = finite && std::isfinite(v);
    const bool reachable = within_reach(rect, 4);
    const bool known = mode_value >= 0 && mode_value <= 2;
    if (!known || !finite || !reachable) {
      expect(result, RP_ERROR_INVALID_ARGUMENT, "rp_select_rect");
      if (count != 99) mismatch("a refused rp_select_rect wrote its count");
      return;
    }
    expect(result, RP_OK, "rp_select_rect");
    if (ids[capacity] != 12345) mismatch("rp_select_rect wrote past its capacity");
    const size_t written = std::min(count, capacity);
    for (size_t j = 0; j < written; ++j) {
      if (j && ids[j - 1] >= ids[j]) mismatch("rp_select_rect's ids are not ascending");
      if (!answerable(ids[j], query.mask))
        mismatch("rp_select_rect selected id " + std::to_string(ids[j]) + ", disabled or outside the mask");
    }
    if (mode_value != RP_SELECT_VISIBLE || width * height > 4096.0) return;
    // VISIBLE is rp_pick_ids at every pixel centre inside the rectangle, edges included.
    const double x0 = std::fmin(rect[0], rect[2]), x1 = std::fmax(rect[0], rect[2]);
    const double y0 = std::fmin(rect[1], rect[3]), y1 = std::fmax(rect[1], rect[3]);
    std::vector<float> xy;
    for (double y = std::ceil(y0 - 0.5) + 0.5; y <= y1; ++y)
      for (double x = std::ceil(x0 - 0.5) + 0.5; x <= x1; ++x) xy.insert(xy.end(), {float(x), float(y)});
    std::vector<rp_id> seen(xy.size() / 2);
    if (x1 > x0 && y1 > y0 && !seen.empty())
      expect(rp_pick_ids(scene_, &camera, xy.data(), seen.size(), seen.data(), &query), RP_OK, "rp_pick_ids");
    else
      seen.clear();
    std::set<rp_id> want(seen.begin(), seen.end());
    want.erase(RP_INVALID_ID);
    if (count != want.size() || !std::equal(ids.begin(), ids.begin() + long(written), want.begin()))
      visible_with_ties(camera, rect, query, xy, seen, count, ids, written);
    std::vector<rp_hit> hits(seen.size());
    if (!hits.empty()) {
      expect(rp_pick(scene_, &camera, xy.data(), hits.size(), hits.data(), &query), RP_OK, "rp_pick");
      check_hits(hits, query.mask);
    }
  }
  // Coincident objects (the same surface, at exactly the same distance) tie, and which of them a
  // pick reports may depend on the batch it is traced in: Embree skips a node that starts where
  // the hit kept so far lies. So where VISIBLE and one batch of rp_pick_ids differ, VISIBLE must
  // still hold, at every pixel that hits, one of the objects nearest there, and only such objects.
  void visible_with_ties(const rp_camera& camera, const float rect[4], const rp_query& query,
                         const std::vector<float>& xy, const std::vector<rp_id>& seen, size_t count,
                         const std::vector<rp_id>& ids, size_t written) {
    std::vector<rp_id> visible(count + 1);  // never empty, so data() is never null
    size_t again = 0;
    expect(rp_select_rect(scene_, &camera, rect, RP_SELECT_VISIBLE, &query, visible.data(), count, &again), RP_OK,
           "rp_select_rect");
    if (again != count || !std::equal(ids.begin(), ids.begin() + long(written), visible.begin()))
      mismatch("RP_SELECT_VISIBLE answered the same rectangle twice differently");
    visible.resize(count);
    const std::set<rp_id> shown(visible.begin(), visible.end());
    constexpr size_t kMaxHits = 18;  // every id pick_id gives
    std::vector<rp_hit> all(seen.size() * kMaxHits);
    expect(rp_pick_all(scene_, &camera, xy.data(), seen.size(), kMaxHits, all.data(), &query), RP_OK, "rp_pick_all");
    std::set<rp_id> nearest_somewhere;
    for (size_t i = 0; i < seen.size(); ++i) {
      const rp_hit* at = &all[i * kMaxHits];
      if (seen[i] == RP_INVALID_ID) continue;
      bool one_shown = false, pick_among = false;
      for (size_t j = 0; j < kMaxHits && at[j].id != RP_INVALID_ID && at[j].distance == at[0].distance; ++j) {
        nearest_somewhere.insert(at[j].id);
        one_shown = one_shown || shown.count(at[j].id);
        pick_among = pick_among || at[j].id == seen[i];
      }
      if (!pick_among)
        mismatch("RP_SELECT_VISIBLE and rp_pick_ids differ, and rp_pick_ids' id " + std::to_string(seen[i]) +
                 " is not among rp_pick_all's nearest at its pixel");
      if (!one_shown)
        mismatch("RP_SELECT_VISIBLE holds none of the objects nearest at pixel " + std::to_string(i));
    }
    for (rp_id id : shown)
      if (!nearest_somewhere.count(id))
        mismatch("RP_SELECT_VISIBLE holds id " + std::to_string(id) + ", which no pixel has nearest");
  }
  // Whether the first n values of a rectangle lie within 1048576 viewports (64 px) of the 64 px
  // viewport, beyond which rp_select_rect refuses it.
  static bool within_reach(const float rect[4], int n) {
    for (int k = 0; k < n; ++k)
      if (!(std::fabs(rect[k] - 32.0f) <= 32.0f + 64.0f * 1048576.0f)) return false;
    return true;
  }
  static bool corner_rays_valid(const rp_camera& camera, const float rect[4]) {
    rp_ray ray;
    for (int k = 0; k < 4; ++k)
      if (rp_camera_ray(&camera, rect[k & 1 ? 2 : 0], rect[k & 2 ? 3 : 1], &ray) != RP_OK) return false;
    return true;
  }
  static rp_camera ortho_camera(float ahead) {
    rp_camera camera = {};
    for (int i = 0; i < 16; ++i) camera.view[i] = camera.projection[i] = (i % 5 == 0) ? 1.0f : 0.0f;
    camera.view[14] = -ahead;        // the world 0 to 200 ahead of the eye
    camera.projection[10] = -0.01f;  // an orthographic box 2 wide, 200 deep
    camera.viewport[2] = camera.viewport[3] = 64;
    return camera;
  }
  void commit() {
    expect(rp_scene_commit(scene_), RP_OK, "rp_scene_commit");
    model_.committed = true;
    std::memcpy(model_.committed_origin, model_.origin, sizeof model_.origin);
    model_.committed_enabled.clear();
    model_.committed_masks.clear();
    for (const auto& [id, object] : model_.objects)
      if (object.enabled) {
        model_.committed_enabled.insert(id);
        model_.committed_masks[id] = object.mask;
      }
  }
  // Points or lines, or an object removed since the last commit, whose kind the model forgot.
  bool maybe_wire(rp_id id) const {
    const auto it = model_.objects.find(id);
    return it == model_.objects.end() || it->second.kind == Kind::points || it->second.kind == Kind::lines;
  }
  // An id a query with this mask may answer: enabled at the last commit, and on a shared layer.
  bool answerable(rp_id id, uint32_t mask) const {
    if (!model_.committed_enabled.count(id)) return false;
    return mask == 0 || (model_.committed_masks.at(id) & mask) != 0;
  }
  void check_hits(const std::vector<rp_hit>& hits, uint32_t mask = 0) const {
    for (const rp_hit& hit : hits) {
      if (hit.id == RP_INVALID_ID) {
        if (!(hit.distance == kInf) || (hit.flags & ~RP_HIT_INVALID_INPUT)) mismatch("a miss is not written as one");
        continue;
      }
      if (!model_.committed_enabled.count(hit.id))
        mismatch("a hit on id " + std::to_string(hit.id) + ", which is not enabled at the last commit");
      if (!answerable(hit.id, mask)) mismatch("a hit on id " + std::to_string(hit.id) + " outside the query's mask");
      const float fields[] = {hit.distance,  hit.position[0], hit.position[1], hit.position[2], hit.normal[0],
                              hit.normal[1], hit.normal[2],   hit.uv[0],       hit.uv[1]};
      for (float field : fields)
        if (!std::isfinite(field)) mismatch("a hit field is not finite");
    }
  }
  void pick(Bytes& in) {
    rp_camera camera = ortho_camera(float(in.below(200)));
    if (in.below(8) == 0) camera.view[in.below(16)] = kCoordinates[in.below(12)];  // maybe garbage
    const size_t n = in.below(6);
    std::vector<float> xy;
    for (size_t i = 0; i < n; ++i) {
      xy.push_back(in.below(8) ? float(in.below(64)) : kCoordinates[in.below(12)]);
      xy.push_back(float(in.below(64)));
    }
    std::vector<rp_hit> hits(n);
    double traced[3] = {kNaN, kNaN, kNaN};
    rp_query query = {};
    query.traced_origin = traced;
    const rp_result result =
        rp_pick(scene_, &camera, xy.empty() ? nullptr : xy.data(), n, hits.data(), version_ >= 3 ? &query : nullptr);
    if (result == RP_OK && version_ >= 3)
      for (int k = 0; k < 3; ++k)
        if (!(traced[k] == model_.committed_origin[k]))
          mismatch("rp_pick traced another origin than the last committed");
    if (result == RP_OK)
      check_hits(hits);
    else if (result != RP_ERROR_INVALID_ARGUMENT)
      mismatch("rp_pick failed other than on its camera");
    pick_plane(camera, xy, result);
    more_queries(camera, xy, hits, result);
    describe_camera(camera, hits, result);
  }
  // rp_camera_get_info judges the camera as rp_pick did; every hit's eye distance is finite, and
  // at least the distance from the near plane less its own (an orthographic near may be negative).
  void describe_camera(const rp_camera& camera, const std::vector<rp_hit>& hits, rp_result pick_result) {
    rp_camera_info info;
    const rp_result described = rp_camera_get_info(&camera, &info);
    if ((described == RP_OK) != (pick_result == RP_OK)) mismatch("rp_camera_get_info judged the camera unlike rp_pick");
    if (described != RP_OK) return;
    if (!(info.far_distance > info.near_distance)) mismatch("rp_camera_get_info: far is not beyond near");
    for (const rp_hit& hit : hits) {
      float from_eye = 0;
      if (rp_camera_eye_distance(&camera, &hit, &from_eye) != RP_OK) mismatch("rp_camera_eye_distance failed");
      if (hit.id == RP_INVALID_ID ? from_eye != INFINITY : !std::isfinite(from_eye))
        mismatch("rp_camera_eye_distance: a hit's distance is not finite, or a miss's not infinite");
    }
  }
  // Issue 13's calls on the same camera and clicks, with a query made from what was decoded (no
  // bytes of their own, as for pick_plane): rp_pick_ids gives rp_pick's ids, rp_pick_all lists
  // distinct enabled objects nearest first with rp_pick's nearest at its head, and rp_select_rect
  // returns distinct enabled ids in ascending order in every mode.
  void more_queries(const rp_camera& camera, const std::vector<float>& xy, const std::vector<rp_hit>& plain,
                    rp_result pick_result) {
    const size_t n = xy.size() / 2;
    rp_query query{};
    query.flags = n % 2 ? RP_QUERY_CULL_BACK_FACES : 0;
    query.pick_radius = float(n % 3);
    const rp_id ignored = n && pick_result == RP_OK ? plain[0].id : 7;
    query.ignore = &ignored;
    query.ignore_count = n % 4 == 3 ? 1 : 0;
    const float* at = xy.empty() ? nullptr : xy.data();
    std::vector<rp_hit> hits(n);
    std::vector<rp_id> ids(n, 12345);
    const rp_result picked = rp_pick(scene_, &camera, at, n, hits.data(), &query);
    if (picked != pick_result) mismatch("rp_pick judged the camera differently with a query");
    if (rp_pick_ids(scene_, &camera, at, n, ids.data(), &query) != picked)
      mismatch("rp_pick_ids and rp_pick judged the camera differently");
    if (picked != RP_OK) return;
    check_hits(hits);
    for (size_t i = 0; i < n; ++i)
      if (ids[i] != hits[i].id) mismatch("rp_pick_ids gave another id than rp_pick");
    constexpr size_t kMaxHits = 3;
    std::vector<rp_hit> all(n * kMaxHits);
    query.pick_radius = 0;
    if (rp_pick_all(scene_, &camera, at, n, kMaxHits, all.data(), &query) != RP_OK)
      mismatch("rp_pick_all failed where rp_pick did not");
    if (rp_pick(scene_, &camera, at, n, hits.data(), &query) != RP_OK) mismatch("rp_pick failed the second time");
    check_hits(all);
    for (size_t i = 0; i < n; ++i) {
      const rp_hit* row = &all[i * kMaxHits];
      for (size_t j = 1; j < kMaxHits; ++j) {
        if (row[j].id == RP_INVALID_ID) continue;
        // Points and lines are ordered where they are met, t - radius, not at the distance
        // they report (raypick.h): only entries of other kinds are compared by distance.
        if (row[j - 1].id == RP_INVALID_ID ||
            (!maybe_wire(row[j - 1].id) && !maybe_wire(row[j].id) && row[j - 1].distance > row[j].distance))
          mismatch("rp_pick_all's entries are not nearest first");
        for (size_t k = 0; k < j; ++k)
          if (row[k].id == row[j].id) mismatch("rp_pick_all listed an object twice");
      }
      const bool tie = row[1].id != RP_INVALID_ID && row[1].distance == row[0].distance;
      if (!tie && row[0].id != hits[i].id) mismatch("rp_pick_all's first entry is not rp_pick's hit");
    }
    if (n == 0) return;
    const float rect[4] = {xy[0], xy[1], 64.0f - xy[0], 32.0f};
    // VISIBLE picks every pixel centre: only on rectangles of a few thousand.
    const bool small = std::fabs(rect[0]) <= 64.0f && std::fabs(rect[1]) <= 64.0f;
    for (rp_select_mode mode : {RP_SELECT_TOUCHING, RP_SELECT_ENCLOSED, RP_SELECT_VISIBLE}) {
      if (mode == RP_SELECT_VISIBLE && !small && std::isfinite(rect[0]) && std::isfinite(rect[1])) continue;
      std::vector<rp_id> selected(8);
      size_t count = 0;
      const rp_result result = rp_select_rect(scene_, &camera, rect, mode, &query, selected.data(), 8, &count);
      const bool finite = std::isfinite(rect[0]) && std::isfinite(rect[1]) && std::isfinite(rect[2]);
      const bool reachable = within_reach(rect, 3);
      if ((!finite || !reachable) && result != RP_ERROR_INVALID_ARGUMENT)
        mismatch("rp_select_rect took a non-finite or unreachable rectangle");
      // A VISIBLE rectangle may also span too many pixel centres, and one whose corner's ray
      // rp_camera_ray refuses (out of the traced range under a far-out view) is refused too.
      const bool refusable = mode == RP_SELECT_VISIBLE || !corner_rays_valid(camera, rect);
      if (finite && reachable && result != RP_OK && !(result == RP_ERROR_INVALID_ARGUMENT && refusable))
        mismatch("rp_select_rect failed where rp_pick did not");
      if (result != RP_OK) continue;
      selected.resize(std::min<size_t>(count, 8));
      for (size_t j = 0; j < selected.size(); ++j) {
        if (j && selected[j - 1] >= selected[j]) mismatch("rp_select_rect's ids are not ascending");
        if (!model_.committed_enabled.count(selected[j])) mismatch("rp_select_rect selected a disabled object");
      }
    }
  }
  // The same clicks on a plane made from what was decoded (no bytes of its own, so that saved
  // inputs decode as before): the camera is accepted or refused as rp_pick did, and each point is
  // finite exactly when its flag is 0.
  void pick_plane(const rp_camera& camera, const std::vector<float>& xy, rp_result pick_result) {
    const size_t n = xy.size() / 2;
    const float plane[4] = {0.0f, 0.3f, 1.0f, camera.view[14] + (n ? xy[0] : 0.0f)};
    std::vector<float> points(3 * n, 7.0f);
    std::vector<uint32_t> flags(n, 7u);
    const rp_result result =
        rp_pick_plane(&camera, plane, xy.empty() ? nullptr : xy.data(), n, points.data(), flags.data());
    if (!std::isfinite(plane[3])) {
      if (result != RP_ERROR_INVALID_ARGUMENT) mismatch("rp_pick_plane took a non-finite plane");
      return;
    }
    if (result != pick_result) mismatch("rp_pick_plane and rp_pick judged the camera differently");
    if (result != RP_OK) return;
    for (size_t i = 0; i < n; ++i) {
      const bool finite =
          std::isfinite(points[3 * i]) && std::isfinite(points[3 * i + 1]) && std::isfinite(points[3 * i + 2]);
      const bool nan = std::isnan(points[3 * i]) && std::isnan(points[3 * i + 1]) && std::isnan(points[3 * i + 2]);
      if (flags[i] == 0 ? !finite : (!nan || (flags[i] != RP_PLANE_MISS && flags[i] != RP_HIT_INVALID_INPUT)))
        mismatch("rp_pick_plane's point and flag disagree");
    }
  }
  void intersect(Bytes& in) {
    const size_t n = in.below(6);
    std::vector<rp_ray> rays;
    for (size_t i = 0; i < n; ++i) {
      rp_ray r;
      for (float& o : r.origin) o = in.below(4) ? float(in.below(64)) - 32.0f : kCoordinates[in.below(12)];
      for (float& d : r.direction) d = in.below(4) ? float(in.below(5)) - 2.0f : kCoordinates[in.below(12)];
      r.tmin = in.below(4) ? 0.0f : kCoordinates[in.below(12)];
      r.tmax = in.below(2) ? kInf : kSizes[in.below(9)];
      rays.push_back(r);
    }
    std::vector<rp_hit> hits(n);
    expect(rp_intersect(scene_, rays.empty() ? nullptr : rays.data(), n, hits.data(), nullptr), RP_OK, "rp_intersect");
    check_hits(hits);
  }

  int version_;
  CustomEngine engines_[2];  // outlive the scene, which calls them
  // Shared meshes' arrays and 16-bit indices, which outlive the scene (std::deque keeps them put).
  std::deque<std::vector<float>> kept_vertices_;
  std::deque<std::vector<uint32_t>> kept_indices_;
  std::deque<std::vector<uint16_t>> kept_narrow_;
  rp_scene scene_ = nullptr;
  rp_prototype prototype_ = nullptr, uncommitted_ = nullptr;
  Model model_;
};

rp_context shared_context() {
  static rp_context context = [] {
    rp_context_desc desc = {};
    desc.thread_count = 1;
    rp_context made = nullptr;
    if (rp_context_create(&desc, &made) != RP_OK) mismatch("rp_context_create failed");
    return made;
  }();
  return context;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const int version = size && data[0] == kVersion6   ? 6
                      : size && data[0] == kVersion5 ? 5
                      : size && data[0] == kVersion4 ? 4
                      : size && data[0] == kVersion3 ? 3
                      : size && data[0] == kVersion2 ? 2
                                                     : 1;
  Bytes in(version >= 2 ? data + 1 : data, version >= 2 ? size - 1 : size);
  Run run(shared_context(), version);
  for (int steps = 0; steps < 64 && !in.done(); ++steps) run.step(in);
  return 0;
}
