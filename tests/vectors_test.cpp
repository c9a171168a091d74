// raypick against every published test vector in tests/vectors (format: tests/vectors/README.md),
// and the vectors against their generator: regenerated, they must be the committed files.
#include "compressed_gltf.hpp"
#include "support.hpp"

#include <nlohmann/json.hpp>

#include <gmock/gmock.h>

#include <algorithm>

using namespace rptest;
using nlohmann::json;

namespace {

const std::filesystem::path kVectors = RAYPICK_VECTORS_DIR;

std::vector<std::filesystem::path> vector_files() {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(kVectors))
    if (entry.path().extension() == ".json") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

std::vector<float> floats_of(const json& array) { return array.get<std::vector<float>>(); }

void fill3(float* out, const json& v) {
  for (int k = 0; k < 3; ++k) out[k] = v[k].get<float>();
}

// Adds a scene or prototype section's shapes and meshes through the given calls.
template <class Target>
void add_shapes(Target target, const json& section, rp_result (*spheres)(Target, const rp_sphere*, size_t),
                rp_result (*aabbs)(Target, const rp_aabb*, size_t), rp_result (*obbs)(Target, const rp_obb*, size_t),
                rp_result (*mesh)(Target, const rp_mesh*)) {
  std::vector<rp_sphere> s;
  for (const json& x : section["spheres"]) {
    rp_sphere v;
    fill3(v.center, x["center"]);
    v.radius = x["radius"].get<float>();
    v.id = x["id"].get<rp_id>();
    s.push_back(v);
  }
  ASSERT_EQ(spheres(target, s.data(), s.size()), RP_OK) << rp_last_error();
  std::vector<rp_aabb> a;
  for (const json& x : section["aabbs"]) {
    rp_aabb v;
    fill3(v.min, x["min"]);
    fill3(v.max, x["max"]);
    v.id = x["id"].get<rp_id>();
    a.push_back(v);
  }
  ASSERT_EQ(aabbs(target, a.data(), a.size()), RP_OK) << rp_last_error();
  std::vector<rp_obb> o;
  for (const json& x : section["obbs"]) {
    rp_obb v;
    fill3(v.center, x["center"]);
    fill3(v.half_extents, x["half_extents"]);
    for (int k = 0; k < 4; ++k) v.rotation[k] = x["rotation"][k].get<float>();
    v.id = x["id"].get<rp_id>();
    o.push_back(v);
  }
  ASSERT_EQ(obbs(target, o.data(), o.size()), RP_OK) << rp_last_error();
  for (const json& x : section["meshes"]) {
    const std::vector<float> vertices = floats_of(x["vertices"]);
    const std::vector<uint32_t> triangles = x["triangles"].get<std::vector<uint32_t>>();
    const rp_mesh m = {vertices.data(),  vertices.size() / 3,  0,
                       triangles.data(), triangles.size() / 3, x["id"].get<rp_id>(), nullptr, 0};
    ASSERT_EQ(mesh(target, &m), RP_OK) << rp_last_error();
  }
}

rp_camera camera_of(const json& c) {
  rp_camera camera;
  const std::vector<float> view = floats_of(c["view"]), projection = floats_of(c["projection"]),
                           viewport = floats_of(c["viewport"]);
  std::copy(view.begin(), view.end(), camera.view);
  std::copy(projection.begin(), projection.end(), camera.projection);
  std::copy(viewport.begin(), viewport.end(), camera.viewport);
  camera.flags = c["flags"].get<uint32_t>();
  return camera;
}

bool matches(const rp_hit& hit, const json& e) {
  if (e["id"].is_null()) return hit.id == RP_INVALID_ID;
  return hit.id == e["id"].get<rp_id>() &&
         std::fabs(double(hit.distance) - e["distance"].get<double>()) <= e["tolerance"].get<double>();
}

// The expectation, or, for a near-tie, one of its alternatives.
bool agrees(const rp_hit& hit, const json& e, size_t& by_alternative) {
  if (matches(hit, e)) return true;
  if (e["near_tie"].get<bool>())
    for (const json& a : e["also"])
      if (matches(hit, a)) {
        ++by_alternative;
        return true;
      }
  return false;
}

std::string describe(const rp_hit& hit) {
  return hit.id == RP_INVALID_ID ? std::string("a miss")
                                 : "id " + std::to_string(hit.id) + " at " + std::to_string(hit.distance);
}

}  // namespace

TEST(Vectors, RaypickAgreesWithEveryVector) {
  const std::vector<std::filesystem::path> files = vector_files();
  ASSERT_GE(files.size(), 5u) << kVectors;
  size_t cases = 0, near_ties = 0, by_alternative = 0, hits = 0;
  Context context;
  for (const auto& path : files) {
    SCOPED_TRACE(path.filename().string());
    const json document = json::parse(read_file(path));
    ASSERT_EQ(document["format"], "raypick test vectors 1");
    Scene scene(context);
    const json& section = document["scene"];
    add_shapes<rp_scene>(scene, section, rp_scene_add_spheres, rp_scene_add_aabbs, rp_scene_add_obbs,
                         rp_scene_add_mesh);
    std::vector<std::unique_ptr<Prototype>> prototypes;
    for (const json& p : section["prototypes"]) {
      prototypes.push_back(std::make_unique<Prototype>(context));
      add_shapes<rp_prototype>(*prototypes.back(), p, rp_prototype_add_spheres, rp_prototype_add_aabbs,
                               rp_prototype_add_obbs, rp_prototype_add_mesh);
      ASSERT_EQ(rp_prototype_commit(*prototypes.back()), RP_OK);
    }
    for (const json& i : section["instances"]) {
      const std::vector<float> m = floats_of(i["transform"]);
      ASSERT_EQ(rp_scene_add_instance(scene, *prototypes[i["prototype"].get<size_t>()], m.data(), i["id"].get<rp_id>()),
                RP_OK)
          << rp_last_error();
    }
    ASSERT_EQ(rp_scene_commit(scene), RP_OK);
    std::vector<rp_camera> cameras;
    for (const json& c : document["cameras"]) cameras.push_back(camera_of(c));

    for (const json& c : document["camera_rays"]) {
      rp_ray ray;
      ASSERT_EQ(rp_camera_ray(&cameras[c["camera"].get<size_t>()], c["x"].get<float>(), c["y"].get<float>(), &ray),
                RP_OK);
      const json& e = c["expect"];
      const double tolerance = e["tolerance"].get<double>();
      for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(ray.origin[k], e["origin"][k].get<double>(), tolerance) << c.dump();
        EXPECT_NEAR(ray.direction[k], e["direction"][k].get<double>(), 1e-6) << c.dump();
      }
      if (e["tmax"].is_null())
        EXPECT_EQ(ray.tmax, INFINITY) << c.dump();
      else
        EXPECT_NEAR(ray.tmax, e["tmax"].get<double>(), 1e-6 * e["tmax"].get<double>()) << c.dump();
      ++cases;
    }
    // Clicks in one batch per camera.
    for (size_t k = 0; k < cameras.size(); ++k) {
      std::vector<float> xy;
      std::vector<const json*> expected;
      for (const json& c : document["clicks"])
        if (c["camera"].get<size_t>() == k) {
          xy.insert(xy.end(), {c["x"].get<float>(), c["y"].get<float>()});
          expected.push_back(&c);
        }
      const std::vector<rp_hit> got = pick_batch(scene, cameras[k], xy);
      for (size_t i = 0; i < got.size(); ++i) {
        const json& e = (*expected[i])["expect"];
        EXPECT_TRUE(agrees(got[i], e, by_alternative)) << expected[i]->dump() << ": raypick gives " << describe(got[i]);
        near_ties += e["near_tie"].get<bool>();
        hits += got[i].id != RP_INVALID_ID;
        ++cases;
      }
    }
    std::vector<rp_ray> rays;
    for (const json& r : document["rays"]) {
      rp_ray ray;
      fill3(ray.origin, r["origin"]);
      fill3(ray.direction, r["direction"]);
      ray.tmin = r["tmin"].get<float>();
      ray.tmax = r["tmax"].is_null() ? INFINITY : r["tmax"].get<float>();
      rays.push_back(ray);
    }
    const std::vector<rp_hit> got = intersect_batch(scene, rays);
    for (size_t i = 0; i < got.size(); ++i) {
      const json& e = document["rays"][i]["expect"];
      EXPECT_TRUE(agrees(got[i], e, by_alternative))
          << document["rays"][i].dump() << ": raypick gives " << describe(got[i]);
      near_ties += e["near_tie"].get<bool>();
      hits += got[i].id != RP_INVALID_ID;
      ++cases;
    }
    for (const json& p : document.value("plane_clicks", json::array())) {
      const std::vector<float> plane = floats_of(p["plane"]);
      const float xy[2] = {p["x"].get<float>(), p["y"].get<float>()};
      float point[3];
      uint32_t flags = 0;
      ASSERT_EQ(rp_pick_plane(&cameras[p["camera"].get<size_t>()], plane.data(), xy, 1, point, &flags), RP_OK);
      const json& e = p["expect"];
      if (e["point"].is_null()) {
        EXPECT_EQ(flags, RP_PLANE_MISS) << p.dump();
      } else {
        EXPECT_EQ(flags, 0u) << p.dump();
        for (int k = 0; k < 3; ++k)
          EXPECT_NEAR(point[k], e["point"][k].get<double>(), e["tolerance"].get<double>()) << p.dump();
      }
      ++cases;
    }
  }
  std::printf(
      "[ vectors    ] %zu files, %zu cases (%zu hits), %zu near-ties or grazes (%zu answered by an alternative)\n",
      files.size(), cases, hits, near_ties, by_alternative);
  EXPECT_GE(cases, 10000u);
}

// The first place where two documents differ beyond float rounding, or "" when they agree:
// numbers within 1e-6 relative, everything else equal; where either side marks a near-tie, the
// expectation itself may differ (another compiler's last bits can move a graze across a margin).
std::string difference(const json& a, const json& b, const std::string& where) {
  if (a.is_number() && b.is_number()) {
    const double x = a.get<double>(), y = b.get<double>();
    return std::fabs(x - y) <= 1e-6 * (1 + std::fabs(x)) ? "" : where + ": " + a.dump() + " against " + b.dump();
  }
  if (a.type() != b.type() || a.size() != b.size())
    return where + ": " + a.dump().substr(0, 80) + " against " + b.dump().substr(0, 80);
  if (a.is_object()) {
    if (a.contains("near_tie") && (a["near_tie"] == true || b["near_tie"] == true)) return "";
    for (auto it = a.begin(); it != a.end(); ++it) {
      if (!b.contains(it.key())) return where + "." + it.key() + " is missing";
      const std::string d = difference(it.value(), b[it.key()], where + "." + it.key());
      if (!d.empty()) return d;
    }
    return "";
  }
  if (a.is_array()) {
    for (size_t i = 0; i < a.size(); ++i) {
      const std::string d = difference(a[i], b[i], where + "[" + std::to_string(i) + "]");
      if (!d.empty()) return d;
    }
    return "";
  }
  return a == b ? "" : where + ": " + a.dump() + " against " + b.dump();
}

TEST(Vectors, TheCommittedFilesAreWhatTheGeneratorWrites) {
  // Byte for byte where compiler and libm round as the writer's did; to float rounding elsewhere.
  TempDir dir("vectors");
  std::string output;
  ASSERT_EQ(run_command(std::string(RAYPICK_MAKE_VECTORS) + " " + dir.path().string(), output), 0) << output;
  size_t compared = 0, identical = 0;
  for (const auto& written : std::filesystem::directory_iterator(dir.path())) {
    const auto committed = kVectors / written.path().filename();
    ASSERT_TRUE(std::filesystem::exists(committed))
        << committed << " is not committed (run make_vectors tests/vectors)";
    const std::string now = read_file(written.path()), then = read_file(committed);
    identical += now == then;
    EXPECT_EQ(difference(json::parse(now), json::parse(then), written.path().filename().string()), "")
        << "the generator now writes something else: regenerate with make_vectors tests/vectors";
    ++compared;
  }
  EXPECT_EQ(compared, vector_files().size());
  std::printf("[ vectors    ] regenerated: %zu files, %zu byte for byte, the rest to float rounding\n", compared,
              identical);
}
