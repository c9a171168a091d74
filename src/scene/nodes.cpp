// glTF nodes in the registry: parents without a mesh, and the hierarchy along which
// RP_GLTF_CHILDREN_FOLLOW moves a node's descendants with it.
#include "scene/scene.hpp"

#include "core/error.hpp"
#include "scene/transform.hpp"

#include <algorithm>

namespace rp {

glm::dmat4 Scene::world_of(const Location& at) const {
  return at.kind == Kind::instance ? instances_[at.index].transform : nodes_[at.index].transform;
}

void Scene::move_linked(rp_id id, const glm::dmat4& transform) {
  // The new world of the node and of each descendant (parent-from-child kept), all checked
  // before any is applied.
  std::vector<std::pair<rp_id, glm::dmat4>> moved = {{id, transform}};
  for (size_t i = 0; i < moved.size(); ++i)
    for (rp_id child : links_.at(moved[i].first).children)
      moved.emplace_back(child, moved[i].second * links_.at(child).local);
  for (const auto& [moved_id, world] : moved) {
    const Location& at = where_.at(moved_id);
    if (at.kind == Kind::instance)
      require_blas_placed_in_range(*instances_[at.index].blas, relative_to(origin_, world),
                                   moved_id == id ? "id " + show_id(id) + " under this transform"
                                                  : "id " + show_id(moved_id) + ", a descendant of id " + show_id(id) +
                                                        ", under the moved transform");
  }
  Link& link = links_.at(id);
  if (link.parent != RP_INVALID_ID) link.local = glm::inverse(world_of(where_.at(link.parent))) * transform;
  for (const auto& [moved_id, world] : moved) {
    const Location& at = where_.at(moved_id);
    if (at.kind == Kind::instance) {
      instances_[at.index].transform = world;
      top_changed_ = true;
    } else {
      nodes_[at.index].transform = world;
    }
  }
}

void Scene::unlink(rp_id id) {
  auto it = links_.find(id);
  if (it == links_.end()) return;
  if (it->second.parent != RP_INVALID_ID) {
    std::vector<rp_id>& siblings = links_.at(it->second.parent).children;
    siblings.erase(std::find(siblings.begin(), siblings.end(), id));
  }
  for (rp_id child : it->second.children) {
    Link& orphan = links_.at(child);
    orphan.parent = RP_INVALID_ID;
    orphan.local = world_of(where_.at(child));
  }
  links_.erase(it);
}

}  // namespace rp
