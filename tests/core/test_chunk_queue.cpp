// ChunkQueue (core/chunk_queue.hpp): every item is handed out exactly once, whatever the
// number of threads that take them, and a thread takes its own block's chunks first.
#include <gtest/gtest.h>
#include <omp.h>

#include <vector>

#include "core/chunk_queue.hpp"

namespace pellet {
namespace {

// How often each item of [0, items) was handed out, with `threads` threads taking chunks of a
// queue split into `blocks` blocks.
std::vector<int> times_taken(int64_t items, int64_t chunk, int blocks, int threads) {
  ChunkQueue q;
  q.reset(items, chunk, blocks);
  std::vector<int> taken(size_t(items), 0);
#pragma omp parallel num_threads(threads)
  q.for_each(omp_get_thread_num(), [&](int64_t b, int64_t e) {
    for (int64_t i = b; i < e; ++i) {
#pragma omp atomic
      ++taken[size_t(i)];
    }
  });
  return taken;
}

TEST(ChunkQueue, HandsOutEveryItemOnce) {
  struct Case {
    int64_t items, chunk;
    int blocks, threads;
  };
  // Blocks as many as threads, more (a region with fewer threads than planned), fewer, one
  // chunk larger than all items, items not a multiple of the chunk.
  for (const Case& c : {Case{10000, 64, 2, 2}, Case{10000, 64, 4, 2}, Case{10000, 64, 2, 3},
                        Case{50, 1024, 2, 2}, Case{1001, 7, 3, 3}, Case{1, 1, 2, 2}}) {
    const std::vector<int> taken = times_taken(c.items, c.chunk, c.blocks, c.threads);
    int wrong = 0;
    for (int t : taken) wrong += t != 1;
    EXPECT_EQ(wrong, 0) << c.items << " items, chunks of " << c.chunk << ", " << c.blocks
                        << " blocks, " << c.threads << " threads";
  }
  EXPECT_TRUE(times_taken(0, 32, 2, 2).empty());
}

// One thread alone, as thread 1 of 2 blocks: it takes block 1 (the upper half) in order first,
// then block 0, and the queue can be reset and used again.
TEST(ChunkQueue, AThreadTakesItsOwnBlockFirst) {
  ChunkQueue q;
  for (int round = 0; round < 2; ++round) {
    q.reset(100, 10, 2);
    std::vector<int64_t> begins;
    q.for_each(1, [&](int64_t b, int64_t e) {
      EXPECT_EQ(e - b, 10);
      begins.push_back(b);
    });
    EXPECT_EQ(begins, (std::vector<int64_t>{50, 60, 70, 80, 90, 0, 10, 20, 30, 40}));
  }
}

// A copy is scratch: it hands out nothing until reset.
TEST(ChunkQueue, ACopyStartsEmpty) {
  ChunkQueue q;
  q.reset(100, 10, 2);
  ChunkQueue copy = q;
  int chunks = 0;
  copy.for_each(0, [&](int64_t, int64_t) { ++chunks; });
  EXPECT_EQ(chunks, 0);
  copy.reset(100, 10, 2);
  copy.for_each(0, [&](int64_t, int64_t) { ++chunks; });
  EXPECT_EQ(chunks, 10);
}

}  // namespace
}  // namespace pellet
