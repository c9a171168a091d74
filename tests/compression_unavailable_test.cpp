// A raypick built without meshoptimizer or Draco (meson -Dmeshopt=disabled, -Ddraco=disabled):
// files using those extensions are refused with RP_ERROR_UNSUPPORTED naming the build option, and
// change nothing; the same geometry uncompressed loads and picks. Built instead of the compressed-
// glTF tests when either is off (the files are still written with the encoders).
#include "compressed_gltf.hpp"
#include "support.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

using namespace rptest;
using ::testing::HasSubstr;

namespace {

rp_result add_memory(rp_scene scene, const std::string& bytes, rp_id base) {
  rp_gltf_desc desc = {base, 0, nullptr, nullptr, nullptr, nullptr, 0, 0};
  return rp_scene_add_gltf_memory(scene, bytes.data(), bytes.size(), nullptr, &desc, nullptr);
}

void expect_refused_then_reference_loads(const WrittenPair& files, bool available, const char* words) {
  Context context;
  Scene scene(context);
  const rp_sphere marker = {{0, 0, -50}, 1, 77};
  ASSERT_EQ(rp_scene_add_spheres(scene, &marker, 1), RP_OK);
  const rp_result result = add_memory(scene, files.compressed, 10);
  if (available) {
    EXPECT_EQ(result, RP_OK) << rp_last_error();
  } else {
    EXPECT_EQ(result, RP_ERROR_UNSUPPORTED);
    EXPECT_THAT(rp_last_error(), HasSubstr(words));
    EXPECT_EQ(rp_scene_contains(scene, 10), 0);  // nothing of the file was added
    ASSERT_EQ(add_memory(scene, files.reference, 10), RP_OK) << rp_last_error();
  }
  ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  EXPECT_EQ(intersect_one(scene, {0, 0, 5}, {0, 0, -1}).id, 10u);
  EXPECT_EQ(intersect_one(scene, {0, 0, -40}, {0, 0, -1}).id, 77u);
}

}  // namespace

TEST(CompressionUnavailable, MeshoptFilesAreRefusedNamingTheBuildOption) {
#ifdef RAYPICK_WITHOUT_MESHOPT
  const bool available = false;
#else
  const bool available = true;
#endif
  for (bool glb : {false, true}) {
    const MeshoptVariant variant{Positions::Float, Indices::Triangles32, Fallback::NoData, true, glb};
    SCOPED_TRACE(variant.name());
    expect_refused_then_reference_loads(meshopt_sphere(variant), available,
                                        "built without meshoptimizer (meson -Dmeshopt=disabled)");
  }
}

TEST(CompressionUnavailable, DracoFilesAreRefusedNamingTheBuildOption) {
#ifdef RAYPICK_WITHOUT_DRACO
  const bool available = false;
#else
  const bool available = true;
#endif
  for (bool glb : {false, true}) {
    const DracoVariant variant{true, true, glb};
    SCOPED_TRACE(variant.name());
    expect_refused_then_reference_loads(draco_sphere(variant), available,
                                        "built without Draco (meson -Ddraco=disabled)");
  }
}
