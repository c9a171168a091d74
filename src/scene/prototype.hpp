// A prototype: geometry defined once and placed many times by instances. Its members are
// numbered in the order added; that number comes back as rp_hit.part.
#pragma once

#include "scene/blas.hpp"

#include <raypick/raypick.h>

#include <memory>
#include <mutex>

namespace rp {

class Prototype {
 public:
  explicit Prototype(std::shared_ptr<Context> context)
      : context_(std::move(context)), shapes_charge_(context_->budget(), 0, "shapes") {}

  // Atomic like the scene's adds.
  void add_spheres(const rp_sphere* spheres, size_t count);
  void add_aabbs(const rp_aabb* boxes, size_t count);
  void add_obbs(const rp_obb* boxes, size_t count);
  void add_capsules(const rp_capsule* capsules, size_t count);
  void add_cylinders(const rp_cylinder* cylinders, size_t count);
  void add_custom(const rp_custom_desc& desc);
  void add_tapered_capsules(const rp_tapered_capsule* capsules, size_t count);
  void add_tapered_cylinders(const rp_tapered_cylinder* cylinders, size_t count);
  void add_mesh(const rp_mesh& mesh);
  void add_points(const rp_points& points);
  void add_lines(const rp_lines& lines);
  void commit();

  std::shared_ptr<const Blas> committed() const;  // nullptr before the first commit
  const std::shared_ptr<Context>& context() const { return context_; }

 private:
  template <class Prim>
  void append(ShapeSet<Prim>& set, const std::vector<Prim>& prims);
  void add_mesh_data(std::shared_ptr<const MeshData> data);

  std::shared_ptr<Context> context_;
  mutable std::mutex mutex_;
  BlasContents pending_;
  MemoryCharge shapes_charge_;  // for pending_'s shapes
  rp_id next_part_ = 0;
  bool changed_ = true;
  std::shared_ptr<const Blas> committed_;
};

}  // namespace rp
