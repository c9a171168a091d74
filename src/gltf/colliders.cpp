// Colliders for RP_GLTF_COLLIDERS. Where the two drafts differ, each is read by its own text:
// - KHR_implicit_shapes: defaults sphere radius 0.5, box size 1, capsule and cylinder height 0.5
//   and radii 0.25; degenerate shapes are invalid (a zero size or radius; both radii 0); the node's
//   negative scale is taken as its absolute value; a scale of 0 on every axis disables the collider.
// - OMI_physics_shape: defaults sphere radius 0.5, box size 1, radii 0.5, capsule height 1 and
//   cylinder height 2; "convex" and "trimesh" name a mesh; the node's scale applies as given.
// In both a capsule's height is between its spheres' centres, a cylinder's between its discs,
// along the node's +y (radiusTop at +y); radii that differ make the tapered kinds.
#include "gltf/colliders.hpp"

#include "gltf/compression.hpp"
#include "gltf/hull.hpp"
#include "gltf/nodes.hpp"

#include <glm/gtc/matrix_transform.hpp>

#include <cmath>
#include <limits>

namespace rp {

using json = nlohmann::json;

namespace {

const char* name_of(bool khr) { return khr ? "KHR_implicit_shapes" : "OMI_physics_shape"; }

}  // namespace

GltfColliders::GltfColliders(const tinygltf::Model& model, const GltfFile& file, std::shared_ptr<Context> context,
                             std::function<std::shared_ptr<const Blas>(size_t)> mesh_blas)
    : model_(model), file_(file), context_(std::move(context)), mesh_blas_(std::move(mesh_blas)) {
  const json extensions = parsed_extensions(model.extensions_json_string);
  for (bool khr : {true, false}) {
    const json top = extension_object(extensions, name_of(khr));
    json& shapes = khr ? khr_shapes_ : omi_shapes_;
    if (top.is_null()) continue;
    const std::string where = std::string("extensions.") + name_of(khr);
    if (!top.is_object()) file.fail(RP_ERROR_PARSE, where + " is not an object");
    const auto found = top.find("shapes");
    if (found == top.end()) continue;
    if (!found->is_array()) file.fail(RP_ERROR_PARSE, where + ".shapes is not an array");
    shapes = *found;
  }
}

std::shared_ptr<const Blas> GltfColliders::shape(Source source, size_t index) {
  const bool khr = source == Source::khr;
  auto cached = shapes_.find({int(source), index});
  if (cached != shapes_.end()) return cached->second;
  const json& list = khr ? khr_shapes_ : omi_shapes_;
  const std::string where = std::string("extensions.") + name_of(khr) + ".shapes[" + std::to_string(index) + "]";
  const json& shape = list[index];
  if (!shape.is_object()) file_.fail(RP_ERROR_PARSE, where + " is not an object");
  const auto type_it = shape.find("type");
  if (type_it == shape.end() || !type_it->is_string()) file_.fail(RP_ERROR_PARSE, where + ".type is not a string");
  const std::string type = type_it->get<std::string>();
  const json none = json::object();
  const auto params_it = shape.find(type);
  const json& params = params_it == shape.end() ? none : *params_it;
  if (!params.is_object()) file_.fail(RP_ERROR_PARSE, where + "." + type + " is not an object");
  // A number of the shape's parameters: its default when absent; finite; > 0, or >= 0 for radii.
  auto number = [&](const char* field, double fallback, bool zero_allowed) {
    const auto it = params.find(field);
    const double v = it == params.end() ? fallback : it->is_number() ? it->get<double>() : NAN;
    const std::string at = where + "." + type + "." + field;
    if (it != params.end() && !it->is_number()) file_.fail(RP_ERROR_PARSE, at + " is not a number");
    if (!std::isfinite(v) || !(zero_allowed ? v >= 0 : v > 0) || v > 1e18)
      file_.fail(RP_ERROR_PARSE,
                 at + " is " + show(v) + "; it must be " + (zero_allowed ? ">= 0" : "> 0") + " (and at most 1e18)");
    return float(v);
  };
  BlasContents contents;
  if (type == "sphere") {
    contents.spheres.prims.push_back(SpherePrim{{0, 0, 0}, number("radius", 0.5, false)});
    contents.spheres.ids.push_back(0);
  } else if (type == "box") {
    float size[3] = {1, 1, 1};
    const auto it = params.find("size");
    if (it != params.end()) {
      if (!it->is_array() || it->size() != 3) file_.fail(RP_ERROR_PARSE, where + ".box.size is not 3 numbers");
      for (int k = 0; k < 3; ++k) {
        const json& v = (*it)[size_t(k)];
        const double s = v.is_number() ? v.get<double>() : NAN;
        if (!std::isfinite(s) || !(s > 0) || s > 1e18)
          file_.fail(RP_ERROR_PARSE, where + ".box.size[" + std::to_string(k) + "] is " +
                                         (v.is_number() ? show(s) : std::string("not a number")) + "; it must be > 0");
        size[k] = float(s);
      }
    }
    contents.aabbs.prims.push_back(AabbPrim{{-0.5f * size[0], -0.5f * size[1], -0.5f * size[2]},
                                            {0.5f * size[0], 0.5f * size[1], 0.5f * size[2]}});
    contents.aabbs.ids.push_back(0);
  } else if (type == "capsule" || type == "cylinder") {
    const bool capsule = type == "capsule";
    const double height_default = khr ? 0.5 : capsule ? 1.0 : 2.0, radius_default = khr ? 0.25 : 0.5;
    const float height = number("height", height_default, false);
    const float top = number("radiusTop", radius_default, true), bottom = number("radiusBottom", radius_default, true);
    if (!(top > 0 || bottom > 0))
      file_.fail(RP_ERROR_PARSE, where + "." + type + " has radiusTop and radiusBottom 0; one must be > 0");
    // Checked as the API's adds check them (a cylinder too short for float is refused there), as
    // a malformed file.
    const float y = 0.5f * height;
    const std::string name = where + "." + type;
    auto made = [&](auto make, const auto& given, auto& set) {
      try {
        set.prims = make(&given, 1, name.c_str());
      } catch (const Error& error) {
        file_.fail(RP_ERROR_PARSE, error.message);
      }
      set.ids.push_back(0);
    };
    if (top == bottom && capsule)
      made(make_capsule_prims, rp_capsule{{0, -y, 0}, {0, y, 0}, top, 0}, contents.capsules);
    else if (top == bottom)
      made(make_cylinder_prims, rp_cylinder{{0, -y, 0}, {0, y, 0}, top, 0}, contents.cylinders);
    else if (capsule)
      made(make_tapered_capsule_prims, rp_tapered_capsule{{0, -y, 0}, {0, y, 0}, bottom, top, 0},
           contents.tapered_capsules);
    else
      made(make_tapered_cylinder_prims, rp_tapered_cylinder{{0, -y, 0}, {0, y, 0}, bottom, top, 0},
           contents.tapered_cylinders);
  } else if (!khr && (type == "convex" || type == "trimesh")) {
    const auto it = params.find("mesh");
    const double mesh = it != params.end() && it->is_number() ? it->get<double>() : -1;
    if (!(mesh >= 0) || mesh != std::floor(mesh) || mesh >= double(model_.meshes.size()))
      file_.fail(RP_ERROR_PARSE, where + "." + type + ".mesh is " + (it == params.end() ? "missing" : it->dump()) +
                                     "; it must name one of the file's " + std::to_string(model_.meshes.size()) +
                                     " meshes");
    auto blas = mesh_shape(size_t(mesh), type == "convex", where + "." + type);
    shapes_[{int(source), index}] = blas;
    return blas;
  } else {
    file_.fail(RP_ERROR_UNSUPPORTED,
               where + ".type is \"" + type + "\"; raypick picks " +
                   (khr ? "sphere, box, capsule and cylinder" : "sphere, box, capsule, cylinder, convex and trimesh") +
                   " shapes");
  }
  auto blas = build_blas(context_, std::move(contents));
  shapes_[{int(source), index}] = blas;
  return blas;
}

std::shared_ptr<const Blas> GltfColliders::triangles_of(const std::vector<double>& xyz,
                                                        const std::vector<uint32_t>& indices,
                                                        const std::string& where) {
  auto data = std::make_shared<MeshData>();
  const size_t vertices = xyz.size() / 3;
  file_.charge(data->charge, mesh_bytes(vertices, indices.size() / 3), "a glTF collider mesh");
  data->vertex_count = vertices;
  data->vertices.resize(3 * vertices + 1, 0.0f);
  for (size_t i = 0; i < 3 * vertices; ++i) {
    const float v = float(xyz[i]);
    if (!std::isfinite(v)) file_.fail(RP_ERROR_PARSE, where + ": a vertex is not finite in float");
    data->vertices[i] = v;
  }
  data->indices = indices;
  data->triangle_count = indices.size() / 3;
  file_.named([&] { find_bounds(*data, where); });
  file_.named([&] { check_triangle_spans(*data, where + ":"); });
  BlasContents contents;
  if (data->triangle_count) contents.meshes.push_back(MeshEntry{std::move(data), 0});
  return build_blas(context_, std::move(contents));
}

std::shared_ptr<const Blas> GltfColliders::hull_of(const std::vector<double>& xyz, const std::string& where) {
  const std::vector<uint32_t> hull = convex_hull(xyz);
  if (hull.empty())
    file_.fail(RP_ERROR_PARSE, where + ": its vertices span no volume, so they have no convex hull to pick");
  return triangles_of(xyz, hull, where);
}

namespace {

// Appends the triangles of every primitive of a built mesh BLAS, placed by `placed`.
void gather(const Blas& mesh, const glm::dmat4& placed, std::vector<double>& xyz, std::vector<uint32_t>& indices) {
  for (const MeshEntry& entry : mesh.contents.meshes) {
    const MeshData& m = *entry.data;
    if (m.is_wire()) continue;  // points and lines collide with nothing
    const uint32_t base = uint32_t(xyz.size() / 3);
    for (size_t v = 0; v < m.vertex_count; ++v) {
      const glm::dvec4 p = placed * glm::dvec4(m.vertices[3 * v], m.vertices[3 * v + 1], m.vertices[3 * v + 2], 1.0);
      xyz.insert(xyz.end(), {p.x, p.y, p.z});
    }
    for (uint32_t i : m.indices) indices.push_back(base + i);
  }
}

}  // namespace

std::shared_ptr<const Blas> GltfColliders::mesh_shape(size_t mesh, bool hull, const std::string& where) {
  std::shared_ptr<const Blas> built = mesh_blas_(mesh);
  if (!hull && !built->wires) return built;
  std::vector<double> xyz;
  std::vector<uint32_t> indices;
  gather(*built, glm::dmat4(1.0), xyz, indices);
  if (!hull && indices.empty())
    file_.fail(RP_ERROR_PARSE, where + " names mesh " + std::to_string(mesh) + ", which has no triangles");
  return hull ? hull_of(xyz, where) : triangles_of(xyz, indices, where);
}

std::shared_ptr<const Blas> GltfColliders::node_meshes(size_t index, bool hull, const std::string& where) {
  const tinygltf::Node& root = model_.nodes[index];
  if (root.children.empty() && !hull) {
    if (root.mesh < 0 || size_t(root.mesh) >= model_.meshes.size())
      file_.fail(RP_ERROR_PARSE, where + " names node " + std::to_string(index) + ", which has no mesh");
    std::shared_ptr<const Blas> built = mesh_blas_(size_t(root.mesh));
    if (!built->wires) return built;
  }
  // The node's meshes and its descendants', in its space (the file's node graph is a forest).
  std::vector<double> xyz;
  std::vector<uint32_t> indices;
  std::vector<std::pair<size_t, glm::dmat4>> stack = {{index, glm::dmat4(1.0)}};
  while (!stack.empty()) {
    const auto [n, placed] = stack.back();
    stack.pop_back();
    const tinygltf::Node& node = model_.nodes[n];
    if (node.mesh >= 0 && size_t(node.mesh) < model_.meshes.size())
      gather(*mesh_blas_(size_t(node.mesh)), placed, xyz, indices);
    for (int child : node.children)
      stack.push_back({size_t(child), placed * local_transform(model_.nodes[size_t(child)], file_, size_t(child))});
  }
  if (indices.empty())
    file_.fail(RP_ERROR_PARSE, where + " names node " + std::to_string(index) + ", which has no triangles");
  return hull ? hull_of(xyz, where) : triangles_of(xyz, indices, where);
}

size_t GltfColliders::index_in(const json& v, size_t count, const std::string& at, const char* what) const {
  const double i = v.is_number() ? v.get<double>() : -1;
  if (!(i >= 0) || i != std::floor(i) || i >= double(count))
    file_.fail(RP_ERROR_PARSE, at + " is " + v.dump() + "; the file has " + std::to_string(count) + " " + what);
  return size_t(i);
}

GltfColliders::Placed GltfColliders::of(size_t index) {
  const tinygltf::Node& node = model_.nodes[index];
  const std::string where = "node " + std::to_string(index) + " ";
  Placed placed;
  // KHR_physics_rigid_bodies first; then OMI_physics_body, or OMI_physics_shape on the node.
  const json extensions = parsed_extensions(node.extensions_json_string);
  const json khr = extension_object(extensions, "KHR_physics_rigid_bodies");
  if (khr.is_object() && khr.contains("collider")) {
    const std::string at = where + "extensions.KHR_physics_rigid_bodies.collider.geometry";
    const json& collider = khr["collider"];
    const json geometry = collider.is_object() && collider.contains("geometry") ? collider["geometry"] : json();
    if (!geometry.is_object()) file_.fail(RP_ERROR_PARSE, at + " is not an object");
    const bool hull =
        geometry.contains("convexHull") && geometry["convexHull"].is_boolean() && geometry["convexHull"].get<bool>();
    auto index_of = [&](const char* field, size_t count, const char* what) {
      return index_in(geometry[field], count, at + "." + field, what);
    };
    // A scale of 0 on every axis disables the collider; a negative one counts as its absolute value.
    const std::vector<double>& s = node.scale;
    if (s.size() == 3 && s[0] == 0 && s[1] == 0 && s[2] == 0) return placed;
    if (geometry.contains("shape")) {
      const size_t shape_index =
          index_of("shape", khr_shapes_.is_array() ? khr_shapes_.size() : 0, "KHR_implicit_shapes shapes");
      placed.blas = shape(Source::khr, shape_index);
      if (s.size() == 3)
        placed.local = glm::scale(glm::dmat4(1.0), glm::dvec3(s[0] < 0 ? -1 : 1, s[1] < 0 ? -1 : 1, s[2] < 0 ? -1 : 1));
    } else if (geometry.contains("node")) {
      placed.blas = node_meshes(index_of("node", model_.nodes.size(), "nodes"), hull, at + ".node");
    } else {
      file_.fail(RP_ERROR_PARSE, at + " has neither shape nor node");
    }
    return placed;
  }
  json omi = extension_object(extensions, "OMI_physics_body");
  json reference;
  std::string at;
  if (omi.is_object() && omi.contains("collider")) {
    reference = omi["collider"];
    at = where + "extensions.OMI_physics_body.collider.shape";
  } else {
    reference = extension_object(extensions, "OMI_physics_shape");
    at = where + "extensions.OMI_physics_shape.shape";
  }
  if (!reference.is_object() || !reference.contains("shape")) return placed;
  const size_t i =
      index_in(reference["shape"], omi_shapes_.is_array() ? omi_shapes_.size() : 0, at, "OMI_physics_shape shapes");
  placed.blas = shape(Source::omi, i);
  return placed;
}

}  // namespace rp
