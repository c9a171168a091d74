#include "query/options.hpp"

namespace rp {

IdSet::IdSet(const rp_id* ids, size_t count) {
  if (count == 0) return;
  size_t size = 16;
  while (size < 2 * count) size *= 2;
  shift_ = 64;
  for (size_t s = size; s > 1; s /= 2) --shift_;
  slots_.assign(size, RP_INVALID_ID);
  for (size_t i = 0; i < count; ++i) {
    const rp_id id = ids[i];
    if (id == RP_INVALID_ID) continue;  // no object has it
    size_t at = slot_of(id);
    while (slots_[at] != RP_INVALID_ID && slots_[at] != id) at = (at + 1) & (size - 1);
    slots_[at] = id;
  }
}

}  // namespace rp
