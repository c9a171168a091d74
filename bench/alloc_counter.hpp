// Counts heap allocations in the whole process (raypick, Embree, TBB, the C++ runtime) while
// enabled, by interposing the malloc family: the check that a warm batch allocates nothing.
#pragma once

#include <cstdint>

namespace bench {

void start_counting_allocations();
uint64_t stop_counting_allocations();  // allocations since start

}  // namespace bench
