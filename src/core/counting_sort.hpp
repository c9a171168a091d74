// A stable parallel counting sort of items by small integer keys, the sort of clicks by screen
// tile and of world rays by cell.
#pragma once

#include "core/compiler.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <vector>

namespace rp {

// What a sort needs between calls, kept so that a warm batch allocates nothing.
struct CountingSortBuffers {
  std::vector<uint32_t> key;           // each item's key
  std::vector<uint32_t> rank;          // each item's position in key order
  std::vector<uint32_t> bucket_start;  // per block and key: how many items, then where they go
};

// Blocks of the input sorted in parallel: one per thread, each of at least 64k items, so that
// small sorts are not split.
inline size_t counting_sort_blocks(unsigned threads, size_t n) {
  return std::min<size_t>(std::max<size_t>(threads, 1), std::max<size_t>(n / 65536, 1));
}

// Sorts n items (n < 2^32) by key_of(i) < keys. Writes each item's position in key order to
// buffers.rank (in input order) and calls place(i, at) to copy item i there; destination(at) is
// that place's address, to prefetch. key_of may instead be key_of(begin, end, keys), writing the
// keys of items [begin, end) to keys[0, end - begin): a loop that can be vector code. The input
// is split into `blocks` contiguous blocks; each counts, then scatters, its own items, run as
// for_each_block(blocks, body) calling body(b) for every b < blocks (in parallel or not).
// Stable: the result is the one stable order whatever the block count. key_of, place and
// destination are copied into each block's work, so they should hold values, not references
// (read through references, they were reloaded for every item; a bulk key_of reads them once).
template <class ForEachBlock, class KeyOf, class Place, class Destination>
void counting_sort(const ForEachBlock& for_each_block, size_t blocks, size_t n, size_t keys,
                   CountingSortBuffers& buffers, const KeyOf& key_of, const Place& place,
                   const Destination& destination) {
  blocks = std::max<size_t>(blocks, 1);
  const size_t block_size = (n + blocks - 1) / blocks;
  buffers.key.resize(n);
  buffers.rank.resize(n);
  std::vector<uint32_t>& start = buffers.bucket_start;
  start.assign(blocks * keys, 0);
  uint32_t* const key_data = buffers.key.data();
  uint32_t* const rank_data = buffers.rank.data();
  uint32_t* const start_data = start.data();
  for_each_block(blocks, [=](size_t b) {
    const KeyOf key_of_local = key_of;
    uint32_t* const key = key_data;
    uint32_t* const count = start_data + b * keys;
    const size_t begin = b * block_size, end = std::min(n, begin + block_size);
    if constexpr (std::is_invocable_v<KeyOf, size_t, size_t, uint32_t*>) {
      if (begin < end) key_of_local(begin, end, key + begin);
      for (size_t i = begin; i < end; ++i) ++count[key[i]];
    } else {
      for (size_t i = begin; i < end; ++i) {
        const uint32_t k = key_of_local(i);
        key[i] = k;
        ++count[k];
      }
    }
  });
  uint32_t position = 0;
  for (size_t k = 0; k < keys; ++k)
    for (size_t b = 0; b < blocks; ++b) {
      const uint32_t count = start[b * keys + k];
      start[b * keys + k] = position;
      position += count;
    }
  for_each_block(blocks, [=](size_t b) {
    const Place place_local = place;
    const Destination destination_local = destination;
    const uint32_t* const key = key_data;
    uint32_t* const rank = rank_data;
    uint32_t* const next = start_data + b * keys;
    for (size_t i = b * block_size, end = std::min(n, i + block_size); i < end; ++i) {
      // The counter a little ahead, and the destination further ahead from its counter as it
      // stands now (the same or the next cache line).
      if (i + 32 < end) {
        RP_PREFETCH_FOR_WRITE(&next[key[i + 16]]);
        RP_PREFETCH_FOR_WRITE(destination_local(next[key[i + 32]]));
      }
      const uint32_t at = next[key[i]]++;
      rank[i] = at;
      place_local(i, at);
    }
  });
}

}  // namespace rp
