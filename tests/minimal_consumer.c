/* The minimal build (meson -Dgltf=disabled -Dmeshopt=disabled -Ddraco=disabled): everything but
   glTF works, and a glTF load returns RP_ERROR_UNSUPPORTED naming the option, adding nothing. */
#include <raypick/raypick.h>

#include <stdio.h>
#include <string.h>

static int failures = 0;
static void check(int ok, const char* what) {
  if (!ok) {
    fprintf(stderr, "minimal consumer: FAILED %s (%s)\n", what, rp_last_error());
    ++failures;
  }
}

int main(void) {
  rp_context context = NULL;
  rp_scene scene = NULL;
  check(rp_context_create(NULL, &context) == RP_OK && rp_scene_create(context, &scene) == RP_OK, "a scene");
  const rp_sphere sphere = {{0, 0, -5}, 1, 7};
  const float vertices[9] = {-1, -1, -10, 1, -1, -10, 0, 1, -10};
  const uint16_t corners[3] = {0, 1, 2};
  rp_mesh mesh;
  memset(&mesh, 0, sizeof mesh);
  mesh.vertices = vertices;
  mesh.vertex_count = 3;
  mesh.indices16 = corners;
  mesh.triangle_count = 1;
  mesh.id = 8;
  check(rp_scene_add_spheres(scene, &sphere, 1) == RP_OK && rp_scene_add_mesh(scene, &mesh) == RP_OK, "adds");
  const char gltf[] = "{\"asset\":{\"version\":\"2.0\"}}";
  check(rp_scene_add_gltf_memory(scene, gltf, sizeof gltf - 1, NULL, NULL, NULL) == RP_ERROR_UNSUPPORTED,
        "glTF refused");
  check(strstr(rp_last_error(), "-Dgltf=disabled") != NULL, "the message names -Dgltf=disabled");
  check(rp_scene_add_gltf(scene, "level.glb", NULL, NULL) == RP_ERROR_UNSUPPORTED, "a glTF file refused");
  check(rp_scene_contains(scene, 0) == 0, "nothing added");
  check(rp_scene_commit(scene) == RP_OK, "commit");
  const rp_ray rays[2] = {{{0, 0, 0}, {0, 0, -1}, 0, 1e30f}, {{0.5f, -0.9f, 0}, {0, 0, -1}, 0, 1e30f}};
  rp_hit hits[2];
  check(rp_intersect(scene, rays, 2, hits, NULL) == RP_OK, "intersect");
  check(hits[0].id == 7 && hits[1].id == 8, "the sphere, then the 16-bit mesh");
  rp_scene_destroy(scene);
  rp_context_destroy(context);
  printf("minimal consumer: %s\n", failures ? "FAILED" : "ok");
  return failures ? 1 : 0;
}
