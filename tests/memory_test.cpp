// Memory: an add, load or commit that cannot be allocated is RP_ERROR_OUT_OF_MEMORY and leaves
// the scene exactly as it was (in a child process whose address space is capped with
// setrlimit), and cycles of add, remove and commit leave the resident set flat.
#include "support.hpp"

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

using namespace rptest;

namespace {

size_t resident_bytes() {
  std::ifstream statm("/proc/self/statm");
  size_t pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * size_t(sysconf(_SC_PAGESIZE));
}

size_t address_space_bytes() {
  std::ifstream statm("/proc/self/statm");
  size_t pages = 0;
  statm >> pages;
  return pages * size_t(sysconf(_SC_PAGESIZE));
}

// Runs body in a child process and returns its exit code (or 128 + the signal that ended it).
template <class Body>
int in_child(const Body& body) {
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    const int code = body();
    std::fflush(nullptr);
    _exit(code);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr bool kSanitized = true;  // shadow memory and quarantines: neither limits nor RSS mean the same
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif
#else
constexpr bool kSanitized = false;
#endif

// A .glb of one mesh of `vertices` unindexed vertices (all zero), written by hand.
std::string big_glb(size_t vertices) {
  const size_t bytes = vertices * 12;
  std::string json =
      "{\"asset\":{\"version\":\"2.0\"},\"buffers\":[{\"byteLength\":" + std::to_string(bytes) +
      "}],\"bufferViews\":[{\"buffer\":0,\"byteLength\":" + std::to_string(bytes) +
      "}],\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":" + std::to_string(vertices) +
      ",\"type\":\"VEC3\"}],\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0}}]}],"
      "\"nodes\":[{\"mesh\":0}],\"scenes\":[{\"nodes\":[0]}],\"scene\":0}";
  while (json.size() % 4) json += ' ';
  std::string glb;
  auto put32 = [&](uint32_t v) { glb.append(reinterpret_cast<const char*>(&v), 4); };
  glb = "glTF";
  put32(2);
  put32(uint32_t(12 + 8 + json.size() + 8 + bytes));
  put32(uint32_t(json.size()));
  glb += "JSON" + json;
  put32(uint32_t(bytes));
  glb.append("BIN\0", 4);
  glb.append(bytes, '\0');
  return glb;
}

}  // namespace

TEST(Memory, OutOfMemoryIsReportedAndChangesNothing) {
  if (kSanitized) GTEST_SKIP() << "skipped under a sanitizer: its shadow memory takes the address space";
  const int code = in_child([] {
    rp_context context = nullptr;
    rp_context_desc desc = {};
    desc.thread_count = 1;
    if (rp_context_create(&desc, &context) != RP_OK) return 10;
    rp_scene scene = nullptr;
    if (rp_scene_create(context, &scene) != RP_OK) return 11;
    const rp_sphere ball = {{0, 0, -5}, 1, 1};
    if (rp_scene_add_spheres(scene, &ball, 1) != RP_OK || rp_scene_commit(scene) != RP_OK) return 12;
    const rp_hit before = intersect_one(scene, {0, 0, 0}, {0, 0, -1});
    // The inputs, made before the limit: 3M spheres, and a .glb of 6M vertices (72 MB).
    std::vector<rp_sphere> spheres(3000000);
    for (size_t i = 0; i < spheres.size(); ++i)
      spheres[i] = rp_sphere{{float(i % 2000) - 1000, float(i / 2000) - 750, -50}, 0.4f, rp_id(10 + i)};
    const std::string glb = big_glb(6000000);
    auto cap = [](size_t more) {  // the address space in use now, plus `more`
      const rlimit limit = {address_space_bytes() + more, RLIM_INFINITY};
      return setrlimit(RLIMIT_AS, &limit) == 0;
    };
    auto uncap = [] {
      const rlimit limit = {RLIM_INFINITY, RLIM_INFINITY};
      return setrlimit(RLIMIT_AS, &limit) == 0;
    };
    int failures = 0;
    auto expect_oom = [&](rp_result result, const char* what) {
      if (result == RP_ERROR_OUT_OF_MEMORY) {
        std::printf("[ memory       ] %s: %s\n", what, rp_last_error());
        return;
      }
      std::fprintf(stderr, "%s: %s, not out of memory (%s)\n", what, rp_result_string(result), rp_last_error());
      ++failures;
    };
    auto expect_unchanged = [&](const char* after) {
      if (rp_scene_commit(scene) != RP_OK) {
        std::fprintf(stderr, "after %s: the commit failed (%s)\n", after, rp_last_error());
        ++failures;
      }
      const rp_hit now = intersect_one(scene, {0, 0, 0}, {0, 0, -1});
      const rp_hit aside = intersect_one(scene, {3, 3, 0}, {0, 0, -1});  // where the 3M spheres would be
      if (!same_hit_bits(before, now) || aside.id != RP_INVALID_ID) {
        std::fprintf(stderr, "after %s: the scene changed\n", after);
        ++failures;
      }
    };

    if (!cap(size_t(128) << 20)) return 13;
    expect_oom(rp_scene_add_spheres(scene, spheres.data(), spheres.size()), "adding 3M spheres with 128 MiB to spare");
    expect_oom(rp_scene_add_gltf_memory(scene, glb.data(), glb.size(), nullptr, nullptr, nullptr),
               "loading a .glb of 6M vertices with 128 MiB to spare");
    if (!uncap()) return 14;
    expect_unchanged("the failed add and load");
    // The ids of the failed add are free.
    const rp_sphere reused = {{100, 100, 100}, 1, 10};
    if (rp_scene_add_spheres(scene, &reused, 1) != RP_OK || rp_scene_remove(scene, 10) != RP_OK) ++failures;

    // A commit that cannot be built: the last committed state stays, and the changes stay pending.
    if (rp_scene_add_spheres(scene, spheres.data(), spheres.size()) != RP_OK) return 15;
    if (!cap(size_t(48) << 20)) return 16;
    expect_oom(rp_scene_commit(scene), "committing 3M spheres with 48 MiB to spare");
    const rp_hit after_failed_commit = intersect_one(scene, {3, 3, 0}, {0, 0, -1});
    if (!same_hit_bits(before, intersect_one(scene, {0, 0, 0}, {0, 0, -1})) ||
        after_failed_commit.id != RP_INVALID_ID) {
      std::fprintf(stderr, "a failed commit changed what picks see\n");
      ++failures;
    }
    if (!uncap()) return 17;
    if (rp_scene_commit(scene) != RP_OK) {
      std::fprintf(stderr, "the commit with memory again failed: %s\n", rp_last_error());
      ++failures;
    } else if (intersect_one(scene, {-999.9f, -750, 0}, {0, 0, -1}).id != 10) {
      std::fprintf(stderr, "the pending spheres are not there after the commit that succeeded\n");
      ++failures;
    }
    rp_scene_destroy(scene);
    rp_context_destroy(context);
    return failures ? 20 : 0;
  });
  EXPECT_EQ(code, 0) << "the child process failed (codes 10-17: set-up; 20: a check; above 128: a signal)";
}

// 10,000 cycles of add, remove and commit leave the resident set where it was after a warm-up.
TEST(Memory, AddRemoveCommitCyclesLeaveResidentMemoryFlat) {
  if (kSanitized) GTEST_SKIP() << "skipped under a sanitizer: its quarantine holds freed memory on purpose";
  Context context(1);
  Scene scene(context);
  std::vector<rp_sphere> spheres(200);
  for (size_t i = 0; i < spheres.size(); ++i) spheres[i] = rp_sphere{{float(i), 0, -10}, 0.5f, rp_id(1000 + i)};
  const float vertices[] = {-1, -1, -5, 1, -1, -5, 0, 1, -5};
  const uint32_t indices[] = {0, 1, 2};
  auto cycle = [&](int k) {
    const rp_mesh mesh = {vertices, 3, 0, indices, 1, rp_id(5), nullptr, 0};
    ASSERT_EQ(rp_scene_add_spheres(scene, spheres.data(), spheres.size()), RP_OK);
    ASSERT_EQ(rp_scene_add_mesh(scene, &mesh), RP_OK);
    ASSERT_EQ(rp_scene_commit(scene), RP_OK);
    if (k % 2) {
      ASSERT_EQ(intersect_one(scene, {0, 0, 0}, {0, 0, -1}).id, 5u);
    }
    for (const rp_sphere& s : spheres) ASSERT_EQ(rp_scene_remove(scene, s.id), RP_OK);
    ASSERT_EQ(rp_scene_remove(scene, 5), RP_OK);
    ASSERT_EQ(rp_scene_commit(scene), RP_OK);
  };
  for (int k = 0; k < 1000; ++k) cycle(k);
  const size_t warm = resident_bytes();
  for (int k = 0; k < 10000; ++k) {
    cycle(k);
    if (::testing::Test::HasFatalFailure()) return;
  }
  const size_t end = resident_bytes();
  std::printf("[ memory       ] 10,000 cycles: resident %.1f MiB after warm-up, %.1f MiB after\n", warm / 1048576.0,
              end / 1048576.0);
  EXPECT_LT(end, warm + (size_t(16) << 20)) << "the resident set grew by more than 16 MiB";
}

// rp_context_memory_usage follows what scenes hold, and a context's memory_limit refuses an add,
// a load or a commit that would go over it, changing nothing.
TEST(Memory, UsageIsReportedAndTheLimitIsKept) {
  auto usage = [](rp_context context) {
    size_t bytes = 0;
    EXPECT_EQ(rp_context_memory_usage(context, &bytes), RP_OK);
    return bytes;
  };
  EXPECT_EQ(rp_context_memory_usage(nullptr, nullptr), RP_ERROR_INVALID_ARGUMENT);
  std::vector<rp_sphere> spheres(200000);
  for (size_t i = 0; i < spheres.size(); ++i)
    spheres[i] = rp_sphere{{float(i % 500) - 250, float(i / 500) - 200, -50}, 0.4f, rp_id(10 + i)};
  {
    Context context(1);
    const size_t empty = usage(context);
    Scene scene(context);
    ASSERT_EQ(rp_scene_add_spheres(scene, spheres.data(), spheres.size()), RP_OK);
    const size_t added = usage(context);
    EXPECT_GE(added, empty + spheres.size() * 24);  // the shapes and their ids at least
    ASSERT_EQ(rp_scene_commit(scene), RP_OK);
    const size_t committed = usage(context);
    EXPECT_GT(committed, added + spheres.size() * 24) << "the BLAS's copy and Embree's structure";
    std::printf("[ memory       ] 200k spheres: %.1f MiB added, %.1f MiB committed\n", (added - empty) / 1048576.0,
                (committed - empty) / 1048576.0);
    for (const rp_sphere& s : spheres) ASSERT_EQ(rp_scene_remove(scene, s.id), RP_OK);
    ASSERT_EQ(rp_scene_commit(scene), RP_OK);
    EXPECT_LT(usage(context), empty + (size_t(1) << 20)) << "what the removed spheres held is given back";
  }
  // A limit a little above an empty scene's usage: 200k spheres do not fit.
  Context probe(1);
  const size_t base = usage(probe);
  rp_context_desc desc = {};
  desc.thread_count = 1;
  desc.memory_limit = base + (size_t(4) << 20);
  rp_context limited = nullptr;
  ASSERT_EQ(rp_context_create(&desc, &limited), RP_OK);
  {
    Scene scene(limited);
    const rp_sphere ball = {{0, 0, -5}, 1, 1};
    ASSERT_EQ(rp_scene_add_spheres(scene, &ball, 1), RP_OK);
    ASSERT_EQ(rp_scene_commit(scene), RP_OK);
    const rp_hit before = intersect_one(scene, {0, 0, 0}, {0, 0, -1});
    const size_t held = usage(limited);
    EXPECT_EQ(rp_scene_add_spheres(scene, spheres.data(), spheres.size()), RP_ERROR_OUT_OF_MEMORY);
    EXPECT_NE(std::string(rp_last_error()).find("memory_limit"), std::string::npos) << rp_last_error();
    EXPECT_EQ(usage(limited), held);
    // 40k spheres fit as shapes (about 3 MiB with their registry entries), and their commit, which
    // copies them and builds Embree's structure, does not.
    ASSERT_EQ(rp_scene_add_spheres(scene, spheres.data(), 40000), RP_OK) << rp_last_error();
    EXPECT_EQ(rp_scene_commit(scene), RP_ERROR_OUT_OF_MEMORY);
    EXPECT_TRUE(same_hit_bits(before, intersect_one(scene, {0, 0, 0}, {0, 0, -1})));
    EXPECT_EQ(intersect_one(scene, {-250, -200, 0}, {0, 0, -1}).id, RP_INVALID_ID) << "the failed commit published";
    // An accessor without data (zeros) claiming 10M vertices counts against the limit too.
    const std::string zeros =
        "{\"asset\":{\"version\":\"2.0\"},\"accessors\":[{\"componentType\":5126,\"count\":10000000,"
        "\"type\":\"VEC3\"}],\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0}}]}],"
        "\"nodes\":[{\"mesh\":0}],\"scenes\":[{\"nodes\":[0]}]}";
    rp_gltf_desc gltf = {100, 0, nullptr, nullptr, nullptr, nullptr, 0, 0};
    EXPECT_EQ(rp_scene_add_gltf_memory(scene, zeros.data(), zeros.size(), nullptr, &gltf, nullptr),
              RP_ERROR_OUT_OF_MEMORY);
    EXPECT_NE(std::string(rp_last_error()).find("glTF in memory: out of memory: a glTF accessor's values"),
              std::string::npos)
        << rp_last_error();
    for (int i = 0; i < 40000; ++i) ASSERT_EQ(rp_scene_remove(scene, rp_id(10 + i)), RP_OK);
    ASSERT_EQ(rp_scene_commit(scene), RP_OK);
    EXPECT_TRUE(same_hit_bits(before, intersect_one(scene, {0, 0, 0}, {0, 0, -1})));
  }
  rp_context_destroy(limited);
}

// A commit that refits moved shapes or new mesh vertices in place and also builds a top level of
// new instances, under a limit that the top level goes over: RP_ERROR_OUT_OF_MEMORY, and queries still
// see the shapes and the mesh where the last commit put them.
TEST(Memory, ACommitRefusedForMemoryPublishesNoneOfItsRefits) {
  constexpr size_t kSpheres = 100;
  constexpr rp_id kMesh = 5000;
  const std::vector<uint32_t> square = {0, 1, 2, 0, 2, 3};
  auto spheres_at = [&](float z) {
    std::vector<rp_sphere> spheres;
    for (size_t i = 0; i < kSpheres; ++i) spheres.push_back({{float(i) * 3, 0, z}, 1, rp_id(1 + i)});
    return spheres;
  };
  auto move_spheres = [&](rp_scene scene, float z) {
    const std::vector<rp_sphere> spheres = spheres_at(z);
    ASSERT_EQ(rp_scene_update_spheres(scene, spheres.data(), spheres.size()), RP_OK) << rp_last_error();
  };
  auto move_mesh = [&](rp_scene scene, float z) {
    const std::vector<float> v = {-1, 10, z, 1, 10, z, 1, 12, z, -1, 12, z};
    ASSERT_EQ(rp_scene_update_mesh_vertices(scene, kMesh, v.data(), 4, 0), RP_OK) << rp_last_error();
  };
  auto usage = [](rp_context context) {
    size_t bytes = 0;
    EXPECT_EQ(rp_context_memory_usage(context, &bytes), RP_OK);
    return bytes;
  };
  // Both moved (refitted in place from their second move on), then moved again with 4,000 new
  // instances; returns the usage before and after that last commit, and its result.
  struct Outcome {
    size_t before_commit, after_commit;
    rp_result result;
    float sphere_distance, mesh_distance;
  };
  auto run = [&](size_t limit) {
    rp_context_desc desc = {};
    desc.thread_count = 1;
    desc.memory_limit = limit;
    rp_context context = nullptr;
    EXPECT_EQ(rp_context_create(&desc, &context), RP_OK);
    Outcome outcome = {};
    {
      Scene scene(context);
      Prototype prototype(context);
      const std::vector<rp_sphere> start = spheres_at(-10);
      EXPECT_EQ(rp_scene_add_spheres(scene, start.data(), start.size()), RP_OK);
      const std::vector<float> v = {-1, 10, -10, 1, 10, -10, 1, 12, -10, -1, 12, -10};
      const rp_mesh mesh = {v.data(), 4, 0, square.data(), 2, kMesh, nullptr, 0};
      EXPECT_EQ(rp_scene_add_mesh(scene, &mesh), RP_OK);
      EXPECT_EQ(rp_scene_commit(scene), RP_OK) << rp_last_error();
      for (float z : {-20.0f, -10.0f}) {
        move_spheres(scene, z);
        move_mesh(scene, z);
        EXPECT_EQ(rp_scene_commit(scene), RP_OK) << rp_last_error();
      }
      rp_scene_info info = {};
      EXPECT_EQ(rp_scene_stats(scene, &info, sizeof info), RP_OK);
      EXPECT_TRUE(info.last_commit_refitted) << "the second move is refitted in place";
      commit_sphere_prototype(prototype, 0.1f);
      move_spheres(scene, -30);
      move_mesh(scene, -30);
      for (int i = 0; i < 4000; ++i) {
        const float at[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, float(i % 100), 100.0f + float(i / 100), -50, 1};
        EXPECT_EQ(rp_scene_add_instance(scene, prototype, at, rp_id(100000 + i)), RP_OK) << rp_last_error();
      }
      outcome.before_commit = usage(context);
      outcome.result = rp_scene_commit(scene);
      outcome.after_commit = usage(context);
      outcome.sphere_distance = intersect_one(scene, {0, 0, 0}, {0, 0, -1}).distance;
      outcome.mesh_distance = intersect_one(scene, {0, 11, 0}, {0, 0, -1}).distance;
    }
    rp_context_destroy(context);
    return outcome;
  };
  const Outcome free = run(0);
  ASSERT_EQ(free.result, RP_OK);
  EXPECT_FLOAT_EQ(free.sphere_distance, 29.0f);
  EXPECT_NEAR(free.mesh_distance, 30.0f, 1e-4f);
  ASSERT_GT(free.after_commit, free.before_commit + 100000) << "the top level of 4,000 instances";
  const Outcome limited = run(free.before_commit + (free.after_commit - free.before_commit) / 2);
  EXPECT_EQ(limited.result, RP_ERROR_OUT_OF_MEMORY) << rp_last_error();
  EXPECT_FLOAT_EQ(limited.sphere_distance, 9.0f) << "the refused commit's sphere refit was published";
  EXPECT_NEAR(limited.mesh_distance, 10.0f, 1e-5f) << "the refused commit's mesh refit was published";
}
