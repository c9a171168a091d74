/* What an engine does: include the installed header, link through raypick.pc, pick. Built with
   -std=c99 -Wall -Wextra -pedantic -Werror by tests/run. Exit code 0 means every check passed. */
#include <raypick/raypick.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

static int failures = 0;

static void check(int ok, const char* what) {
  if (!ok) {
    fprintf(stderr, "c99 consumer: FAILED: %s (%s)\n", what, rp_last_error());
    ++failures;
  }
}

int main(void) {
  rp_context context = NULL;
  rp_scene scene = NULL;
  rp_context_desc desc = {0};
  rp_sphere spheres[2] = {{{0.0f, 0.0f, -5.0f}, 1.0f, 11}, {{3.0f, 0.0f, -5.0f}, 1.0f, 12}};
  rp_camera camera;
  rp_query query = {0};
  float xy[4] = {50.0f, 50.0f, 0.0f, 0.0f};
  rp_hit hits[2];
  rp_sphere bad = {{0.0f, 0.0f, 0.0f}, -1.0f, 13};
  static float many_xy[2 * 1000]; /* a batch large enough to be sorted and traced on the threads */
  static rp_hit many_hits[1000];
  int i, many_hit = 0;
  rp_id ids[2] = {0, 0}, ignored = 11, selected[4];
  rp_hit through[2 * 3];
  float rect[4] = {40.0f, 40.0f, 60.0f, 60.0f};
  size_t count = 0;
  /* Camera at the origin looking down -Z, 90 degrees, near 0.1, far 100 (column-major). */
  const float n = 0.1f, f = 100.0f;
  memset(&camera, 0, sizeof camera);
  camera.view[0] = camera.view[5] = camera.view[10] = camera.view[15] = 1.0f;
  camera.projection[0] = 1.0f;
  camera.projection[5] = 1.0f;
  camera.projection[10] = -(f + n) / (f - n);
  camera.projection[11] = -1.0f;
  camera.projection[14] = -2.0f * f * n / (f - n);
  camera.viewport[2] = 100.0f;
  camera.viewport[3] = 100.0f;

  check(rp_version() == RAYPICK_VERSION_MAJOR * 10000u + RAYPICK_VERSION_MINOR * 100u + RAYPICK_VERSION_PATCH,
        "rp_version matches the header");
  check(rp_context_create(&desc, &context) == RP_OK, "rp_context_create");
  check(rp_scene_create(context, &scene) == RP_OK, "rp_scene_create");
  check(rp_scene_add_spheres(scene, spheres, 2) == RP_OK, "rp_scene_add_spheres");
  check(rp_scene_add_spheres(scene, &bad, 1) == RP_ERROR_INVALID_ARGUMENT, "a negative radius is rejected");
  check(strstr(rp_last_error(), "spheres[0].radius is -1") != NULL, "the message names the field");
  check(rp_scene_commit(scene) == RP_OK, "rp_scene_commit");
  check(rp_pick(scene, &camera, xy, 2, hits, &query) == RP_OK, "rp_pick");
  check(hits[0].id == 11, "the centre click hits sphere 11");
  check(fabsf(hits[0].distance - 3.9f) < 1e-5f, "distance from the near plane");
  check(fabsf(hits[0].normal[2] - 1.0f) < 1e-5f, "normal faces the camera");
  check(hits[1].id == RP_INVALID_ID && isinf(hits[1].distance), "the corner click misses");
  for (i = 0; i < 1000; ++i) {
    many_xy[2 * i] = 45.0f + (float)(i % 10);
    many_xy[2 * i + 1] = 45.0f + (float)(i / 100);
  }
  check(rp_pick(scene, &camera, many_xy, 1000, many_hits, NULL) == RP_OK, "rp_pick of 1000 clicks");
  for (i = 0; i < 1000; ++i) many_hit += many_hits[i].id == 11;
  check(many_hit == 1000, "every click near the centre hits sphere 11");
  /* Issue 13's calls (0.2): ids, click-through, masks and ignore lists, marquee. */
  check(rp_pick_ids(scene, &camera, xy, 2, ids, NULL) == RP_OK && ids[0] == 11 && ids[1] == RP_INVALID_ID,
        "rp_pick_ids");
  check(rp_pick_all(scene, &camera, xy, 2, 3, through, NULL) == RP_OK && through[0].id == 11 &&
            through[1].id == RP_INVALID_ID && through[3].id == RP_INVALID_ID,
        "rp_pick_all");
  query.ignore = &ignored;
  query.ignore_count = 1;
  check(rp_pick_ids(scene, &camera, xy, 1, ids, &query) == RP_OK && ids[0] == RP_INVALID_ID, "an ignore list");
  query.ignore_count = 0;
  query.mask = 2u;
  check(rp_scene_set_mask(scene, 11, 1u) == RP_OK && rp_scene_commit(scene) == RP_OK, "rp_scene_set_mask");
  check(rp_pick_ids(scene, &camera, xy, 1, ids, &query) == RP_OK && ids[0] == RP_INVALID_ID, "a mask");
  check(rp_select_rect(scene, &camera, rect, RP_SELECT_TOUCHING, NULL, selected, 4, &count) == RP_OK && count == 1 &&
            selected[0] == 11,
        "rp_select_rect");
  check(rp_select_rect(scene, &camera, rect, (rp_select_mode)7, NULL, selected, 4, &count) == RP_ERROR_INVALID_ARGUMENT,
        "an unknown marquee mode is refused");
  /* Issue 15's (0.3): the engine's own thread, deforming meshes, camera checks, scene queries. */
  {
    rp_context caller = NULL;
    rp_scene own = NULL;
    rp_context_desc caller_desc = {0};
    const float square[12] = {-1, -1, -5, 1, -1, -5, 1, 1, -5, -1, 1, -5};
    float moved[12];
    const uint32_t corners[6] = {0, 1, 2, 0, 2, 3};
    rp_mesh mesh = {0};
    rp_camera_info info;
    rp_scene_info stats;
    float eye = 0.0f, lo[3], hi[3];
    caller_desc.threading = RP_THREADS_CALLER;
    mesh.vertices = square;
    mesh.vertex_count = 4;
    mesh.indices = corners;
    mesh.triangle_count = 2;
    mesh.id = 21;
    for (i = 0; i < 12; ++i) moved[i] = i % 3 == 2 ? -8.0f : square[i];
    check(rp_context_create(&caller_desc, &caller) == RP_OK, "a context on the calling thread");
    check(rp_scene_create(caller, &own) == RP_OK && rp_scene_add_mesh(own, &mesh) == RP_OK, "a mesh");
    check(rp_scene_update_mesh_vertices(own, 21, moved, 4, 0) == RP_OK && rp_scene_commit(own) == RP_OK,
          "rp_scene_update_mesh_vertices");
    check(rp_pick(own, &camera, xy, 1, hits, NULL) == RP_OK && fabsf(hits[0].distance - 7.9f) < 1e-5f,
          "the new vertices are picked");
    check(rp_camera_eye_distance(&camera, &hits[0], &eye) == RP_OK && fabsf(eye - 8.0f) < 1e-5f, "the eye distance");
    check(rp_camera_get_info(&camera, &info) == RP_OK && fabsf(info.near_distance - 0.1f) < 1e-6f && !info.reversed_z,
          "rp_camera_get_info");
    check(rp_scene_contains(own, 21) && !rp_scene_contains(own, 22), "rp_scene_contains");
    check(rp_scene_bounds(own, 21, lo, hi) == RP_OK && lo[2] == -8.0f && hi[0] == 1.0f, "rp_scene_bounds");
    check(rp_scene_stats(own, &stats, sizeof stats) == RP_OK && stats.meshes == 1 && stats.deforming_meshes == 1,
          "rp_scene_stats");
    /* Issue 23's (0.4): a mesh placed in double 1e7 out, picked under an origin near it. */
    {
      const double far[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 1e7 + 0.25, 0, 0, 1};
      const double origin[3] = {1e7, 0, 0};
      double traced[3] = {0, 0, 0}, dlo[3], dhi[3];
      rp_query query = {0};
      query.traced_origin = traced;
      check(rp_scene_set_transform_d(own, 21, far) == RP_OK && rp_scene_set_origin(own, origin) == RP_OK &&
                rp_scene_commit(own) == RP_OK,
            "rp_scene_set_transform_d and rp_scene_set_origin");
      check(rp_scene_bounds_d(own, 21, dlo, dhi) == RP_OK && dlo[0] == 1e7 - 0.75 && dhi[0] == 1e7 + 1.25,
            "rp_scene_bounds_d");
      check(rp_scene_bounds(own, 21, lo, hi) == RP_OK && lo[0] == -0.75f && hi[0] == 1.25f,
            "rp_scene_bounds relative to the origin");
      /* The camera looks along -z from 0, 0, 0 relative to the origin: 0.25 m across from before. */
      check(rp_pick(own, &camera, xy, 1, hits, &query) == RP_OK && hits[0].id == 21 && traced[0] == 1e7 &&
                fabsf(hits[0].distance - 7.9f) < 1e-5f,
            "a pick under the origin, and the origin it traced");
      check(rp_scene_stats(own, &stats, sizeof stats) == RP_OK && stats.origin[0] == 1e7, "the committed origin");
    }
    rp_scene_destroy(own);
    /* Issue 25's (0.6): a point within 4 pixels, and the nearest surface. */
    {
      rp_scene dots = NULL;
      const float at[3] = {0.05f, 0, -10};
      const float near_dot[3] = {0.05f, 2, -10};
      rp_points points = {0};
      rp_hit closest;
      points.positions = at;
      points.count = 1;
      points.pixel_radius = 4;
      points.id = 31;
      check(rp_scene_create(caller, &dots) == RP_OK && rp_scene_add_points(dots, &points) == RP_OK &&
                rp_scene_commit(dots) == RP_OK,
            "rp_scene_add_points");
      check(rp_pick(dots, &camera, xy, 1, hits, NULL) == RP_OK && hits[0].id == 31 && hits[0].primitive == 0,
            "a point picked within its pixel radius");
      check(rp_closest_points(dots, near_dot, 1, INFINITY, &closest, NULL) == RP_OK && closest.id == 31 &&
                fabsf(closest.distance - 2.0f) < 1e-6f,
            "rp_closest_points");
      rp_scene_destroy(dots);
    }
    rp_context_destroy(caller);
  }
  printf("c99 consumer: %s (raypick %u, %s)\n", failures ? "FAILED" : "ok", (unsigned)rp_version(),
         rp_result_string(RP_OK));
  rp_scene_destroy(scene);
  rp_context_destroy(context);
  return failures ? 1 : 0;
}
