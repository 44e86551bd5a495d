// Work split of the stepper's parallel loops over particles and wall candidates. The items are
// cut into chunks, and the chunks into one contiguous block per thread. Each thread takes the
// chunks of its own block in order, then helps with the others' remaining chunks. A thread thus
// keeps the same particles from pass to pass (its cache holds them: a 2,000-particle scene ran
// 1.65x slower when the chunks went to whichever thread was free), and a thread that runs
// slower (a vCPU sharing its core with another guest, an efficiency core) does not hold up the
// step: on the 2-vCPU VM one thread ran its equal half 1.45x as long as the other in some runs.
// Which thread computes an item never changes its arithmetic, so results are the same bit for
// bit whoever takes it.
#pragma once
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <memory>

namespace pellet {

class ChunkQueue {
 public:
  ChunkQueue() = default;
  // Scratch: a copy starts empty (reset() sets it up before each loop).
  ChunkQueue(const ChunkQueue&) {}
  ChunkQueue& operator=(const ChunkQueue&) { return *this; }

  // Items [0, items) in chunks of `chunk`, split into `blocks` blocks (one per thread). Called
  // outside the parallel region, before each loop.
  void reset(int64_t items, int64_t chunk, int blocks) {
    blocks = std::max(blocks, 1);
    if (blocks > capacity_) {
      cursors_ = std::make_unique<Cursor[]>(size_t(blocks));
      capacity_ = blocks;
    }
    blocks_ = blocks;
    items_ = items;
    chunk_ = std::max<int64_t>(chunk, 1);
    const int64_t chunks = (items + chunk_ - 1) / chunk_;
    for (int b = 0; b < blocks; ++b) {
      cursors_[b].next.store(chunks * b / blocks, std::memory_order_relaxed);
      cursors_[b].end = chunks * (b + 1) / blocks;
    }
  }

  // Called by every thread of the region (tid = omp_get_thread_num()): body(begin, end) for the
  // chunks this thread takes, its own block's first. Every chunk is taken exactly once.
  template <class Body>
  void for_each(int tid, Body&& body) {
    for (int k = 0; k < blocks_; ++k) {
      Cursor& c = cursors_[(tid + k) % blocks_];
      for (;;) {
        const int64_t q = c.next.fetch_add(1, std::memory_order_relaxed);
        if (q >= c.end) break;
        body(q * chunk_, std::min(items_, (q + 1) * chunk_));
      }
    }
  }

 private:
  struct alignas(64) Cursor {  // one cache line each: the threads' claims do not contend
    std::atomic<int64_t> next{0};
    int64_t end = 0;
  };
  std::unique_ptr<Cursor[]> cursors_;
  int capacity_ = 0, blocks_ = 0;
  int64_t items_ = 0, chunk_ = 1;
};

}  // namespace pellet
