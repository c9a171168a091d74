// EXT_meshopt_compression files written with meshoptimizer's own encoder: every mode and filter,
// fallback buffers with no data, the decoded data or zeros, required or only used, .glb and .gltf.
// Each must pick bit-identically to the uncompressed file holding what its streams decode to, and
// that file must be the sphere it encodes; corrupt streams are refused and change nothing.
#include "compressed_gltf.hpp"
#include "support.hpp"

#include <gmock/gmock.h>

#include <sstream>

using namespace rptest;
using ::testing::HasSubstr;

namespace {

rp_result add_memory(rp_scene scene, const std::string& bytes, rp_id base, rp_gltf_info* info = nullptr) {
  rp_gltf_desc desc = {base, 0, nullptr, nullptr, nullptr, nullptr, 0, 0};
  return rp_scene_add_gltf_memory(scene, bytes.data(), bytes.size(), nullptr, &desc, info);
}

std::vector<MeshoptVariant> every_variant() {
  std::vector<MeshoptVariant> variants;
  for (Positions p : {Positions::Float, Positions::Exponential, Positions::Octahedral, Positions::Quaternion})
    for (Indices i : {Indices::Triangles32, Indices::Triangles16, Indices::Sequence16})
      for (Fallback f : {Fallback::NoData, Fallback::Decoded, Fallback::Zeros})
        for (bool required : {true, false})
          for (bool glb : {true, false}) {
            if (f == Fallback::NoData && !required) continue;  // a loader without it could read nothing
            variants.push_back({p, i, f, required, glb});
          }
  return variants;
}

// Loads a written pair's two files (node 0 gets id 10), each the 32 x 16 UV sphere in one
// instance of one mesh, and commits both.
void load_and_commit(const WrittenPair& files, rp_scene compressed, rp_scene reference) {
  rp_gltf_info info = {}, reference_info = {};
  ASSERT_EQ(add_memory(compressed, files.compressed, 10, &info), RP_OK) << rp_last_error();
  ASSERT_EQ(add_memory(reference, files.reference, 10, &reference_info), RP_OK) << rp_last_error();
  EXPECT_EQ(info.instance_count, 1u);
  EXPECT_EQ(info.mesh_count, 1u);
  EXPECT_EQ(info.triangle_count, 32u * 16 * 2);
  EXPECT_EQ(reference_info.triangle_count, info.triangle_count);
  ASSERT_EQ(rp_scene_commit(compressed), RP_OK);
  ASSERT_EQ(rp_scene_commit(reference), RP_OK);
}

std::string hit_difference(const rp_hit& got, const rp_hit& want) {
  std::ostringstream out;
  out << "id " << got.id << " vs " << want.id << ", distance " << got.distance << " vs " << want.distance
      << ", primitive " << got.primitive << " vs " << want.primitive << ", part " << got.part << " vs " << want.part
      << ", flags " << got.flags << " vs " << want.flags << ", p " << got.position[0] << "," << got.position[1] << ","
      << got.position[2] << " vs " << want.position[0] << "," << want.position[1] << "," << want.position[2] << ", n "
      << got.normal[0] << " vs " << want.normal[0] << ", uv " << got.uv[0] << "," << got.uv[1] << " vs " << want.uv[0]
      << "," << want.uv[1];
  return out.str();
}

}  // namespace

TEST(MeshoptWritten, EveryModeFilterAndFallbackPicksAsItsDecodedData) {
  Context context;
  const std::vector<rp_ray> rays = rays_into_sphere(glm::vec3(0), 1.0f, 400);
  size_t variants = 0, compared = 0;
  for (const MeshoptVariant& variant : every_variant()) {
    SCOPED_TRACE(variant.name());
    const WrittenPair files = meshopt_sphere(variant);
    Scene compressed(context), reference(context);
    load_and_commit(files, compressed, reference);
    if (HasFatalFailure()) return;
    const float radius = variant_radius(variant);
    std::vector<rp_ray> scaled(rays);
    for (rp_ray& r : scaled)
      for (float& o : r.origin) o *= radius;
    const std::vector<rp_hit> got = intersect_batch(compressed, scaled), want = intersect_batch(reference, scaled);
    for (size_t i = 0; i < scaled.size(); ++i) {
      ASSERT_TRUE(same_hit_bits(got[i], want[i])) << "ray " << i << ": " << hit_difference(got[i], want[i]);
      // The decoded sphere is the one encoded: 3 radii from its surface, within its faceting
      // (1 - cos(pi / 16) of the radius) and the filter's rounding.
      ASSERT_EQ(got[i].id, 10u) << "ray " << i;
      const glm::vec3 o = vec(scaled[i].origin), d = glm::normalize(vec(scaled[i].direction));
      const float expected =
          -glm::dot(o, d) - std::sqrt(radius * radius - (glm::dot(o, o) - glm::dot(o, d) * glm::dot(o, d)));
      ASSERT_NEAR(got[i].distance, expected, 0.02f * radius) << "ray " << i;
      ++compared;
    }
    ++variants;
  }
  EXPECT_EQ(variants, 4u * 3 * 5 * 2);
  std::printf("[ meshopt    ] %zu written variants, %zu rays, each bit-identical to its decoded data\n", variants,
              compared);
}

// Draco's encoder, every form: with indices and without them (they are optional, and the decoded
// faces then need an index accessor of their own), required or used, .glb and .gltf.
TEST(DracoWritten, EveryFormPicksAsItsDecodedData) {
  Context context;
  const std::vector<rp_ray> rays = rays_into_sphere(glm::vec3(0), 1.0f, 400);
  size_t variants = 0;
  for (bool indices : {true, false})
    for (bool required : {true, false})
      for (bool glb : {true, false}) {
        const DracoVariant variant = {indices, required, glb};
        SCOPED_TRACE(variant.name());
        const WrittenPair files = draco_sphere(variant);
        Scene compressed(context), reference(context);
        load_and_commit(files, compressed, reference);
        if (HasFatalFailure()) return;
        const std::vector<rp_hit> got = intersect_batch(compressed, rays), want = intersect_batch(reference, rays);
        for (size_t i = 0; i < rays.size(); ++i) {
          ASSERT_EQ(got[i].id, 10u) << "ray " << i;
          ASSERT_TRUE(same_hit_bits(got[i], want[i])) << "ray " << i << ": " << hit_difference(got[i], want[i]);
        }
        ++variants;
      }
  std::printf("[ compressed ] %zu Draco forms, %zu rays each, bit-identical to their decoded data\n", variants,
              rays.size());
}

// Each corruption of the float/triangles32 file, and what it must be refused with.
struct Corruption {
  const char* name;
  std::function<void(json&, std::vector<unsigned char>&)> edit;
  const char* message;
};

TEST(MeshoptWritten, CorruptStreamsAreParseErrorsThatChangeNothing) {
  auto view_ext = [](json& d, int view) -> json& {
    return d["bufferViews"][view]["extensions"]["EXT_meshopt_compression"];
  };
  const std::vector<Corruption> corruptions = {
      {"vertex stream header", [](json&, std::vector<unsigned char>& s) { s[0] = 0x00; },
       "the ATTRIBUTES stream does not decode (meshoptimizer error"},
      {"index stream cut short",
       [&](json& d, std::vector<unsigned char>&) {
         view_ext(d, 1)["byteLength"] = view_ext(d, 1)["byteLength"].get<int>() - 4;
       },
       "the TRIANGLES stream does not decode"},
      {"vertex stream cut short",
       [&](json& d, std::vector<unsigned char>&) {
         view_ext(d, 0)["byteLength"] = view_ext(d, 0)["byteLength"].get<int>() - 8;
       },
       "the ATTRIBUTES stream does not decode"},
      {"count past the view", [&](json& d, std::vector<unsigned char>&) { view_ext(d, 0)["count"] = 600; },
       "bytes overflow the view's byteLength"},
      {"count no stream could hold",
       [&](json& d, std::vector<unsigned char>&) {
         view_ext(d, 0)["count"] = 1000000000;
         d["bufferViews"][0]["byteLength"] = int64_t(12000000000);
       },
       "1000000000 elements of 12 bytes cannot come from a stream of"},
      {"view claiming a terabyte past a small stream",
       [&](json& d, std::vector<unsigned char>&) {
         d["bufferViews"][0]["byteLength"] = int64_t(1) << 40;
         d["accessors"][0]["count"] = 100000000;  // reads past what the stream decodes
       },
       "accessor 0"},
      {"unknown mode", [&](json& d, std::vector<unsigned char>&) { view_ext(d, 0)["mode"] = "STRIPS"; },
       "bufferViews[0].extensions.EXT_meshopt_compression.mode is \"STRIPS\"; it must be one of ATTRIBUTES, "
       "TRIANGLES, INDICES"},
      {"unknown filter", [&](json& d, std::vector<unsigned char>&) { view_ext(d, 0)["filter"] = "SPHERICAL"; },
       "filter is \"SPHERICAL\""},
      {"filter on indices", [&](json& d, std::vector<unsigned char>&) { view_ext(d, 1)["filter"] = "OCTAHEDRAL"; },
       "filter OCTAHEDRAL applies to mode ATTRIBUTES only, not TRIANGLES"},
      {"attribute stride 6", [&](json& d, std::vector<unsigned char>&) { view_ext(d, 0)["byteStride"] = 6; },
       "byteStride is 6; mode ATTRIBUTES needs a multiple of 4 up to 256"},
      {"quaternions of 12 bytes",
       [&](json& d, std::vector<unsigned char>&) { view_ext(d, 0)["filter"] = "QUATERNION"; },
       "byteStride is 12; filter QUATERNION needs 8"},
      {"index stride 3", [&](json& d, std::vector<unsigned char>&) { view_ext(d, 1)["byteStride"] = 3; },
       "byteStride is 3; mode TRIANGLES needs 2 or 4"},
      {"triangles of 2 corners", [&](json& d, std::vector<unsigned char>&) { view_ext(d, 1)["count"] = 3071; },
       "count is 3071; TRIANGLES needs a multiple of 3"},
      {"stream buffer out of range", [&](json& d, std::vector<unsigned char>&) { view_ext(d, 0)["buffer"] = 7; },
       "EXT_meshopt_compression.buffer 7 is out of range (the file has 2)"},
      {"stream past its buffer", [&](json& d, std::vector<unsigned char>&) { view_ext(d, 1)["byteOffset"] = 1 << 20; },
       "run past the"},
      {"stream offset beyond every integer",
       [&](json& d, std::vector<unsigned char>&) { view_ext(d, 1)["byteOffset"] = 1e300; }, "run past the"},
      {"required count missing", [&](json& d, std::vector<unsigned char>&) { view_ext(d, 0).erase("count"); },
       "EXT_meshopt_compression.count is missing; it is required"},
      {"fallback not a boolean",
       [](json& d, std::vector<unsigned char>&) {
         d["buffers"][1]["extensions"]["EXT_meshopt_compression"]["fallback"] = 1;
       },
       "buffers[1].extensions.EXT_meshopt_compression.fallback is 1; it must be a boolean"},
      {"extensions not an object", [](json& d, std::vector<unsigned char>&) { d["bufferViews"][0]["extensions"] = 5; },
       "bufferViews[0].extensions is 5; it must be an object"},
  };
  Context context;
  Scene scene(context);
  const rp_sphere marker = {{0, 0, 0}, 5.0f, 1000};
  ASSERT_EQ(rp_scene_add_spheres(scene, &marker, 1), RP_OK);
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  const rp_hit before = intersect_one(scene, glm::vec3(0, 0, 20), glm::vec3(0, 0, -1));
  for (bool glb : {true, false})
    for (const Corruption& corruption : corruptions) {
      SCOPED_TRACE(std::string(corruption.name) + (glb ? " (glb)" : " (gltf)"));
      const MeshoptVariant variant = {Positions::Float, Indices::Triangles32, Fallback::NoData, true, glb};
      const std::string bytes = meshopt_sphere(variant, corruption.edit).compressed;
      rp_gltf_info info = {99, 99, 99, 99, 99, 99, 99, 99};
      EXPECT_EQ(add_memory(scene, bytes, 0, &info), RP_ERROR_PARSE);
      EXPECT_THAT(rp_last_error(), HasSubstr(corruption.message));
      EXPECT_EQ(info.instance_count, 99u);  // untouched
      ASSERT_EQ(rp_scene_commit(scene), RP_OK);
      EXPECT_TRUE(same_hit_bits(intersect_one(scene, glm::vec3(0, 0, 20), glm::vec3(0, 0, -1)), before));
    }
  // Node 0's id is still free: nothing of any failed load was added.
  const MeshoptVariant good = {Positions::Float, Indices::Triangles32, Fallback::NoData, true, true};
  EXPECT_EQ(add_memory(scene, meshopt_sphere(good).compressed, 0), RP_OK) << rp_last_error();
}

TEST(MeshoptWritten, DecodedIndicesAreCheckedLikeUncompressedOnes) {
  // A stream that decodes to an index past the last vertex: the accessor checks still apply.
  Context context;
  Scene scene(context);
  const MeshoptVariant variant = {Positions::Float, Indices::Sequence16, Fallback::NoData, true, true};
  const std::string bytes = meshopt_sphere(variant, [](json& d, std::vector<unsigned char>&) {
                              d["accessors"][0]["count"] = 100;  // fewer vertices than the indices use
                            }).compressed;
  EXPECT_EQ(add_memory(scene, bytes, 0), RP_ERROR_PARSE);
  EXPECT_THAT(rp_last_error(), HasSubstr("but POSITION has 100 vertices"));
}

TEST(MeshoptWritten, OnlyThePlacedMeshesAreDecoded) {
  // A corrupt stream that no placed mesh reads is never decoded, so it cannot fail the load.
  Context context;
  Scene scene(context);
  const MeshoptVariant variant = {Positions::Float, Indices::Triangles32, Fallback::NoData, true, true};
  const std::string bytes = meshopt_sphere(variant, [](json& d, std::vector<unsigned char>& s) {
                              s[0] = 0x00;
                              d["scenes"][0]["nodes"] = json::array();
                            }).compressed;
  rp_gltf_info info = {};
  EXPECT_EQ(add_memory(scene, bytes, 0, &info), RP_OK) << rp_last_error();
  EXPECT_EQ(info.instance_count, 0u);
}
