#include "scene/prototype.hpp"

#include "core/error.hpp"

#include <limits>

namespace rp {

template <class Prim>
void Prototype::append(ShapeSet<Prim>& set, const std::vector<Prim>& prims) {
  if (next_part_ + prims.size() > std::numeric_limits<uint32_t>::max())
    fail(RP_ERROR_INVALID_ARGUMENT, "a prototype holds at most 4294967295 members (rp_hit.part is 32 bits)");
  size_t charged = 0;
  pending_.each_shape_set([&charged](const auto& shapes, unsigned) { charged += bytes_of(shapes); });
  shapes_charge_.set(charged + prims.size() * (sizeof(Prim) + sizeof(rp_id)), "the prototype's shapes");
  try {
    set.prims.reserve(set.prims.size() + prims.size());
    set.ids.reserve(set.ids.size() + prims.size());
  } catch (...) {
    shapes_charge_.set(charged, "the prototype's shapes");  // less: never fails
    throw;
  }
  set.prims.insert(set.prims.end(), prims.begin(), prims.end());
  for (size_t i = 0; i < prims.size(); ++i) set.ids.push_back(next_part_ + i);
  next_part_ += prims.size();
  changed_ = true;
}

void Prototype::add_spheres(const rp_sphere* spheres, size_t count) {
  const std::vector<SpherePrim> prims = make_sphere_prims(spheres, count, "spheres");
  std::lock_guard<std::mutex> lock(mutex_);
  append(pending_.spheres, prims);
}

void Prototype::add_aabbs(const rp_aabb* boxes, size_t count) {
  const std::vector<AabbPrim> prims = make_aabb_prims(boxes, count, "aabbs");
  std::lock_guard<std::mutex> lock(mutex_);
  append(pending_.aabbs, prims);
}

void Prototype::add_obbs(const rp_obb* boxes, size_t count) {
  const std::vector<ObbPrim> prims = make_obb_prims(boxes, count, "obbs");
  std::lock_guard<std::mutex> lock(mutex_);
  append(pending_.obbs, prims);
}

void Prototype::add_capsules(const rp_capsule* capsules, size_t count) {
  const std::vector<CapsulePrim> prims = make_capsule_prims(capsules, count, "capsules");
  std::lock_guard<std::mutex> lock(mutex_);
  append(pending_.capsules, prims);
}

void Prototype::add_cylinders(const rp_cylinder* cylinders, size_t count) {
  const std::vector<CylinderPrim> prims = make_cylinder_prims(cylinders, count, "cylinders");
  std::lock_guard<std::mutex> lock(mutex_);
  append(pending_.cylinders, prims);
}

void Prototype::add_tapered_capsules(const rp_tapered_capsule* capsules, size_t count) {
  const std::vector<TaperedCapsulePrim> prims = make_tapered_capsule_prims(capsules, count, "capsules");
  std::lock_guard<std::mutex> lock(mutex_);
  append(pending_.tapered_capsules, prims);
}

void Prototype::add_tapered_cylinders(const rp_tapered_cylinder* cylinders, size_t count) {
  const std::vector<TaperedCylinderPrim> prims = make_tapered_cylinder_prims(cylinders, count, "cylinders");
  std::lock_guard<std::mutex> lock(mutex_);
  append(pending_.tapered_cylinders, prims);
}

void Prototype::add_custom(const rp_custom_desc& desc) {
  rp_custom_desc unchecked_ids = desc;  // a member's id is not used
  unchecked_ids.ids = nullptr;
  unchecked_ids.count = 0;
  const auto kind = make_custom_kind(unchecked_ids, &context_->stats());
  const std::vector<CustomPrim> prims = make_custom_prims(kind, desc.count);
  std::lock_guard<std::mutex> lock(mutex_);
  append(pending_.custom, prims);
}

void Prototype::add_mesh(const rp_mesh& mesh) {
  add_mesh_data(std::make_shared<const MeshData>(make_mesh_data(mesh, context_->budget())));
}

void Prototype::add_points(const rp_points& points) {
  add_mesh_data(std::make_shared<const MeshData>(make_points_data(points, context_->budget())));
}

void Prototype::add_lines(const rp_lines& lines) {
  add_mesh_data(std::make_shared<const MeshData>(make_lines_data(lines, context_->budget())));
}

void Prototype::add_mesh_data(std::shared_ptr<const MeshData> data) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (next_part_ >= std::numeric_limits<uint32_t>::max())
    fail(RP_ERROR_INVALID_ARGUMENT, "a prototype holds at most 4294967295 members (rp_hit.part is 32 bits)");
  pending_.meshes.push_back(MeshEntry{std::move(data), next_part_});
  ++next_part_;
  changed_ = true;
}

void Prototype::commit() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!changed_ && committed_) return;
  std::shared_ptr<const Blas> blas = build_blas(context_, pending_);
  committed_ = std::move(blas);
  changed_ = false;
}

std::shared_ptr<const Blas> Prototype::committed() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return committed_;
}

}  // namespace rp
