// Replaces the global operator new/delete of pellet_bench (all forms, aligned ones included)
// with malloc-backed versions that keep a header with the block's size, counted in atomics.
#include "heap_tracker.hpp"

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

namespace {
std::atomic<int64_t> g_in_use{0}, g_peak{0};
std::atomic<uint64_t> g_allocations{0};
constexpr size_t kHeader = 16;  // keeps the 16-byte alignment of malloc

void count_in(size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  const int64_t now = g_in_use.fetch_add(int64_t(n), std::memory_order_relaxed) + int64_t(n);
  int64_t peak = g_peak.load(std::memory_order_relaxed);
  while (now > peak && !g_peak.compare_exchange_weak(peak, now, std::memory_order_relaxed)) {
  }
}

// Block layout: [header: size at its end][user bytes]; the header is max(align, 16) bytes.
void* allocate(size_t n, size_t align) {
  const size_t header = align > kHeader ? align : kHeader;
  void* base = nullptr;
  if (align > kHeader) {
    if (posix_memalign(&base, align, header + n) != 0) base = nullptr;
  } else {
    base = std::malloc(header + n);
  }
  if (!base) throw std::bad_alloc();
  char* user = static_cast<char*>(base) + header;
  reinterpret_cast<size_t*>(user)[-1] = n;
  count_in(n);
  return user;
}

void release(void* p, size_t align) {
  if (!p) return;
  const size_t header = align > kHeader ? align : kHeader;
  char* user = static_cast<char*>(p);
  g_in_use.fetch_sub(int64_t(reinterpret_cast<size_t*>(user)[-1]), std::memory_order_relaxed);
  std::free(user - header);
}
}  // namespace

namespace bench_heap {
int64_t bytes_in_use() { return g_in_use.load(); }
int64_t peak_bytes() { return g_peak.load(); }
uint64_t allocations() { return g_allocations.load(); }
void reset_peak() { g_peak.store(g_in_use.load()); }
}  // namespace bench_heap

void* operator new(size_t n) { return allocate(n, 0); }
void* operator new[](size_t n) { return allocate(n, 0); }
void* operator new(size_t n, std::align_val_t a) { return allocate(n, size_t(a)); }
void* operator new[](size_t n, std::align_val_t a) { return allocate(n, size_t(a)); }
void* operator new(size_t n, const std::nothrow_t&) noexcept {
  try {
    return allocate(n, 0);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](size_t n, const std::nothrow_t&) noexcept {
  try {
    return allocate(n, 0);
  } catch (...) {
    return nullptr;
  }
}
void operator delete(void* p) noexcept { release(p, 0); }
void operator delete[](void* p) noexcept { release(p, 0); }
void operator delete(void* p, size_t) noexcept { release(p, 0); }
void operator delete[](void* p, size_t) noexcept { release(p, 0); }
void operator delete(void* p, std::align_val_t a) noexcept { release(p, size_t(a)); }
void operator delete[](void* p, std::align_val_t a) noexcept { release(p, size_t(a)); }
void operator delete(void* p, size_t, std::align_val_t a) noexcept { release(p, size_t(a)); }
void operator delete[](void* p, size_t, std::align_val_t a) noexcept { release(p, size_t(a)); }
void operator delete(void* p, const std::nothrow_t&) noexcept { release(p, 0); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { release(p, 0); }
