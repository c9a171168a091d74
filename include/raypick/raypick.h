/* raypick: batches of screen-space mouse picks answered with Intel Embree.
 *
 * One header, C99, usable from C and C++. No Embree, GLM or tinygltf type appears here.
 *
 * Typical use:
 *   rp_context ctx; rp_context_create(NULL, &ctx);
 *   rp_scene scene; rp_scene_create(ctx, &scene);
 *   rp_scene_add_spheres(scene, spheres, n); rp_scene_commit(scene);
 *   rp_pick(scene, &camera, xy, clicks, hits, NULL);   (every frame)
 *   rp_scene_destroy(scene); rp_context_destroy(ctx);
 *
 * Conventions:
 * - Matrices are 16 floats, column-major (OpenGL and GLM memory layout): element (row r, column c)
 *   is m[c * 4 + r]; points are column vectors, clip = projection * view * world.
 * - Ids are the caller's 64-bit values, unique within a scene; RP_INVALID_ID is never an id.
 * - Every fallible call returns rp_result and writes its outputs only on RP_OK. On failure,
 *   rp_last_error() holds a message that names what was wrong ("spheres[17].radius is -1").
 * - No call ever lets a C++ exception escape, and no call aborts the process on bad input.
 *
 * Threads: every function may be called from any thread. Calls that change one scene (add, update,
 * remove, commit...) are serialised internally, and picks may run concurrently with them and with
 * each other: a pick sees the state of the last commit that finished before it started. A pick
 * never waits for a commit that rebuilds. It may wait for one refit: a commit whose only changes
 * are moved spheres and boxes or new mesh vertices (rp_scene_update_mesh_vertices) refits their
 * structures in place if no query is using them at that moment (else it rebuilds copies), and a
 * pick that starts during that refit waits until it is done: never longer than the refit itself,
 * which rp_stats.refits counts. The only calls that must not overlap any other call on the same
 * handle are the destroy functions. Where a context's work runs (its own TBB pool, the calling
 * thread only, or the engine's job system) is rp_context_desc.threading.
 *
 * Platforms: Linux on x86-64, built with GCC or Clang (the library uses ifunc-based function
 * clones, a GNU version script and x86 CPU checks). Everything compiler-specific sits behind one
 * header of macros with portable fallbacks (src/core/compiler.hpp); meson -Dportable=true uses
 * none of it, and tests/run builds and tests that with Clang, so that a Windows, macOS or ARM64
 * port starts from code that builds. There is no Windows build yet.
 *
 * ABI rules. The soversion (libraypick.so.N, set in meson.build) goes up whenever a program built
 * against an earlier header of the same soversion could misbehave with this library:
 * - functions are only added; an existing function's parameters and meaning never change;
 * - enum values and #define values never change; new ones are added;
 * - the element structs of arrays (rp_sphere, rp_aabb, rp_obb, rp_capsule, rp_cylinder,
 *   rp_tapered_capsule, rp_tapered_cylinder, rp_ray, rp_hit) never change;
 * - a struct written with a size the caller passes (rp_stats, rp_scene_info) may grow at its end;
 * - any other struct (rp_context_desc, rp_query, rp_gltf_desc, rp_gltf_info, rp_gltf_node,
 *   rp_context_info, rp_camera, rp_camera_info, rp_mesh) only grows by fields appended at its
 *   end, whose zero value keeps the earlier behaviour, and each such growth bumps the soversion:
 *   rebuilding a program that zero-initialises its structs is then all it takes.
 * RAYPICK_VERSION_MINOR goes up with every release that adds anything, PATCH with fixes only.
 */
#ifndef RAYPICK_RAYPICK_H
#define RAYPICK_RAYPICK_H

#include <stddef.h>
#include <stdint.h>

/* RAYPICK_STATIC: linking libraypick.a (meson -Dstatic=true; its raypick.pc defines it), whose
   functions stay hidden inside the program or plugin that links them. */
#if defined(__GNUC__) && !defined(RAYPICK_STATIC)
#define RP_API __attribute__((visibility("default")))
#else
#define RP_API
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* ---- Version ------------------------------------------------------------------------------ */

#define RAYPICK_VERSION_MAJOR 0
#define RAYPICK_VERSION_MINOR 8
#define RAYPICK_VERSION_PATCH 0

/* The version of the library actually linked: MAJOR*10000 + MINOR*100 + PATCH. Compare it with
   the macros above to detect a header/library mismatch. */
RP_API uint32_t rp_version(void);

/* ---- Results and errors ------------------------------------------------------------------- */

typedef enum rp_result {
  RP_OK = 0,
  RP_ERROR_INVALID_ARGUMENT = 1,  /* NULL pointer or handle, NaN/Inf, negative radius, min>max, bad index... */
  RP_ERROR_INVALID_OPERATION = 2, /* duplicate or unknown id, RP_INVALID_ID used as an id... */
  RP_ERROR_OUT_OF_MEMORY = 3,     /* an allocation failed, or rp_context_desc.memory_limit would be exceeded */
  RP_ERROR_IO = 4,                /* file missing or unreadable */
  RP_ERROR_PARSE = 5,             /* malformed file */
  RP_ERROR_UNSUPPORTED = 6,       /* e.g. a required glTF extension that is not implemented */
  RP_ERROR_INTERNAL = 7           /* a bug in raypick or an Embree failure; the message has the details */
} rp_result;

/* A short English name for a result code ("invalid argument"). Static string, never NULL; an
   unknown value gives "unknown result". */
RP_API const char* rp_result_string(rp_result result);

/* This thread's message for its last failed call, never NULL ("" before any failure). Successful
   calls leave it unchanged. Valid until this thread's next failing raypick call. */
RP_API const char* rp_last_error(void);

/* Called on the failing thread, after rp_last_error() is set, for every failed call. NULL removes
   the callback. Process-wide; may be set from any thread at any time. The callback must not throw
   (C++) or longjmp out; it may call any raypick function. message is valid until the callback
   returns, even if the callback itself makes a failing raypick call. rp_set_error_callback returns
   once no other thread is still running the previous callback, so after it returns the previous
   callback is never called again and its user_data may be freed (called from inside a callback,
   it does not wait). */
typedef void (*rp_error_callback)(void* user_data, rp_result result, const char* message);
RP_API void rp_set_error_callback(rp_error_callback callback, void* user_data);

/* ---- Handles and ids ---------------------------------------------------------------------- */

typedef struct rp_context_s* rp_context; /* owns the Embree device and the worker threads */
typedef struct rp_scene_s* rp_scene;
typedef uint64_t rp_id;          /* the caller's object id, unique within a scene */
#define RP_INVALID_ID UINT64_MAX /* reported on a miss; never a valid id */

/* ---- Context ------------------------------------------------------------------------------ */

/* Where a context's batches and commits run.
   - RP_THREADS_POOL (the default): a pool of thread_count threads (0 = every hardware thread),
     the calling thread included: a oneTBB task arena that the context owns. Other TBB work in
     the process shares TBB's worker threads with it, but never more than thread_count of them
     work for this context at once.
   - RP_THREADS_CALLER: every batch and commit runs on the thread that calls it, and on no other;
     raypick starts no thread. thread_count is ignored (rp_context_info reports 1).
   - RP_THREADS_TASKS: the engine's job system runs the work: a batch (and a commit's own sorting)
     hands its pieces to run_tasks, which must call task(task_data, i) once for every i in
     [0, count), on any of its threads, in any order, at once or one after another (tasks never
     wait for each other), and return when all have returned. It may be called from several
     threads at once, never from inside one of its own tasks. thread_count (0 = every hardware
     thread) says how many threads it has, so that work is cut into enough tasks. Embree's
     acceleration-structure builds run on the committing thread: Embree's builder runs on TBB and
     cannot be handed to another scheduler.
   Every mode gives the same bit-identical hits. */
typedef enum rp_threading { RP_THREADS_POOL = 0, RP_THREADS_CALLER = 1, RP_THREADS_TASKS = 2 } rp_threading;
typedef void (*rp_task_function)(void* task_data, uint32_t index);
typedef void (*rp_run_tasks)(void* user_data, rp_task_function task, void* task_data, uint32_t count);

/* The most threads a context may be given (rp_context_desc.thread_count); more is
   RP_ERROR_INVALID_ARGUMENT. */
#define RP_MAX_THREAD_COUNT 1024u

typedef struct rp_context_desc {
  uint32_t thread_count;     /* 0 = all hardware threads; at most RP_MAX_THREAD_COUNT */
  const char* embree_config; /* appended to Embree's device config, e.g. "isa=avx2"
                                or "max_isa=sse4.2"; NULL or "" = Embree's defaults */
  size_t memory_limit;       /* bytes the context's scenes and prototypes may hold,
                                Embree's structures included; 0 = no limit */
  rp_threading threading;    /* RP_THREADS_POOL (0), RP_THREADS_CALLER or RP_THREADS_TASKS */
  rp_run_tasks run_tasks;    /* RP_THREADS_TASKS only: the engine's scheduler */
  void* run_tasks_user_data; /* passed to run_tasks */
} rp_context_desc;

/* Creates a context: an Embree device plus the threads that batches and commits run on (see
   rp_threading). desc may be NULL (defaults; a zero-initialised desc is the same). *out is written on RP_OK.
   The device config is desc->embree_config followed by the environment variable
   RAYPICK_EMBREE_CONFIG when it is set (so the variable wins where both name a setting): a way to
   choose Embree's instruction-set path (isa=sse4.2, avx, avx2, avx512) without rebuilding.
   Errors: an instruction set this CPU lacks: RP_ERROR_UNSUPPORTED; a config Embree rejects:
   RP_ERROR_INVALID_ARGUMENT; the message quotes the config. An unknown threading mode, or
   run_tasks NULL with RP_THREADS_TASKS or given with another mode, or a thread_count over
   RP_MAX_THREAD_COUNT with RP_THREADS_POOL or RP_THREADS_TASKS: RP_ERROR_INVALID_ARGUMENT. */
RP_API rp_result rp_context_create(const rp_context_desc* desc /* NULL = defaults */, rp_context* out);

/* What the context's scenes, prototypes and their committed states hold now, in bytes: Embree's
   allocations (through its memory monitor) and raypick's copies of shapes, meshes and glTF data
   (not the scratch memory of batches: about 100 bytes per click of a sorted chunk of up to 512k
   clicks, some 50 MiB per batch in flight, kept for the next batch). With
   rp_context_desc.memory_limit set, an add, load or commit that would take it over the limit fails
   with RP_ERROR_OUT_OF_MEMORY and changes nothing (a commit that refits moved shapes or new
   vertices in place first builds all else it needs, so a refused one has refitted nothing; the
   refit itself, which replaces memory the scene holds, is never refused half-way, and may take
   Embree's share over the limit for as long as it runs). Errors: NULL context or bytes:
   RP_ERROR_INVALID_ARGUMENT. */
RP_API rp_result rp_context_memory_usage(rp_context context, size_t* bytes);

typedef struct rp_context_info {
  uint32_t thread_count; /* threads batches and commits run on, the calling thread's included */
  const char* isa;       /* Embree's instruction-set path: "sse2", "sse4.2", "avx", "avx2" or "avx512";
                            "unknown" from a portable build (meson -Dportable=true), which cannot
                            ask the CPU, unless embree_config names one; valid while the context lives */
  size_t memory_limit;   /* rp_context_desc.memory_limit; 0 = none */
} rp_context_info;

/* Writes what the context runs on to *info. Errors: NULL context or info: RP_ERROR_INVALID_ARGUMENT. */
RP_API rp_result rp_context_get_info(rp_context context, rp_context_info* info);

/* What the context's batches and commits did since stats were last enabled: counters for an
   engine's profiler, and for tests that must see which path a batch took. Off by default; while
   off, nothing is counted. */
typedef struct rp_stats {
  uint32_t enabled;        /* 1 while counting */
  uint32_t reserved;       /* 0 */
  uint64_t batches;        /* rp_pick and rp_intersect calls on the context's scenes */
  uint64_t queries;        /* clicks and rays in them */
  uint64_t sorted_queries; /* of which sorted and traced in packets (large coherent batches); the rest
                              were traced one at a time */
  uint64_t packets;        /* packets of up to 16 rays traced for the sorted queries */
  uint64_t chunks;         /* pieces the sorted queries were sorted and traced in (a batch of more than
                              524,288 is split so that its scratch memory stays bounded) */
  uint64_t commits;        /* rp_scene_commit calls that published a new state */
  uint64_t refits;         /* of which refitted moved spheres and boxes in place */
  uint64_t rebuilds;       /* of which rebuilt the scene's own (non-instanced) geometry */
  double sort_seconds;     /* wall-clock time of the sorted batches' three phases, summed over */
  double trace_seconds;    /*   batches (concurrent batches each count their own) */
  double unsort_seconds;
  /* Appended in 0.5. */
  uint64_t custom_failures; /* custom shape callbacks that threw or answered out of bounds */
} rp_stats;

/* enabled != 0 starts counting, 0 stops; either way the counters restart from zero.
   Errors: NULL context: RP_ERROR_INVALID_ARGUMENT. */
RP_API rp_result rp_context_enable_stats(rp_context context, int enabled);
/* Copies the counters to *stats; stats_size is sizeof(rp_stats) as the caller knows it (a program
   built against an older, shorter rp_stats gets its prefix). Errors: NULL context or stats,
   stats_size 0: RP_ERROR_INVALID_ARGUMENT. */
RP_API rp_result rp_context_get_stats(rp_context context, rp_stats* stats, size_t stats_size);

/* The same as rp_set_error_callback for this context alone: called for every failed call on the
   context, its scenes and its prototypes (before the process-wide callback, which is called as
   well), so that two plugins in one process, each with its own context, each get their own
   failures. Calls that take no handle (rp_context_create, the camera functions, rp_pick_plane)
   and calls given a NULL handle reach only the process-wide callback. NULL removes it. Returns
   once no other thread runs the previous callback, as rp_set_error_callback does.
   Errors: NULL context: RP_ERROR_INVALID_ARGUMENT. */
RP_API rp_result rp_context_set_error_callback(rp_context context, rp_error_callback callback, void* user_data);

/* Destroys the context. NULL is a no-op. Scenes should be destroyed first; a scene still alive
   keeps what it needs of the context alive and stays usable until it is destroyed. */
RP_API void rp_context_destroy(rp_context context);

/* ---- Scene -------------------------------------------------------------------------------- */

/* Creates an empty scene on context; *out is written on RP_OK. A scene never committed answers
   every query with a miss. Errors: NULL context or out: RP_ERROR_INVALID_ARGUMENT. */
RP_API rp_result rp_scene_create(rp_context context, rp_scene* out);

/* Destroys the scene and everything added to it. NULL is a no-op. Must not overlap other calls on
   this scene. */
RP_API void rp_scene_destroy(rp_scene scene);

typedef struct rp_sphere {
  float center[3];
  float radius; /* > 0 */
  rp_id id;
} rp_sphere;
typedef struct rp_aabb {
  float min[3];
  float max[3]; /* min <= max; a flat box is allowed */
  rp_id id;
} rp_aabb;
typedef struct rp_obb {
  float center[3];
  float half_extents[3]; /* >= 0 */
  float rotation[4];     /* quaternion x, y, z, w (world from box); normalised
                            on add; a zero quaternion is invalid */
  rp_id id;
} rp_obb;
/* Appended in 0.5. A capsule: the segment a-b swept by a sphere of the radius (a = b is that
   sphere, hit as rp_sphere is). */
typedef struct rp_capsule {
  float a[3];
  float b[3];
  float radius; /* > 0 */
  rp_id id;
} rp_capsule;
/* A capped cylinder with axis a-b (a != b) and flat discs at a and at b. */
typedef struct rp_cylinder {
  float a[3];
  float b[3];
  float radius; /* > 0 */
  rp_id id;
} rp_cylinder;
/* Tapered kinds (glTF's capsules and cylinders whose radii differ, Jolt's tapered capsule):
   rp_tapered_capsule is the convex hull of the sphere of radius_a at a and that of radius_b at b
   (a = b: the larger sphere); rp_tapered_cylinder the capped truncated cone with a disc of radius_a
   at a and one of radius_b at b (a != b; a cone when one radius is 0). Radii >= 0, not both 0. */
typedef struct rp_tapered_capsule {
  float a[3];
  float b[3];
  float radius_a, radius_b;
  rp_id id;
} rp_tapered_capsule;
typedef struct rp_tapered_cylinder {
  float a[3];
  float b[3];
  float radius_a, radius_b;
  rp_id id;
} rp_tapered_cylinder;
typedef struct rp_mesh {
  const float* vertices; /* xyz per vertex, in the mesh's local space, which is world space until
                            rp_scene_set_transform places the mesh (a prototype's: its own space) */
  size_t vertex_count;
  size_t vertex_stride;    /* bytes between vertices; 0 = 12; else >= 12, multiple of 4 */
  const uint32_t* indices; /* 3 per triangle */
  size_t triangle_count;
  rp_id id;
  /* Appended in 0.7 (soversion 5). */
  const uint16_t* indices16; /* instead of indices (which must then be NULL): 3 16-bit indices per
                                triangle, as Irrlicht, OpenSceneGraph and glTF hold them; widened
                                inside raypick (Embree's triangles take 32-bit indices only) */
  uint32_t flags;            /* RP_MESH_* */
} rp_mesh;
/* rp_mesh.flags: raypick reads the caller's vertices (and 32-bit indices) where they are, through
   Embree's shared buffers, instead of copying them: the mesh costs its acceleration structure
   alone. Lifetime rule: the arrays must stay valid and unchanged for as long as raypick may read
   them, which is until the mesh is removed (or given new vertices, which copies them) and a commit
   of its scene has returned after that, with no query still running that began before that
   commit; or until its scene is destroyed. A prototype's shared mesh is read until the prototype is
   destroyed and every scene that placed it has committed the instances' removal (or is destroyed).
   vertices must be 4-byte aligned, and with a vertex_stride of 12 (or 0) the 4 bytes after the
   last vertex must be readable (Embree reads every vertex with one 16-byte load); a larger stride
   needs nothing more. The checks of an add (finite, in range, indices < vertex_count) are made
   once, at the add: values changed afterwards are undefined behaviour. rp_scene_update_mesh_vertices
   copies the new vertices, and the mesh is an owned one from then on. 16-bit indices are widened
   into a copy even here. */
#define RP_MESH_SHARED 1u

/* Adding objects.
   Each add is atomic: on any error nothing of that call is added, and ids of a failed add stay free.
   Data is copied (unless a mesh says RP_MESH_SHARED); the caller's arrays may be freed when the
   call returns. Every value must be finite, unreferenced vertices included. Ids are unique across
   all object kinds in a scene, counting objects added but not yet committed. count 0 is RP_OK and
   does nothing (the pointer may then be NULL); a mesh with 0 triangles is RP_OK and takes its id.
   Added objects are seen by queries from the next rp_scene_commit on.
   Errors: RP_ERROR_INVALID_ARGUMENT for a NULL scene or array, a non-finite value, a radius <= 0,
   min > max, negative half extents, a zero quaternion, a bad stride or an index >= vertex_count,
   a shape or vertex reaching beyond +-1.844e18 in any coordinate (the range Embree traces in), or
   a triangle spanning more than 1e9 along an axis (wider ones overflow Embree's float arithmetic
   when seen from far away, and would be hit at distance infinity);
   RP_ERROR_INVALID_OPERATION for an id already in the scene, repeated within the call, or equal to
   RP_INVALID_ID. The message names the element and the field. */
RP_API rp_result rp_scene_add_spheres(rp_scene scene, const rp_sphere* spheres, size_t count);
RP_API rp_result rp_scene_add_aabbs(rp_scene scene, const rp_aabb* aabbs, size_t count);
RP_API rp_result rp_scene_add_obbs(rp_scene scene, const rp_obb* obbs, size_t count);
/* Appended in 0.5. Capsules, cylinders and their tapered kinds: as spheres, their radii as their
   structs say; a cylinder of either kind with a = b (or a and b closer than about 2e-19) is
   RP_ERROR_INVALID_ARGUMENT. */
RP_API rp_result rp_scene_add_capsules(rp_scene scene, const rp_capsule* capsules, size_t count);
RP_API rp_result rp_scene_add_cylinders(rp_scene scene, const rp_cylinder* cylinders, size_t count);
RP_API rp_result rp_scene_add_tapered_capsules(rp_scene scene, const rp_tapered_capsule* capsules, size_t count);
RP_API rp_result rp_scene_add_tapered_cylinders(rp_scene scene, const rp_tapered_cylinder* cylinders, size_t count);
/* Triangles are two-sided. vertices must hold vertex_count vertices at vertex_stride bytes apart
   (the last one needs only 12 bytes, but see RP_MESH_SHARED); indices holds 3 * triangle_count
   values (or indices16, appended in 0.7). */
RP_API rp_result rp_scene_add_mesh(rp_scene scene, const rp_mesh* mesh);

/* ---- Points and lines, picked within a radius in pixels ----------------------------------- */

/* Appended in 0.6 (soversion 4). A point cloud or a set of polylines as one object: LiDAR scans,
   CAD edges, splines, paths, gizmos. A ray hits it where it passes within
     radius(t) = world_radius + pixel_radius * pixel_width(t)
   of one of its points or segments, t being the distance along the ray of the ray's point nearest
   them, and pixel_width(t) the width of one pixel there:
   - rp_pick, rp_pick_ids, rp_pick_all (and RP_SELECT_VISIBLE): from the camera. For a perspective
     camera, depth * (the width of a pixel at depth 1, along the viewport's x axis), depth being
     the distance along the view axis from the eye; for an orthographic one, the width of a
     pixel, the same at every distance. So 4 px is 4 px on screen at any distance and zoom.
   - rp_intersect and rp_intersect_all: rp_query.pixel_width + rp_query.pixel_spread * t; 0 and 0
     (the default) leave the world radius alone.
   The hit: distance = t, position = the point of the object nearest the ray (of a segment, the
   point where it comes deepest within its radius), normal = the unit direction from there toward
   the ray origin (-direction when they coincide), uv = 0. rp_hit.primitive is the point's or the
   segment's index; so is rp_hit.part for an object of the scene's own (a prototype's member and a
   glTF primitive give part as for meshes).
   Against surfaces (and each other): a point or line counts as met at t - radius(t), a surface
   where the ray meets it, and the nearest wins; equal, the point or line wins. So a point or line
   lying on a surface, or behind it by less than its radius (the edge of a face, a vertex marker),
   is picked rather than the surface, as a CAD viewer does; one farther behind is hidden. Ties
   between points and lines go to the smaller id, then the smaller primitive index.
   Masks, ignore lists, enabling, removal, bounds, rp_pick_all (one entry per object, ordered by
   where each is met) and rp_select_rect apply as for any object; RP_QUERY_CULL_BACK_FACES and
   pick_radius's disc do not (a point or line has no faces, and its own radius is its disc).
   rp_select_rect: a point is inside the frustum or not (its radius is not counted); a segment
   touches when some part of it is inside, and is enclosed when both its ends are.
   rp_scene_bounds: the box of the points or segments grown by world_radius.
   Checks, as rp_scene_add_mesh's: finite positions within +-1.844e18, a stride of 0 (12) or a
   multiple of 4 of at least 12, indices < vertex_count; radii finite and >= 0, and not both 0
   (nothing could hit it); a pixel_radius <= 64. count 0 is RP_OK and takes the id.
   Under an instance, distances are measured in world space, exactly, whatever the instance's
   scale: the radius is the world's, not scaled with the instance. */
typedef struct rp_points {
  const float* positions; /* xyz per point */
  size_t count;
  size_t stride; /* bytes between points; 0 = 12 */
  float pixel_radius;
  float world_radius;
  rp_id id;
} rp_points;
typedef struct rp_lines {
  const float* positions; /* xyz per vertex */
  size_t vertex_count;
  size_t stride;            /* bytes between vertices; 0 = 12 */
  const uint32_t* indices;  /* NULL: the vertices in order, 0, 1, 2, ... */
  size_t index_count;       /* with indices */
  uint32_t strip;           /* 0: segment i joins entries 2i and 2i+1 (an odd last entry is an
                               error); 1: a polyline, segment i joins entries i and i+1 */
  float pixel_radius;
  float world_radius;
  rp_id id;
} rp_lines;
RP_API rp_result rp_scene_add_points(rp_scene scene, const rp_points* points);
RP_API rp_result rp_scene_add_lines(rp_scene scene, const rp_lines* lines);
/* Replace the points or lines of the object with this id (which must be of that kind) by these,
   counts and radii included. Atomic. */
RP_API rp_result rp_scene_update_points(rp_scene scene, const rp_points* points);
RP_API rp_result rp_scene_update_lines(rp_scene scene, const rp_lines* lines);

/* ---- The engine's own shapes ---------------------------------------------------------------- */

/* Appended in 0.5. Primitives of a kind raypick does not know (convex hulls, heightfields, SDFs),
   answered by the engine's callbacks; raypick does the lanes, the instancing, masks, ignore lists,
   culling, rp_pick_all and the batch around them. Every callback gets desc.user and the
   primitive's index in [0, count). Each primitive is an object of its own with ids[index] (in a
   prototype, a member of its own: see rp_prototype_add_custom).
   - bounds: the box of the primitive in the space it was added in (world, or the prototype's);
     asked once per primitive when added, on the caller's thread, and again by
     rp_scene_update_custom. Return 1 having written lo <= hi, finite, within +-1.844e18.
   - intersect: one ray against one primitive, in the primitive's space: point = origin + t *
     direction, where direction need not be unit length (an instance's scale is in it). Return 1
     for a hit at *t in [tmin, tmax] with normal set to the surface's outward normal there (any
     length > 0), the nearest such t; 0 for a miss. A ray that leaves the primitive there (normal
     and direction pointing the same way) hits it from inside: RP_QUERY_CULL_BACK_FACES skips it.
   - select (may be NULL): for rp_select_rect, whether the primitive touches (enclosed 0) or lies
     wholly inside (enclosed 1) the convex region of the 6 planes, each (a, b, c, d) with a point p
     inside where a px + b py + c pz + d >= 0, in the primitive's space. Without it the primitive is
     never selected, nor counted in an instance's enclosed test.
   Rules: intersect and select run on raypick's threads, concurrently, and during any query; they
   must be thread-safe, must not call raypick, and the data they read must outlive the scene or
   prototype (change it only between commits, telling rp_scene_update_custom about new boxes).
   A callback that throws a C++ exception, returns a non-finite t or normal, a t outside
   [tmin, tmax] or a zero normal is taken as a miss of that ray on that primitive and counted in
   rp_stats.custom_failures (while stats are enabled); the query goes on. A bounds callback that
   fails (returns 0, throws, or gives a bad box) fails the add or update with
   RP_ERROR_INVALID_ARGUMENT naming the primitive, and nothing changes.
   Errors: NULL scene, desc, ids (count > 0), bounds or intersect: RP_ERROR_INVALID_ARGUMENT; ids
   as for any add: RP_ERROR_INVALID_OPERATION. */
typedef int (*rp_custom_bounds_fn)(void* user, size_t index, float lo[3], float hi[3]);
typedef int (*rp_custom_intersect_fn)(void* user, size_t index, const float origin[3], const float direction[3],
                                      float tmin, float tmax, float* t, float normal[3]);
typedef int (*rp_custom_select_fn)(void* user, size_t index, const double planes[6][4], int enclosed);
typedef struct rp_custom_desc {
  size_t count;       /* primitives */
  const rp_id* ids;   /* count ids */
  void* user;
  rp_custom_bounds_fn bounds;
  rp_custom_intersect_fn intersect;
  rp_custom_select_fn select; /* NULL: never selected by rp_select_rect */
} rp_custom_desc;
RP_API rp_result rp_scene_add_custom(rp_scene scene, const rp_custom_desc* desc);

/* Builds the acceleration structures of everything added so far and publishes them to queries:
   queries see the state of the last commit; a scene never committed answers every query with a
   miss. Runs on the context's threads. Queries already running go on with the previous state.
   Errors: NULL scene: RP_ERROR_INVALID_ARGUMENT; out of memory or over the context's memory_limit:
   RP_ERROR_OUT_OF_MEMORY, and the scene keeps answering as before, its changes still pending. */
RP_API rp_result rp_scene_commit(rp_scene scene);

/* ---- Camera ------------------------------------------------------------------------------- */

typedef struct rp_camera {
  float view[16];       /* world -> eye, column-major (OpenGL / GLM memory layout) */
  float projection[16]; /* eye -> clip, column-major; perspective, orthographic, off-axis, reversed-Z, infinite far */
  float viewport[4];    /* x, y, width, height in pixels, in the same pixel coordinates as the clicks */
  uint32_t flags;       /* RP_CAMERA_* */
} rp_camera;
/* Pixel coordinates are continuous: x = viewport[0] is the viewport's left edge and
   x = viewport[0] + viewport[2] its right edge; by default y = viewport[1] is its top edge and y grows
   downward; with RP_CAMERA_Y_UP, y = viewport[1] is its bottom edge and y grows upward. No half-pixel
   offset is added: the center of pixel (i, j) is (i + 0.5, j + 0.5). Integer mouse positions, as
   Irrlicht, SDL, Qt and most GUI toolkits give them, are the corners of pixels: pass x + 0.5f and
   y + 0.5f to pick the pixel under the cursor.
   Either handedness of eye space works with no flag: the camera looks along -z of the view's eye
   space for a right-handed projection (OpenGL, glTF, GLM's default) and along +z for a
   left-handed one (Direct3D, Irrlicht, Unity, GLM's ...LH): a perspective camera looks where its
   projection's clip w grows, an orthographic one from its near plane toward its far plane. */
#define RP_CAMERA_DEPTH_ZERO_TO_ONE 1u /* clip depth is [0,1] (D3D, Vulkan, reversed-Z) rather than [-1,1] */
#define RP_CAMERA_Y_UP                                        \
  2u /* pixel y grows upward from the viewport's bottom edge; \
        default: downward from its top edge, as mouse coordinates */

typedef struct rp_ray {
  float origin[3];
  float direction[3];
  float tmin;
  float tmax;
} rp_ray;

/* The ray through pixel position (x, y): origin on the near plane, unit direction, tmin = 0,
   tmax = distance from the origin to the far plane (INFINITY for an infinite far plane). Near and
   far are found from the projection matrix itself, so reversed-Z needs no flag. Works for
   orthographic cameras (origin differs per pixel) and for positions outside the viewport. Non-finite
   x/y, a camera with non-finite or non-invertible matrices, a view matrix that is not affine (its
   last row must be 0 0 0 1, elements 3, 7, 11 and 15: a row-major, transposed view fails here, the
   message naming the element), or a viewport with width or height <= 0: RP_ERROR_INVALID_ARGUMENT.
   So is a pixel whose point on the near plane has a coordinate beyond +-1.844e18, the farthest out
   Embree traces a ray from; rp_pick flags such a click RP_HIT_INVALID_INPUT.
   Near is the depth end (clip depth -1 or 0) or the far one (1), whichever unprojects closer to the
   eye (the center of projection of a perspective camera); on an exact tie (an orthographic camera
   with near = -far), the smaller depth. Flags other than RP_CAMERA_* are RP_ERROR_INVALID_ARGUMENT.
   So is a perspective projection that maps any clip depth of its range (the near plane, the far one
   or the middle) behind the eye: that is a [0, 1] projection passed without
   RP_CAMERA_DEPTH_ZERO_TO_ONE (a reversed-Z one puts depth -1 there), and the message names the
   flag. (A plain, not reversed, [0, 1] projection passed without the flag cannot be told from a
   [-1, 1] one whose near plane is nearer: it is accepted, and shows in rp_camera_info as a near
   distance about half the one it was made with.) */
RP_API rp_result rp_camera_ray(const rp_camera* camera, float x, float y, rp_ray* out);

/* What raypick derived from a camera's matrices, for an engine to assert on (the same values for a
   right-handed camera and its left-handed mirror): a perspectiveZO projection passed without
   RP_CAMERA_DEPTH_ZERO_TO_ONE shows as a near distance half the one it was made with, a transposed
   projection as orthographic or reversed where it should not be. */
typedef struct rp_camera_info {
  float near_distance;   /* from the eye to the near plane along forward, in world units: the near
                            value the projection was made with, > 0 for every perspective camera
                            (negative when an orthographic near plane lies behind the eye) */
  float far_distance;    /* the same to the far plane; INFINITY for an infinite far plane */
  uint32_t orthographic; /* 1: parallel rays (the projection's last row is 0 0 0 w) */
  uint32_t reversed_z;   /* 1: the near plane is at clip depth 1 */
  uint32_t infinite_far; /* 1: the far plane is at infinity */
  float eye[3];          /* the eye in world space (for an orthographic camera, the view's origin) */
  float forward[3];      /* the unit direction the camera looks, in world space (the view's -z for
                            a right-handed projection, +z for a left-handed one) */
} rp_camera_info;
/* Errors: as rp_camera_ray's for the camera (a non-affine view included); NULL camera or info:
   RP_ERROR_INVALID_ARGUMENT, *info then untouched. */
RP_API rp_result rp_camera_get_info(const rp_camera* camera, rp_camera_info* info);

/* ---- Queries ------------------------------------------------------------------------------ */

typedef struct rp_hit {
  rp_id id;           /* RP_INVALID_ID on a miss */
  uint32_t primitive; /* triangle index within the mesh, point or segment index within points or
                         lines; 0 for spheres and boxes */
  uint32_t flags;     /* RP_HIT_* */
  float distance;     /* along the unit ray from its origin; INFINITY on a miss */
  float position[3];  /* world-space hit point */
  float normal[3];    /* unit geometric normal, facing the ray origin (every field of a hit is
                         finite; where float cannot resolve a surface's direction, as on a sphere
                         far smaller than its distance, the normal is still unit and facing) */
  float uv[2];        /* barycentric u, v on triangles: point = (1-u-v) v0 + u v1 + v v2 (Embree's
                         convention); 0 otherwise */
  uint32_t part;      /* which part of a composite object was hit (e.g. a glTF mesh primitive); 0 otherwise */
} rp_hit;             /* 56 bytes */
/* On a miss: id = RP_INVALID_ID, distance = INFINITY, every other field 0 except flags. */
/* rp_hit.flags: this click or ray was not finite, or it starts farther out than rays can be traced
   from: reported as a miss, the batch goes on. */
#define RP_HIT_INVALID_INPUT 1u

typedef struct rp_query {
  float max_distance;  /* 0 = no limit; otherwise hits beyond it are misses (measured like distance) */
  uint32_t flags;      /* RP_QUERY_* */
  /* Fields below were appended in 0.2 (soversion 1). */
  uint32_t mask;       /* 0 = every object; else an object is hit only if (its mask & mask) != 0 */
  float pick_radius;   /* rp_pick and rp_pick_ids only (other calls ignore it), in pixels; 0 = the exact
                          ray; see "Pick radius" below */
  const rp_id* ignore; /* objects never hit, e.g. the one being dragged; may hold ids not in the scene */
  size_t ignore_count;
  /* Appended in 0.4 (soversion 3). */
  double* traced_origin; /* NULL, or 3 doubles: the query writes the origin of the snapshot it
                            traced (rp_scene_set_origin; 0, 0, 0 before the first commit) */
  /* Appended in 0.6 (soversion 4). rp_intersect and rp_intersect_all: the width of a pixel at
     distance t along each ray is pixel_width + pixel_spread * t, for points and lines with a
     pixel radius (a ray cone); 0 and 0: none, world radii only. Both finite and >= 0. */
  float pixel_width;
  float pixel_spread;
} rp_query;
/* A zero-initialised rp_query, and NULL, mean: no distance limit, every object, the exact ray.
   Errors (RP_ERROR_INVALID_ARGUMENT): a negative or NaN max_distance; flags other than
   RP_QUERY_*; a pick_radius < 0, NaN or > 64 (the disc's samples grow with its square); ignore
   NULL while ignore_count > 0.
   mask, ignore and RP_QUERY_CULL_BACK_FACES apply to every query: rp_pick, rp_pick_ids,
   rp_intersect, rp_pick_all, rp_intersect_all and rp_select_rect. Checking them costs one test per
   candidate hit, and an ignore list is a hash set: 1,000 ids cost no more than a mask.
   Pick radius: when the exact ray hits, that is the answer. Otherwise the answer is the object
   whose hit lies closest on screen to the click, within pick_radius pixels; ties go to the nearer
   distance, then to the smaller id. The hit is flagged RP_HIT_NEAR and its fields are those of the
   sample ray that found it (distance along that ray, from its own origin). The samples are the
   points of a square grid of 0.5 px pitch centred on the click that lie within pick_radius, so
   every point within pick_radius - 0.36 px of the click lies within 0.36 px (0.5 / sqrt 2) of a
   sample. The guarantee: an object whose image, inside that smaller disc, contains a disc 0.71 px
   across or a 0.5 px square along the pixel axes is found (a wire 0.5 px wide along a pixel axis,
   or 0.71 px wide at any angle); a smaller or thinner one may be missed. */
#define RP_QUERY_CULL_BACK_FACES                                                                 \
  1u /* triangles seen from behind (front = counter-clockwise, as glTF; a mirrored instance, with \
        a negative determinant, flips it so that its front faces stay the ones it shows) are not  \
        hit, and a ray does not hit a sphere or box from inside */
#define RP_HIT_NEAR 2u /* rp_hit.flags: found within pick_radius, not under the exact click */
#define RP_HIT_INSIDE 8u /* rp_hit.flags, rp_closest_points: the point lies inside the solid it found */

/* Distances in rp_hit are measured from the ray's origin on the near plane, not from the eye (a
   box centre 13.35 from the eye of a camera whose near plane is at 0.5 is hit at about 12.85).
   This gives a hit's distance from the eye of the camera that picked it: |position - eye| for a
   perspective camera, the depth along the view axis from the plane of the eye for an
   orthographic one; INFINITY for a miss. Errors: NULL camera, hit or distance, or an invalid
   camera: RP_ERROR_INVALID_ARGUMENT. */
RP_API rp_result rp_camera_eye_distance(const rp_camera* camera, const rp_hit* hit, float* distance);
/* Appended in 0.7. The same for a batch: distances[i] is rp_camera_eye_distance's answer for
   hits[i], bit for bit; the camera is checked once. Errors: NULL camera, or hits or distances NULL
   with count > 0, or an invalid camera: RP_ERROR_INVALID_ARGUMENT, distances then untouched. */
RP_API rp_result rp_camera_eye_distances(const rp_camera* camera, const rp_hit* hits, size_t count,
                                         float* distances);

/* Nearest hit for each of `count` clicks; xy holds 2*count floats (x0, y0, x1, y1, ...) in the camera's
   pixel coordinates; hits[i] answers click i, along rp_camera_ray's ray for it: distance is measured
   from the origin on the near plane, and a hit counts only within min(tmax, max_distance). An invalid
   camera fails the whole call with RP_ERROR_INVALID_ARGUMENT and leaves hits untouched. Runs on the
   context's threads; many rp_pick/rp_intersect calls may run concurrently on one committed scene.
   count 0 is RP_OK (xy and hits may then be NULL); there is no cap on count. The same batch on the
   same committed scene gives bit-identical hits on every run, whatever the thread count or timing.
   Ties: of triangles hit at exactly the same distance (coincident faces), the one on the smaller
   id wins, then the one of the object's meshes added first, then the smaller primitive index:
   rp_pick_all's order, so its first entry is this hit. Of coincident shapes (two spheres alike,
   two instances placed alike) either may be reported, and which may depend on the batch (Embree
   may skip a node that starts where the hit kept so far lies). xy and hits must not overlap. */
RP_API rp_result rp_pick(rp_scene scene, const rp_camera* camera, const float* xy, size_t count, rp_hit* hits,
                         const rp_query* query /* NULL = defaults */);

/* The same for world-space rays. direction need not be unit length; tmin, tmax and the reported
   distance are world units along the normalised direction; tmax may be INFINITY. A ray with a NaN
   or infinite origin or direction, an origin coordinate beyond +-1.844e18 (the farthest out Embree
   traces from), a zero direction, a NaN or negative tmin, or a NaN tmax is a miss flagged
   RP_HIT_INVALID_INPUT; tmin > tmax is a plain miss. As for rp_pick, the same batch on the same
   committed scene gives bit-identical hits on every run, however it is traced. */
RP_API rp_result rp_intersect(rp_scene scene, const rp_ray* rays, size_t count, rp_hit* hits,
                              const rp_query* query /* NULL = defaults */);

/* The same id rp_pick gives for each click (RP_INVALID_ID on a miss, an invalid click included),
   8 bytes per click instead of 56: for hover highlighting and selection, where only the id is
   used. Same arguments, rules, errors and determinism as rp_pick; ids must not overlap xy. */
RP_API rp_result rp_pick_ids(rp_scene scene, const rp_camera* camera, const float* xy, size_t count, rp_id* ids,
                             const rp_query* query /* NULL = defaults */);

/* Appended in 0.8. Every pixel centre of a rectangle of pixels, as rp_pick answers those clicks:
   hits[row * columns + column] is rp_pick's hit at (x + column + 0.5, y + row + 0.5), bit for bit
   (coincident shapes aside: see rp_pick's ties), in the camera's pixel coordinates (y grows as its
   flags say). For ID buffers, hover maps and whole-frame picks: the grid is traced in 4 x 4-pixel
   packets as it stands, without the sort and un-sort a batch of scattered clicks needs. x and y
   need not lie in the viewport. Arguments, rules, errors and determinism as rp_pick's; columns *
   rows may be at most 2^32 (more: RP_ERROR_INVALID_ARGUMENT naming both); either 0 is RP_OK and
   hits may then be NULL. */
RP_API rp_result rp_pick_grid(rp_scene scene, const rp_camera* camera, int32_t x, int32_t y, uint32_t columns,
                              uint32_t rows, rp_hit* hits, const rp_query* query /* NULL = defaults */);
/* The same, ids only (8 bytes a pixel): an ID buffer. */
RP_API rp_result rp_pick_grid_ids(rp_scene scene, const rp_camera* camera, int32_t x, int32_t y, uint32_t columns,
                                  uint32_t rows, rp_id* ids, const rp_query* query /* NULL = defaults */);

/* Click-through: the max_hits nearest distinct objects along each click's ray, nearest first, at
   hits[i * max_hits + j]. One entry per object id, at its nearest hit on that ray (two faces of one
   mesh, or two parts of one instance, are one entry; a point or line is met, and ordered, at
   t - radius (see "Points and lines"); a sphere or box is met where the ray enters
   it, or where it leaves when the ray starts inside). Objects at the same distance are ordered by
   id; an object's entry is its nearest triangle by rp_pick's tie rule. Unused slots are misses
   (flagged RP_HIT_INVALID_INPUT for an invalid click). The hits are those rp_pick would report for
   each object alone; determinism as rp_pick. Errors: as rp_pick,
   and max_hits 0, or count * max_hits overflowing: RP_ERROR_INVALID_ARGUMENT. */
RP_API rp_result rp_pick_all(rp_scene scene, const rp_camera* camera, const float* xy, size_t count,
                             size_t max_hits, rp_hit* hits, const rp_query* query /* NULL = defaults */);
/* The same for world rays, with rp_intersect's rules for them. */
RP_API rp_result rp_intersect_all(rp_scene scene, const rp_ray* rays, size_t count, size_t max_hits, rp_hit* hits,
                                  const rp_query* query /* NULL = defaults */);

/* Appended in 0.6. The nearest surface: snapping a cursor, distance queries. For each of `count`
   points (xyz each, in the frame rays are: relative to the scene's origin), the nearest point of
   any object within max_distance (> 0; INFINITY for no limit), through Embree's rtcPointQuery.
   hits[i].position is that point, distance its distance from points[i], and id, part, primitive
   and uv as a pick on it would give them (uv: the barycentrics of a triangle's point). normal:
   - triangles: the unit geometric normal, facing the point (a mesh is a surface, two-sided);
   - spheres, boxes, capsules, cylinders and the tapered kinds: the outward normal there (from
     outside, the direction from there to the point, which at an edge, a rim or a tip is the one
     that means anything). These
     are solids: a point inside one gets the nearest point of its surface, its distance to it,
     and RP_HIT_INSIDE in flags (so a point inside a sphere of radius 2, 0.5 from its centre, gets
     distance 1.5 and the flag);
   - points and lines: their points and segments, radii not counted; the normal toward the point.
   The engine's custom shapes are never found (they have no nearest-point callback).
   Instances: triangles, points and lines are measured exactly in world space under any
   placement. A shape under a placement that is a similarity (rotation, uniform scale,
   translation) is exact too; under a non-uniform scale or shear its nearest point is found in
   the prototype's own space and carried out: the point is on the shape's surface and the
   distance is exactly its distance, but a nearer point of that shape may exist (by at most the
   ratio of the scale's largest to smallest stretch).
   Ties (equal distances): the smaller id, then the kind and member added first, then the smaller
   primitive. mask and ignore apply; max_distance, flags and the other fields of rp_query do not.
   A point with a non-finite coordinate or beyond +-1.844e18 is a miss flagged
   RP_HIT_INVALID_INPUT; nothing within max_distance is a plain miss. Runs on the context's
   threads; deterministic like rp_pick. Errors: NULL scene, or points or hits NULL with count > 0,
   max_distance <= 0 or NaN, a bad query: RP_ERROR_INVALID_ARGUMENT. */
RP_API rp_result rp_closest_points(rp_scene scene, const float* points, size_t count, float max_distance,
                                   rp_hit* hits, const rp_query* query /* NULL = defaults */);

/* Marquee selection: the objects in the frustum of a screen rectangle, between the camera's near
   and far planes. rect = {x0, y0, x1, y1} in the camera's pixel coordinates, any corner order; its
   edges count as inside. Modes:
   - RP_SELECT_TOUCHING: some point of the object's real geometry (surface or volume) is inside:
     not its bounds, so a sphere whose box reaches into the frustum while it does not is not
     selected. Exact tests in double: spheres and boxes against the frustum, every triangle against
     it, instances and glTF nodes through their transforms (a sphere placed with a non-uniform
     scale is the ellipsoid it shows);
   - RP_SELECT_ENCLOSED: all of it is inside (every corner of a box, every vertex of a mesh);
   - RP_SELECT_VISIBLE: it is the nearest hit of the ray through at least one pixel centre
     (i + 0.5, j + 0.5) inside the rectangle, as rp_pick finds it (query honoured, pick_radius not
     used). Of coincident objects (at exactly the same distance) it holds at least one.
   An object of no triangles (an empty mesh) is never selected. mask, ignore and enabled are
   honoured, and RP_QUERY_CULL_BACK_FACES by VISIBLE only. A rectangle of zero width or height
   selects nothing. *count is always the total found; at most capacity ids are written, in
   ascending order; ids may be NULL when capacity is 0 (ask for the count, then for the ids).
   Errors: NULL scene, camera, rect or count, a non-finite rect value, ids NULL with capacity > 0,
   an unknown mode, an invalid camera or query, a rectangle reaching more than 1,048,576 viewport
   widths or heights beyond the viewport's edges, or one whose corner rays leave the range raypick
   traces in (see rp_camera_ray), or a VISIBLE rectangle spanning more than 67,108,864 pixel
   centres: RP_ERROR_INVALID_ARGUMENT; nothing is written then. */
typedef enum rp_select_mode { RP_SELECT_TOUCHING = 0, RP_SELECT_ENCLOSED = 1, RP_SELECT_VISIBLE = 2 } rp_select_mode;
RP_API rp_result rp_select_rect(rp_scene scene, const rp_camera* camera, const float rect[4], rp_select_mode mode,
                                const rp_query* query /* NULL = defaults */, rp_id* ids, size_t capacity,
                                size_t* count);

/* rp_pick_plane flags: the click's ray does not meet the plane between the near plane and the far
   plane (it is parallel to it, or meets it behind the near plane or beyond the far plane). */
#define RP_PLANE_MISS 4u

/* Where each click's ray (as rp_camera_ray gives it) meets the plane a*x + b*y + c*z + d = 0,
   plane = {a, b, c, d}, e.g. {0, 1, 0, 0} for the ground y = 0: the drag of an object over the
   ground. No scene is needed. xy holds 2*count floats as for rp_pick; points receives 3*count
   floats (x, y, z per click); flags (may be NULL) receives count values: 0 for a point,
   RP_PLANE_MISS or RP_HIT_INVALID_INPUT (a non-finite click, or one the camera maps to no finite
   point), the point NaN for both. Computed in double along the unrounded ray, so a point on a
   plane far from the camera is not lost to float rounding of the direction.
   Errors: NULL camera, plane, xy or points (count > 0), a non-finite plane value, a zero normal
   (a = b = c = 0) or an invalid camera: RP_ERROR_INVALID_ARGUMENT; points and flags are then not
   written. count 0 is RP_OK. */
RP_API rp_result rp_pick_plane(const rp_camera* camera, const float plane[4], const float* xy, size_t count,
                               float* points, uint32_t* flags);

/* ---- Prototypes: geometry defined once, placed many times --------------------------------- */

typedef struct rp_prototype_s* rp_prototype; /* geometry defined once, placed many times */

/* Creates an empty prototype on context (*out written on RP_OK; NULL context or out:
   RP_ERROR_INVALID_ARGUMENT). Members are added like a scene's objects (same checks, same errors,
   same atomicity, data copied); their ids are not used for picking: a hit on an instance reports
   the instance's id in rp_hit.id and the member's index in the order added (counting every kind,
   from 0) in rp_hit.part; rp_hit.primitive is the triangle index within a mesh member, the point
   or segment index within points or lines. */
RP_API rp_result rp_prototype_create(rp_context context, rp_prototype* out);
RP_API rp_result rp_prototype_add_spheres(rp_prototype prototype, const rp_sphere* spheres, size_t count);
RP_API rp_result rp_prototype_add_aabbs(rp_prototype prototype, const rp_aabb* aabbs, size_t count);
RP_API rp_result rp_prototype_add_obbs(rp_prototype prototype, const rp_obb* obbs, size_t count);
RP_API rp_result rp_prototype_add_capsules(rp_prototype prototype, const rp_capsule* capsules, size_t count);
RP_API rp_result rp_prototype_add_cylinders(rp_prototype prototype, const rp_cylinder* cylinders, size_t count);
RP_API rp_result rp_prototype_add_tapered_capsules(rp_prototype prototype, const rp_tapered_capsule* capsules,
                                                   size_t count);
RP_API rp_result rp_prototype_add_tapered_cylinders(rp_prototype prototype, const rp_tapered_cylinder* cylinders,
                                                    size_t count);
/* Each primitive a member of its own, in index order (rp_hit.part counts it); desc->ids is not
   read and may be NULL, as a member's id is never used. */
RP_API rp_result rp_prototype_add_custom(rp_prototype prototype, const rp_custom_desc* desc);
RP_API rp_result rp_prototype_add_mesh(rp_prototype prototype, const rp_mesh* mesh);
/* A member of points or lines: hits report the point's or segment's index in rp_hit.primitive. */
RP_API rp_result rp_prototype_add_points(rp_prototype prototype, const rp_points* points);
RP_API rp_result rp_prototype_add_lines(rp_prototype prototype, const rp_lines* lines);
/* Builds the prototype's acceleration structure. Instances place the prototype as it was at its
   last commit: members added later show only in instances added after the next commit.
   Errors: NULL prototype: RP_ERROR_INVALID_ARGUMENT; out of memory: RP_ERROR_OUT_OF_MEMORY. */
RP_API rp_result rp_prototype_commit(rp_prototype prototype);
/* NULL is a no-op. Instances keep what they need alive. */
RP_API void rp_prototype_destroy(rp_prototype prototype);

/* Places a committed prototype in the scene under `id` (unique like any object's id). transform is
   16 floats, column-major, world from local; any invertible affine matrix (its last row must be
   0 0 0 1). Hit distances, points and normals are in world space. Embree traces an instance in its
   local space, where a ray's origin and direction must stay within +-1.844e18 too: a transform
   that shrinks so much (or lies so far out for its scale) that rays from within 1e9 of the world
   origin would leave that range is refused, and once committed, rays starting farther out than
   every placement allows (about 1.844e18 times the smallest scale, less the placement's offset)
   are RP_HIT_INVALID_INPUT misses. Errors: NULL scene, prototype or transform, a non-finite,
   singular or projective transform, one that places the prototype beyond +-1.844e18 or that
   shrinks as above: RP_ERROR_INVALID_ARGUMENT; a prototype never committed, or one made on another
   context, or a taken id: RP_ERROR_INVALID_OPERATION. */
RP_API rp_result rp_scene_add_instance(rp_scene scene, rp_prototype prototype, const float transform[16], rp_id id);

/* ---- Large worlds ------------------------------------------------------------------------- */

/* Embree traces in float, which holds a coordinate 1e7 from 0 to about 1 m. For worlds larger
   than that (open worlds, georeferenced models), the engine keeps its placements in double and
   sets the scene's origin near its camera, as engines with large world coordinates do:
   - rp_scene_set_origin: from the next commit, every camera, world ray and plane a query is given,
     and every position and box it returns, is relative to this point (the engine's camera-relative
     frame). Default 0, 0, 0: the frame is the world's. Setting it costs a commit no more than
     moving every instance does (the top level is rebuilt over the same objects; nothing else is).
   - rp_scene_add_instance_d and rp_scene_set_transform_d (instances, glTF nodes and meshes, as
     rp_scene_set_transform): the transform in double, kept in double, and rounded to float only
     relative to the committed origin, when traced. rp_gltf_desc.root_transform_d places a glTF file
     in double; its node matrices are composed in double as the file writes them.
   - Spheres, boxes and meshes added to the scene directly keep their float world coordinates: they
     trace where they are under any origin, but only as exactly as floats hold them. Geometry far
     from 0 goes in a prototype placed with a double transform.
   - Every placement, and every shape and mesh of the scene's own, must lie within +-1.844e18 of the
     origin in use, and each placement must let rays from within 1e9 of it into its local space
     (see rp_scene_add_instance): rp_scene_set_origin, and adds and moves under a moved origin,
     refuse what would not (RP_ERROR_INVALID_ARGUMENT, naming the object), changing nothing.
   Threads: a query traces the last committed snapshot, and with it that snapshot's origin. An
   engine that picks on other threads while it moves the origin sets rp_query.traced_origin: the
   query writes there the origin it used, and the engine compares it with the origin its camera or
   rays were made for, and makes them again for the new one where they differ (or takes the hit's
   position relative to the origin written there). rp_scene_stats gives the committed origin too.
   Errors: NULL scene or origin, a non-finite coordinate, an origin from which an object would lie
   out of range as above: RP_ERROR_INVALID_ARGUMENT, and the scene is unchanged. */
RP_API rp_result rp_scene_set_origin(rp_scene scene, const double origin[3]);
/* rp_scene_add_instance with a double transform (16 doubles, column-major, world from local).
   Errors: as rp_scene_add_instance, for the transform in double, and relative to the origin. */
RP_API rp_result rp_scene_add_instance_d(rp_scene scene, rp_prototype prototype, const double transform[16],
                                         rp_id id);
/* rp_scene_set_transform with a double transform. Errors: as rp_scene_set_transform. */
RP_API rp_result rp_scene_set_transform_d(rp_scene scene, rp_id id, const double transform[16]);
/* rp_scene_bounds in world coordinates, in double, whatever the origin. */
RP_API rp_result rp_scene_bounds_d(rp_scene scene, rp_id id, double min[3], double max[3]);

/* ---- Objects that move, hide and go away -------------------------------------------------- */

/* All of these take effect at the next rp_scene_commit. An unknown id is
   RP_ERROR_INVALID_OPERATION; a batch update is atomic like adds: on any error nothing changes.
   rp_scene_set_transform: instances, glTF nodes, meshes, points and lines; the transform replaces
   the object's world-from-local transform (a mesh's vertices count as local; a glTF node's children follow it
   when its file was loaded with RP_GLTF_CHILDREN_FOLLOW, and a node that has a parent keeps its
   new place relative to it). Spheres and boxes are moved with the update calls instead
   (RP_ERROR_INVALID_OPERATION). Same rules for the matrix as rp_scene_add_instance. */
RP_API rp_result rp_scene_set_transform(rp_scene scene, rp_id id, const float transform[16]);
/* Replace the shapes with these ids (which must already be shapes of that kind) by the values given. */
RP_API rp_result rp_scene_update_spheres(rp_scene scene, const rp_sphere* spheres, size_t count);
RP_API rp_result rp_scene_update_aabbs(rp_scene scene, const rp_aabb* aabbs, size_t count);
RP_API rp_result rp_scene_update_obbs(rp_scene scene, const rp_obb* obbs, size_t count);
RP_API rp_result rp_scene_update_capsules(rp_scene scene, const rp_capsule* capsules, size_t count);
RP_API rp_result rp_scene_update_cylinders(rp_scene scene, const rp_cylinder* cylinders, size_t count);
RP_API rp_result rp_scene_update_tapered_capsules(rp_scene scene, const rp_tapered_capsule* capsules, size_t count);
RP_API rp_result rp_scene_update_tapered_cylinders(rp_scene scene, const rp_tapered_cylinder* cylinders,
                                                   size_t count);
/* The engine's data for these custom primitives changed: their bounds callbacks are asked again
   (on this thread), and the next commit traces them where they are now. Queries already running
   may still call intersect on the old state until that commit: keep the data they read valid. */
RP_API rp_result rp_scene_update_custom(rp_scene scene, const rp_id* ids, size_t count);
/* Deforming meshes (skinned, sculpted, edited): new positions for the vertices of a mesh added
   with rp_scene_add_mesh, its triangles kept. vertex_count must be the mesh's own, vertices laid
   out as rp_mesh's (vertex_stride 0 = 12), in the mesh's local space as given to rp_scene_add_mesh.
   From its first update on, the mesh is traced as a structure of its own that later commits refit
   in place rather than rebuild (see Threads above: if a query is using it at that moment, the
   commit builds a copy instead). Checked as rp_scene_add_mesh checks vertices; atomic.
   Errors: NULL scene or vertices (vertex_count > 0), a non-finite value, a bad stride, a vertex
   beyond +-1.844e18 or, under the mesh's transform, out of range, a triangle spanning more than
   1e9, vertex_count not the mesh's: RP_ERROR_INVALID_ARGUMENT; an unknown id, or one that is not
   a mesh: RP_ERROR_INVALID_OPERATION. */
RP_API rp_result rp_scene_update_mesh_vertices(rp_scene scene, rp_id id, const float* vertices, size_t vertex_count,
                                               size_t vertex_stride /* 0 = 12 */);
/* A disabled object is not hit; enabled is a boolean (0 = disabled, anything else = enabled). */
RP_API rp_result rp_scene_set_enabled(rp_scene scene, rp_id id, int enabled);
/* Layers: every object (sphere, box, mesh, instance, glTF node) has a 32-bit mask, 0xFFFFFFFF until
   this sets it; a query with a non-zero rp_query.mask hits only objects whose mask shares a bit
   with it (rp_select_rect selects only those). A prototype's members take their instance's mask. */
RP_API rp_result rp_scene_set_mask(rp_scene scene, rp_id id, uint32_t mask);
/* Removes the object; its id is free again at once (for adds; queries see the removal from the
   next commit). Errors: NULL scene: RP_ERROR_INVALID_ARGUMENT; unknown id: RP_ERROR_INVALID_OPERATION. */
RP_API rp_result rp_scene_remove(rp_scene scene, rp_id id);

/* ---- What a scene holds ------------------------------------------------------------------- */

/* 1 when an object (of any kind, glTF nodes with or without a mesh included) has this id in the
   scene now, committed or not; 0 otherwise, and for a NULL scene. */
RP_API int rp_scene_contains(rp_scene scene, rp_id id);

/* The world-space box around the object's geometry as the scene holds it now (changes not yet
   committed included, enabled or not), relative to the origin last set (rp_scene_set_origin):
   tight, through its transform (a sphere under a scale is bounded as the ellipsoid it shows; a
   mesh by the vertices its triangles use), each bound rounded outward to float. An object with
   nothing to hit (an empty mesh, a glTF node without a mesh) gets min = +INFINITY and max =
   -INFINITY. Errors: NULL scene, min or max: RP_ERROR_INVALID_ARGUMENT; an unknown id:
   RP_ERROR_INVALID_OPERATION; min and max are then untouched. */
RP_API rp_result rp_scene_bounds(rp_scene scene, rp_id id, float min[3], float max[3]);

/* What a scene holds now, committed or not, and what its commits did. Written with the size the
   caller passes, like rp_stats: it may grow at its end. */
typedef struct rp_scene_info {
  size_t spheres, aabbs, obbs, meshes; /* meshes: of triangles (points and lines are counted below) */
  size_t instances;        /* placed with rp_scene_add_instance */
  size_t gltf_nodes;       /* glTF nodes with a mesh (instances of it, not counted above) */
  size_t gltf_empty_nodes; /* glTF nodes without one */
  size_t deforming_meshes; /* meshes given new vertices at least once */
  uint64_t commits;        /* rp_scene_commit calls that published something */
  uint32_t last_commit_refitted; /* 1: the last such commit refitted moved shapes or new vertices in place */
  uint32_t last_commit_rebuilt;  /* 1: it built an acceleration structure of geometry anew (the
                                    world geometry's, or a mesh's); 0 with last_commit_refitted
                                    1 is the fast path of moving and deforming objects */
  uint32_t pending;              /* 1: changes wait for the next commit */
  uint32_t reserved;
  /* Appended in 0.4. */
  double origin[3];              /* the origin the last commit published (rp_scene_set_origin) */
  /* Appended in 0.5. */
  size_t capsules, cylinders, custom; /* custom: primitives of the engine's own shapes */
  size_t tapered_capsules, tapered_cylinders;
  /* Appended in 0.6. */
  size_t points, lines;             /* objects of points and of lines (glTF ones not counted) */
  size_t point_count, segment_count; /* what they hold */
} rp_scene_info;
/* Errors: NULL scene or info, info_size 0: RP_ERROR_INVALID_ARGUMENT. */
RP_API rp_result rp_scene_stats(rp_scene scene, rp_scene_info* info, size_t info_size);

/* ---- glTF scenes -------------------------------------------------------------------------- */

/* One node of a loaded file, as rp_gltf_desc.on_node receives it. */
typedef struct rp_gltf_node {
  uint32_t index;   /* the node's index in the file */
  int32_t mesh;     /* its mesh's index, or -1 for a node without a mesh (a parent, a camera...) */
  int32_t parent;   /* its parent's index, or -1 for a root of the file's scene */
  uint32_t reserved;
  rp_id id;         /* base_id + index */
  const char* name; /* the node's name, "" when it has none; valid during the callback only */
  float world[16];  /* world from node, column-major: root_transform times the file's own placement */
  /* Appended in 0.4. */
  double world_d[16]; /* the same in double: world coordinates far from 0 (see Large worlds) */
} rp_gltf_node;
typedef void (*rp_gltf_node_callback)(void* user_data, const rp_gltf_node* node);

/* rp_gltf_desc.flags: rp_scene_set_transform on a node of this file moves its descendants with it
   (each keeps its transform relative to its parent). Without it, every node moves alone. */
#define RP_GLTF_CHILDREN_FOLLOW 1u
/* rp_gltf_desc.flags, appended in 0.5: each node with a collider is hit as that collider instead of
   its render mesh, under the node's id; nodes without one have nothing to hit. Colliders are those
   of KHR_physics_rigid_bodies (geometry: a KHR_implicit_shapes shape, or a node's meshes with its
   descendants', as they are or, with convexHull, as their convex hull) and of OMI_physics_body (an
   OMI_physics_shape shape, trimesh and convex ones included; OMI_physics_shape on a node too).
   Spheres, boxes, capsules and cylinders become those shapes, exact, along the node's +y; radii
   that differ make tapered capsules and tapered cylinders (cones). Triggers are not colliders. A
   KHR collider on a node scaled by 0 on every axis is disabled; a negative KHR scale counts as its
   absolute value. Each extension is read by its own draft: defaults differ (KHR capsules are 0.5
   high of radius 0.25, OMI's 1 high of radius 0.5). Without this flag those extensions are
   accepted, even when required, and the render meshes are placed as always.
   Errors: a degenerate or malformed shape, an index out of range: RP_ERROR_PARSE; a shape type
   raypick does not pick (a KHR plane): RP_ERROR_UNSUPPORTED; the message names the field. */
#define RP_GLTF_COLLIDERS 2u
/* rp_gltf_desc.flags, appended in 0.6: points and lines (modes 0 to 3) are skipped and counted in
   rp_gltf_info.skipped_primitives, as before 0.6. Without it they load as points and lines
   (see "Points and lines"): each index of a POINTS primitive is a point (rp_hit.primitive its
   position in the indices), LINES pair them up, LINE_STRIP joins each to the next and LINE_LOOP
   closes the strip; rp_hit.part is the primitive's index in its mesh, as for triangles. */
#define RP_GLTF_SKIP_POINTS_LINES 4u

typedef struct rp_gltf_desc {
  rp_id base_id;                 /* a node with index i gets id base_id + i */
  uint32_t flags;                /* RP_GLTF_CHILDREN_FOLLOW or 0 */
  const float* root_transform;   /* 16 floats, column-major: world from the file's scene, so that
                                    one file can be placed many times; NULL = identity */
  rp_gltf_node_callback on_node; /* called once per node added, parents first, after the whole
                                    file is in the scene (never for a failed load); NULL = none */
  void* user_data;               /* passed to on_node */
  /* Appended in 0.4 (soversion 3). */
  const double* root_transform_d; /* 16 doubles, column-major, used instead of root_transform when
                                     not NULL (both given: RP_ERROR_INVALID_ARGUMENT) */
  /* Appended in 0.6 (soversion 4): the radii of the file's points and lines (primitives of modes
     0 to 3), as rp_points and rp_lines have them; both 0 (the default) is a pixel radius of 3. */
  float pixel_radius;
  float world_radius;
} rp_gltf_desc;
typedef struct rp_gltf_info {
  size_t instance_count;     /* nodes with a mesh that were added */
  size_t mesh_count;         /* distinct meshes placed (each built once, however often it is placed) */
  size_t triangle_count;     /* triangles in those meshes */
  size_t skipped_primitives; /* points and lines left out by RP_GLTF_SKIP_POINTS_LINES */
  size_t node_count;         /* nodes added, with a mesh or without */
  size_t shared_mesh_count;  /* of mesh_count, those an earlier load of the same file on this
                                context had built and that were placed again, not rebuilt */
  /* Appended in 0.6 (soversion 4). */
  size_t point_count;   /* points in the meshes placed (mode 0 primitives, one per index) */
  size_t segment_count; /* line segments in them (modes 1 to 3) */
} rp_gltf_info;

/* Adds the default scene of a glTF 2.0 file (.gltf with external .bin files or data URIs, or
   .glb; scene 0 when none is named): every node it reaches gets id base_id + node index, and
   every node with a mesh becomes an instance of that mesh, placed by root_transform times the
   node's world transform (matrix, or translation * rotation * scale, composed from parent to
   child). A node without a mesh has nothing to hit; its id is there to be moved (with
   RP_GLTF_CHILDREN_FOLLOW, its children follow), and enabling or masking it changes nothing.
   Removing a node leaves its children where they are, no longer following it.
   Each glTF mesh is built once, however many nodes use it, and once per context however many
   times the file is loaded (prefabs): a load of a file whose bytes and buffers are those of an
   earlier load places the meshes that load built while any of them is still in a scene. A hit on
   a node reports id = base_id + node index, part = the mesh's primitive index and primitive = the
   triangle index within that primitive. Triangle lists, strips and fans, indexed or not, every
   accessor type glTF allows for positions and indices (normalised integers of
   KHR_mesh_quantization included), byteStride and sparse accessors, and compressed geometry:
   EXT_meshopt_compression (every mode and filter; fallback buffers need no data) and
   KHR_draco_mesh_compression, required or only used (the compressed data is read either way).
   Points and lines load as points and lines with desc's radii (RP_GLTF_SKIP_POINTS_LINES skips
   them); images are never decoded. Nodes can be moved, hidden and removed by id like any
   instance. Atomic: on any error the scene is exactly as before.
   Errors: missing or unreadable file or buffer: RP_ERROR_IO; malformed JSON or binary, a
   violation of the glTF 2.0 schema in any property raypick reads (required, type, minimum; the
   message names the property, e.g. "meshes[0].primitives is an object; it must be an array"),
   JSON nested deeper than 128 levels, out-of-range accessor, buffer view or index, a projective
   node matrix, a node graph with a cycle or a node with two parents, counts that overflow or
   exceed their buffer view, an accessor without a bufferView of more than 16,777,216 elements:
   RP_ERROR_PARSE; a position or a node's placement beyond +-1.844e18, a placement that shrinks
   as rp_scene_add_instance refuses, or a triangle spanning more than 1e9:
   RP_ERROR_INVALID_ARGUMENT; a compressed stream that does not decode, or that disagrees with the
   accessors or views that describe it: RP_ERROR_PARSE; a required extension raypick does not
   implement (EXT_mesh_gpu_instancing, ...): RP_ERROR_UNSUPPORTED, checked before
   anything else in the file; a node id that is taken or would reach RP_INVALID_ID:
   RP_ERROR_INVALID_OPERATION; unknown flags, or a root_transform that rp_scene_add_instance would
   refuse: RP_ERROR_INVALID_ARGUMENT; a library built without glTF (meson -Dgltf=disabled), or a
   file whose geometry needs meshoptimizer or Draco from one built without it (-Dmeshopt=disabled,
   -Ddraco=disabled): RP_ERROR_UNSUPPORTED, the message naming the option. on_node must not throw
   (C++) or longjmp out; it may call any raypick function. The message names the file and what is
   wrong in it. info may be NULL; it is written only on RP_OK. */
RP_API rp_result rp_scene_add_gltf(rp_scene scene, const char* path, const rp_gltf_desc* desc /* NULL = defaults */,
                                   rp_gltf_info* info /* may be NULL */);
/* The same from a file already in memory (either format); data is read during the call only. */
RP_API rp_result rp_scene_add_gltf_memory(rp_scene scene, const void* data, size_t size,
                                          const char* base_dir /* for external buffers; may be NULL */,
                                          const rp_gltf_desc* desc, rp_gltf_info* info);

#ifdef __cplusplus
}
#endif

#endif /* RAYPICK_RAYPICK_H */
