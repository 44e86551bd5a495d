// The state of one simulation: particles, walls, contact tables, neighbour list and contact
// history, clock. Plain data; the stages that advance it live in stepper.hpp.
#pragma once
#include <cstdint>
#include <vector>

#include "core/contact_table.hpp"
#include "core/neighbor_list.hpp"
#include "core/particles.hpp"
#include "core/wall_history.hpp"
#include "core/walls.hpp"

namespace pellet {

// Wall-clock seconds spent in each stage of the step, accumulated.
struct StageTimes {
  double predict = 0, neighbors = 0, pair_forces = 0, wall_forces = 0, correct = 0;
  double total() const { return predict + neighbors + pair_forces + wall_forces + correct; }
};

// What the pair loop reads of a particle, packed: a partner costs one cache line when it is
// not touching (x, radius) and two or three when it is, instead of one line per array. Written
// by the integrator each step (stepper.hpp); scratch, not part of the state.
struct alignas(32) PartnerData {
  Vec3 x;
  double radius;
  Vec3 v;  // predicted velocity (m/s)
  double mass;
  Vec3 w;  // predicted spin (rad/s)
  uint16_t type;
  Vec3 kick_v, kick_w;  // the half kicks dt/2 a(t) of the last predict (0 at prime)
};

struct System {
  ParticleStore particles;
  ContactTable contacts;
  WallSet walls;
  NeighborList pairs;
  WallHistory wall_history;
  Vec3 gravity{0, 0, -9.81};  // (m/s^2)
  double dt = 1e-6;           // time step (s)
  double time = 0;            // simulated time (s)
  uint64_t step = 0;
  int reorder_every =
      16;  // reorder particles along a space-filling curve every k list builds (0: never)

  // Scratch of the force stage: contribution of each listed pair to its partner j.
  std::vector<Vec3> pair_force_j, pair_torque_j;
  // Scratch of the integrator, written by the predictor: each particle's packed copy with the
  // half kicks dt/2 a(t) it applied (read by the force stages and the corrector).
  std::vector<PartnerData> partner_data;
  StageTimes times;
  bool primed = false;  // forces at the current time have been computed
};

// True when the wall history has one row per particle (there are plane walls), false when it
// has one per mesh candidate (WallHistory).
inline bool wall_history_per_particle(const WallSet& w) { return !w.planes.empty(); }

// Row of particle i in System::wall_history, or -1 when it holds none (not a mesh candidate).
inline int64_t wall_history_row(const System& s, size_t i) {
  const int64_t row =
      wall_history_per_particle(s.walls) ? static_cast<int64_t>(i) : s.walls.near_slot(i);
  return row >= 0 && static_cast<size_t>(row + 1) * kWallSlots <= s.wall_history.slots.size() ? row
                                                                                              : -1;
}

}  // namespace pellet
