// Points and lines along a ray: their trees traversed with the ray's cone (the width of a pixel
// grows along it), each candidate tested exactly in world space, in double; then merged with
// what Embree found on the surfaces, by the rule in raypick.h ("Points and lines").
#pragma once

#include "core/context.hpp"
#include "query/camera.hpp"
#include "query/options.hpp"
#include "query/rays.hpp"
#include "scene/scene.hpp"

#include <raypick/raypick.h>

#include <vector>

namespace rp {

// The width of a pixel at a world point x, for one ray: base + dot(slope, x).
struct PixelWidth {
  double base = 0.0, slope[3] = {0.0, 0.0, 0.0};
  // A camera's: linear in depth for a perspective one, constant for an orthographic one.
  static PixelWidth of_camera(const Camera& camera);
  // A world ray's cone: width + spread * t at distance t along the unit direction.
  static PixelWidth of_cone(const Ray& ray, double width, double spread);
};

struct WireHit {
  double key;  // where the ray meets it: t - radius(t)
  double t;    // the distance of closest approach
  double position[3];
  rp_id id;
  uint32_t part, primitive;
};

// The point or line met first along the ray with key <= best_key (a surface's distance, or
// INFINITY): true, with `out`, when there is one.
bool nearest_wire(const Snapshot& snapshot, const Ray& ray, const PixelWidth& width, const QueryOptions& options,
                  double best_key, WireHit& out);
// Every object of points or lines the ray meets, once each at its first key, in no order.
void all_wires(const Snapshot& snapshot, const Ray& ray, const PixelWidth& width, const QueryOptions& options,
               std::vector<WireHit>& out);

// The point of any point or line nearest q (radii not counted) within best_distance (ties: the
// smaller id, then primitive): true, with out.t its distance and out.position, when there is one.
bool nearest_wire_point(const Snapshot& snapshot, const double q[3], const QueryOptions& options,
                        double best_distance, WireHit& out);

// The hit as rp_pick reports it: normal toward the ray origin.
void write_wire_hit(const WireHit& wire, const Ray& ray, rp_hit& hit);

// Where a query's pixel widths come from: its camera (rp_pick), or rp_query's cone (rp_intersect).
struct WidthSource {
  bool from_camera;
  PixelWidth camera;
  double width, spread;
  PixelWidth of(const Ray& ray) const { return from_camera ? camera : PixelWidth::of_cone(ray, width, spread); }
};

// For every query whose ray `rays` makes (ClickRays or WorldRays), a point or line that wins
// over hits[i] replaces it. In parallel on the context's threads for large batches, in `order`
// when given (neighbouring queries together walk the same nodes).
template <class Rays>
void pick_wires(Context& context, const Snapshot& snapshot, const Rays& rays, const WidthSource& widths, size_t count,
                rp_hit* hits, const QueryOptions& options, const uint32_t* order = nullptr);
// The same for rp_pick_all: the max_hits entries of each query merged with the objects of
// points and lines its ray meets, by where each is met.
template <class Rays>
void all_wires_into(Context& context, const Snapshot& snapshot, const Rays& rays, const WidthSource& widths,
                    size_t count, size_t max_hits, rp_hit* hits, const QueryOptions& options);

}  // namespace rp
