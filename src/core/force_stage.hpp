// What the force stages (core/pair_stage.hpp, core/wall_stage.hpp) and the Stepper share: whether
// the dashpot cap is on, and the loop that shares a stage's items out among the threads.
#pragma once
#include <omp.h>

#include <algorithm>
#include <cstdint>

#include "core/contact_laws.hpp"
#include "core/system.hpp"

namespace pellet {

// The dashpot cap is on (System::dashpot_cap), with the half-step dashpot it is made for; with
// the predicted one nothing is capped.
inline bool dashpot_capped(const System& s) {
  return s.dashpot_cap && s.dashpot == law::DashpotVelocity::half_step;
}

// body(begin, end) over [0, items) in chunks shared out by System::work (core/chunk_queue.hpp)
// among the threads of one parallel region: about 16 chunks per thread, 32 to 1024 particles
// or wall candidates each.
template <class Body>
void parallel_chunks(System& s, int64_t items, const Body& body) {
  const int threads = omp_get_max_threads();
  s.work.reset(items, std::clamp<int64_t>(items / (16 * int64_t(threads)), 32, 1024), threads);
#pragma omp parallel
  s.work.for_each(omp_get_thread_num(), body);
}

}  // namespace pellet
