// Heap accounting for the benchmark: pellet_bench replaces the global operator new/delete
// (heap_tracker.cpp) to count the bytes in use, their peak and the number of allocations, so
// it can report the peak heap of one System while it steps, build scratch and every transient
// included, and whether the step allocates at all.
#pragma once
#include <cstdint>

namespace bench_heap {
int64_t bytes_in_use();  // bytes allocated through operator new and not yet deleted
int64_t peak_bytes();    // the largest bytes_in_use() since the last reset_peak()
uint64_t allocations();  // calls of operator new so far
void reset_peak();       // peak_bytes() := bytes_in_use()
}  // namespace bench_heap
