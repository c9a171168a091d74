// The batch engine's counting sort on its own: the one stable order by key, whatever the number
// of blocks and whether they run one after another or on threads of their own.
#include "core/counting_sort.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <random>
#include <thread>
#include <vector>

namespace {

struct Item {
  uint32_t key;
  uint32_t original;  // position in the input, to see stability
};

// Runs every block on the calling thread, in order.
struct InOrder {
  template <class Body>
  void operator()(size_t blocks, const Body& body) const {
    for (size_t b = 0; b < blocks; ++b) body(b);
  }
};

// Runs every block on a thread of its own, at once.
struct OnThreads {
  template <class Body>
  void operator()(size_t blocks, const Body& body) const {
    std::vector<std::thread> threads;
    for (size_t b = 0; b < blocks; ++b) threads.emplace_back([&body, b] { body(b); });
    for (std::thread& t : threads) t.join();
  }
};

// bulk: the keys are given a block's range at a time (key_of(begin, end, keys)), not one by one.
template <class ForEachBlock>
std::vector<Item> sorted(const std::vector<Item>& items, size_t keys, size_t blocks, const ForEachBlock& run,
                         rp::CountingSortBuffers& buffers, bool bulk = false) {
  std::vector<Item> out(items.size(), Item{~0u, ~0u});
  Item* const destination = out.data();
  const Item* const source = items.data();
  const auto place = [source, destination](size_t i, uint32_t at) { destination[at] = source[i]; };
  const auto address = [destination](uint32_t at) { return &destination[at]; };
  if (bulk)
    rp::counting_sort(
        run, blocks, items.size(), keys, buffers,
        [source](size_t begin, size_t end, uint32_t* key) {
          for (size_t i = begin; i < end; ++i) key[i - begin] = source[i].key;
        },
        place, address);
  else
    rp::counting_sort(run, blocks, items.size(), keys, buffers, [source](size_t i) { return source[i].key; }, place,
                      address);
  return out;
}

std::vector<Item> random_items(size_t n, uint32_t keys, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<uint32_t> key(0, keys - 1);
  std::vector<Item> items(n);
  for (size_t i = 0; i < n; ++i) items[i] = Item{key(rng), uint32_t(i)};
  return items;
}

void expect_stable_order(const std::vector<Item>& items, const std::vector<Item>& out,
                         const rp::CountingSortBuffers& buffers) {
  std::vector<Item> expected = items;
  std::stable_sort(expected.begin(), expected.end(), [](const Item& a, const Item& b) { return a.key < b.key; });
  ASSERT_EQ(out.size(), expected.size());
  for (size_t i = 0; i < out.size(); ++i) {
    ASSERT_EQ(out[i].key, expected[i].key) << "position " << i;
    ASSERT_EQ(out[i].original, expected[i].original) << "position " << i;
  }
  // rank[i] is where input item i went: a permutation, and the inverse of the output's order.
  ASSERT_EQ(buffers.rank.size(), items.size());
  for (size_t i = 0; i < items.size(); ++i) ASSERT_EQ(out[buffers.rank[i]].original, i) << "item " << i;
}

TEST(CountingSort, HandWorkedExample) {
  // Keys 2 0 1 0 2 0: zeros first in input order (items 1, 3, 5), then the one (2), then the twos.
  const std::vector<Item> items = {{2, 0}, {0, 1}, {1, 2}, {0, 3}, {2, 4}, {0, 5}};
  rp::CountingSortBuffers buffers;
  const std::vector<Item> out = sorted(items, 3, 2, InOrder{}, buffers);
  const uint32_t order[] = {1, 3, 5, 2, 0, 4};
  for (size_t i = 0; i < 6; ++i) EXPECT_EQ(out[i].original, order[i]) << i;
  const uint32_t rank[] = {4, 0, 3, 1, 5, 2};
  for (size_t i = 0; i < 6; ++i) EXPECT_EQ(buffers.rank[i], rank[i]) << i;
}

TEST(CountingSort, TheOneStableOrderWhateverTheBlocks) {
  rp::CountingSortBuffers buffers;  // reused, as the batch engine's scratch is
  for (size_t n : {size_t(0), size_t(1), size_t(31), size_t(1000), size_t(100003)})
    for (uint32_t keys : {1u, 7u, 4096u})
      for (size_t blocks : {size_t(1), size_t(2), size_t(3), size_t(8)}) {
        const std::vector<Item> items = random_items(n, keys, n * 131 + keys);
        expect_stable_order(items, sorted(items, keys, blocks, InOrder{}, buffers), buffers);
        expect_stable_order(items, sorted(items, keys, blocks, OnThreads{}, buffers), buffers);
        expect_stable_order(items, sorted(items, keys, blocks, OnThreads{}, buffers, true), buffers);
      }
}

TEST(CountingSort, MoreBlocksThanItemsAndEveryItemOneKey) {
  rp::CountingSortBuffers buffers;
  const std::vector<Item> items = random_items(5, 1, 3);
  expect_stable_order(items, sorted(items, 1, 16, OnThreads{}, buffers), buffers);
  // Keys in descending order: the sort reverses them.
  std::vector<Item> descending(50);
  for (uint32_t i = 0; i < 50; ++i) descending[i] = Item{49 - i, i};
  const std::vector<Item> out = sorted(descending, 50, 4, InOrder{}, buffers);
  for (uint32_t i = 0; i < 50; ++i) EXPECT_EQ(out[i].original, 49 - i);
}

TEST(CountingSort, BlocksFollowThreadsAndSize) {
  EXPECT_EQ(rp::counting_sort_blocks(8, 10), 1u);         // small inputs are not split
  EXPECT_EQ(rp::counting_sort_blocks(8, 65536 * 3), 3u);  // at least 64k items a block
  EXPECT_EQ(rp::counting_sort_blocks(2, 1 << 20), 2u);    // one a thread
  EXPECT_EQ(rp::counting_sort_blocks(0, 1 << 20), 1u);
}

}  // namespace
