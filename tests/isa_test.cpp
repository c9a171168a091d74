// Every instruction-set path of Embree gives the same answers: the same random scenes (every
// object kind, instances included) picked through contexts forced onto sse2, sse4.2, avx, avx2
// and avx512 (those this CPU has), each answer judged against the double-precision reference,
// and the paths compared with one another.
#include "reference.hpp"

#include <glm/gtc/matrix_transform.hpp>

#include <cstdlib>
#include <memory>
#include <string>

using namespace rptest;

namespace {

struct Placed {
  glm::dmat3 rotation;
  double scale;
  dvec3 offset;
  rp_id id;
  glm::dmat4 world() const {
    glm::dmat4 m(rotation * scale);
    m[3] = glm::dvec4(offset, 1.0);
    return m;
  }
};

// Candidates of every object the ray may hit: the scenery itself and each placed copy of it,
// traced in the copy's own space and brought back to world distances and normals.
std::vector<Candidate> trace_all(const Reference& reference, const std::vector<Placed>& copies, const dvec3& o,
                                 const dvec3& d, double tmax) {
  std::vector<Candidate> all = reference.trace(o, d, 0.0, tmax);
  for (const Placed& copy : copies) {
    const glm::dmat3 to_local = glm::transpose(copy.rotation) / copy.scale;
    const dvec3 local_o = to_local * (o - copy.offset), local_d = glm::normalize(to_local * d);
    for (Candidate c : reference.trace(local_o, local_d, 0.0, tmax / copy.scale)) {
      c.id = copy.id;
      c.t *= copy.scale;
      c.normal = copy.rotation * c.normal;
      all.push_back(c);
    }
  }
  return all;
}

}  // namespace

TEST(CrossIsa, EveryInstructionSetPathGivesTheSameAnswers) {
  const WithoutConfigVariable without;  // it would override the ISA each context asks for
  const char* const isas[] = {"sse2", "sse4.2", "avx", "avx2", "avx512"};
  struct Path {
    std::string isa;
    rp_context context;
  };
  std::vector<Path> paths;
  for (const char* isa : isas) {
    const std::string config = std::string("isa=") + isa;
    rp_context_desc desc = {};
    desc.embree_config = config.c_str();
    rp_context context = nullptr;
    const rp_result result = rp_context_create(&desc, &context);
    if (result == RP_ERROR_UNSUPPORTED) {
      std::printf("[ cross-isa    ] %s: not on this CPU (%s)\n", isa, rp_last_error());
      continue;
    }
    ASSERT_EQ(result, RP_OK) << rp_last_error();
    paths.push_back(Path{isa, context});
  }
  ASSERT_GE(paths.size(), 3u) << "every x86-64 CPU Embree runs on has sse2, and any recent one sse4.2 and avx";

  std::mt19937_64 rng(20261216);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const int scenes = 3, cameras_per_scene = 9, clicks_per_camera = 8000;  // 216,000 clicks
  std::vector<Tally> tallies(paths.size());
  size_t clicks = 0;
  std::vector<size_t> same_id(paths.size(), 0), same_bits(paths.size(), 0);
  for (int s = 0; s < scenes; ++s) {
    Scenery scenery = random_scenery(rng);
    add_swept_shapes(rng, scenery);
    add_tapered_shapes(rng, scenery);
    const Reference reference(scenery);
    std::vector<Placed> copies;
    for (int k = 0; k < 4; ++k) {
      const glm::dvec3 axis = glm::normalize(glm::dvec3(unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5));
      const glm::dmat3 rotation(glm::rotate(glm::dmat4(1.0), 6.283 * unit(rng), axis));
      copies.push_back(Placed{rotation, 0.25 + 0.5 * unit(rng),
                              dvec3(120 * (unit(rng) - 0.5), 120 * (unit(rng) - 0.5), 120 * (unit(rng) - 0.5)),
                              rp_id(1000 + k)});
    }
    std::vector<std::unique_ptr<Scene>> picked;
    std::vector<rp_prototype> prototypes;
    for (const Path& path : paths) {
      picked.push_back(std::make_unique<Scene>(path.context));
      add_scenery(scenery, picked.back()->handle);
      rp_prototype prototype = nullptr;
      ASSERT_EQ(rp_prototype_create(path.context, &prototype), RP_OK);
      prototypes.push_back(prototype);
      add_scenery(scenery, prototype);
      for (const Placed& copy : copies) {
        glm::mat4 transform(copy.world());
        ASSERT_EQ(rp_scene_add_instance(*picked.back(), prototype, glm::value_ptr(transform), copy.id), RP_OK)
            << rp_last_error();
      }
      ASSERT_EQ(rp_scene_commit(*picked.back()), RP_OK);
    }
    for (int c = 0; c < cameras_per_scene; ++c) {
      const CameraCase camera = random_camera(rng, c % kCameraKinds);
      const float* vp = camera.camera.viewport;
      std::vector<float> xy;
      for (int i = 0; i < clicks_per_camera; ++i) {
        xy.push_back(static_cast<float>(vp[0] + unit(rng) * vp[2]));
        xy.push_back(static_cast<float>(vp[1] + unit(rng) * vp[3]));
      }
      std::vector<std::vector<rp_hit>> hits(paths.size(), std::vector<rp_hit>(clicks_per_camera));
      for (size_t p = 0; p < paths.size(); ++p)
        ASSERT_EQ(rp_pick(*picked[p], &camera.camera, xy.data(), clicks_per_camera, hits[p].data(), nullptr), RP_OK);
      for (int i = 0; i < clicks_per_camera; ++i) {
        rp_ray ray;
        ASSERT_EQ(rp_camera_ray(&camera.camera, xy[2 * i], xy[2 * i + 1], &ray), RP_OK);
        const dvec3 o(vec(ray.origin)), d(vec(ray.direction));
        const std::vector<Candidate> candidates = trace_all(reference, copies, o, d, ray.tmax);
        for (size_t p = 0; p < paths.size(); ++p) {
          const std::string what = paths[p].isa + " " + camera.name;
          judge(candidates, hits[p][i], o, d, tallies[p], what.c_str());
          same_id[p] += hits[p][i].id == hits.back()[i].id;
          same_bits[p] += same_hit_bits(hits[p][i], hits.back()[i]);
        }
        ++clicks;
      }
    }
    for (rp_prototype prototype : prototypes) rp_prototype_destroy(prototype);
  }
  const std::string widest = paths.back().isa;
  for (size_t p = 0; p < paths.size(); ++p) {
    report(("isa " + paths[p].isa).c_str(), tallies[p]);
    std::printf("[ cross-isa    ] %s against %s: %zu clicks, ids agree on %.4f%%, all bits on %.4f%%\n",
                paths[p].isa.c_str(), widest.c_str(), clicks, 100.0 * same_id[p] / clicks,
                100.0 * same_bits[p] / clicks);
    EXPECT_EQ(tallies[p].failed, 0u) << paths[p].isa;
    EXPECT_GE(double(same_id[p]) / clicks, 0.999) << paths[p].isa;
  }
  EXPECT_GE(clicks, 200000u);
  EXPECT_GE(tallies[0].hits, clicks / 3);
  for (const Path& path : paths) rp_context_destroy(path.context);
}
