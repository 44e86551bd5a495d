// The state of one simulation: particles, walls, contact tables, neighbour list and contact
// history, clock. Plain data; the stages that advance it live in stepper.hpp.
#pragma once
#include <cstdint>
#include <vector>

#include "core/chunk_queue.hpp"
#include "core/contact_table.hpp"
#include "core/neighbor_list.hpp"
#include "core/particles.hpp"
#include "core/wall_history.hpp"
#include "core/walls.hpp"

namespace pellet {

// Wall-clock seconds spent in each stage of the step, accumulated. Within Stepper::run each
// corrector is fused with the next step's predictor: that pass counts as `correct`, and
// `predict` holds only the predictors that ran alone (the first of each run, and step()).
struct StageTimes {
  double predict = 0, neighbors = 0, pair_forces = 0, wall_forces = 0, correct = 0;
  double total() const { return predict + neighbors + pair_forces + wall_forces + correct; }
};

// What the force stages read of a particle, packed in two cache lines: a partner costs one
// line when it is not touching (x, radius) and two when it is, instead of one line per array.
// Written by the predictor each step (stepper.hpp); scratch, not part of the state.
// The half-step velocities are exact (the corrector builds v(t+dt) from them); the half kicks
// dt/2 a(t) are kept in single precision: they only rebuild the predicted velocity
// v(t+dt/2) + dt/2 a(t) that the normal dashpot sees with DashpotVelocity::predicted, which then
// errs by at most 6e-8 of one kick (float rounding), i.e. eta * 6e-8 * dt/2 |a| in the normal
// force. The default half-step dashpot does not read them.
struct alignas(64) PartnerData {
  Vec3 x;  // position at t + dt (m)
  double radius;
  Vec3 v_half;  // v(t + dt/2) (m/s): the velocity that moved the particle
  double mass;
  Vec3 w_half;                 // w(t + dt/2) (rad/s)
  float kick_v[3], kick_w[3];  // dt/2 a(t), dt/2 alpha(t) (0 at prime)
  // With System::dashpot_cap, the particle's share in the cap of each of its contacts' dashpots
  // (law::DashpotCap): n / m and n (1 / m + R^2 / I) (1/kg), n its contacts at the last force
  // evaluation (at least 1); 0 without the cap.
  float split_n, split_t;
  uint16_t type;

  Vec3 half_kick_v() const { return {kick_v[0], kick_v[1], kick_v[2]}; }
  Vec3 half_kick_w() const { return {kick_w[0], kick_w[1], kick_w[2]}; }
  Vec3 v_predicted() const { return v_half + half_kick_v(); }  // v(t + dt), predicted
  Vec3 w_predicted() const { return w_half + half_kick_w(); }
};
static_assert(sizeof(PartnerData) == 128, "PartnerData is two cache lines");

inline PartnerData pack_partner(const Vec3& x, double radius, const Vec3& v_half, double mass,
                                const Vec3& w_half, uint16_t type, const Vec3& kick_v,
                                const Vec3& kick_w, float split_n = 0, float split_t = 0) {
  PartnerData d;
  d.x = x;
  d.radius = radius;
  d.v_half = v_half;
  d.mass = mass;
  d.w_half = w_half;
  d.kick_v[0] = float(kick_v.x), d.kick_v[1] = float(kick_v.y), d.kick_v[2] = float(kick_v.z);
  d.kick_w[0] = float(kick_w.x), d.kick_w[1] = float(kick_w.y), d.kick_w[2] = float(kick_w.z);
  d.split_n = split_n, d.split_t = split_t;
  d.type = type;
  return d;
}

// A pair's force and torque on its partner j (N, N m), in the slot where j's gather reads it
// (NeighborList::tpos): one 48-byte record, so the force stage's scattered write of a touching
// pair dirties one or two cache lines instead of two or three.
struct PartnerShare {
  Vec3 force, torque;
};

// What a touching pair of particle types (a, b) needs of the particles' radii and masses, when
// every particle of a type has one radius and one mass (a scene's types are size classes):
// computed once per list build instead of per contact, by the same expressions, so the pair
// loop's results are the same bit for bit. b_a = R_a / (R_a + R_b), b_b = R_b / (R_a + R_b)
// (lever arms over the centre distance), sqrt_mstar = sqrt(m_a m_b / (m_a + m_b)).
struct TypePairGeometry {
  double b_a = 0, b_b = 0, sqrt_mstar = 0;
};

struct System {
  ParticleStore particles;
  ContactTable contacts;
  WallSet walls;
  NeighborList pairs;
  WallHistory wall_history;
  Vec3 gravity{0, 0, -9.81};  // (m/s^2)
  double dt = 1e-6;           // time step (s)
  // The velocity the normal dashpot sees (core/stepper.hpp, law::DashpotVelocity).
  law::DashpotVelocity dashpot = law::DashpotVelocity::half_step;
  // Cap each contact's dashpots at its share of its particles' masses (law::DashpotCap), which
  // takes the dashpots out of the packed-bed stability limits (core/timestep.hpp). With the
  // half-step dashpot only: with DashpotVelocity::predicted nothing is capped.
  bool dashpot_cap = false;
  double time = 0;  // simulated time (s)
  uint64_t step = 0;
  int reorder_every =
      16;  // reorder particles along a space-filling curve every k list builds (0: never)
  // At each list build, the particles faster than this quantile of the speeds get an extra
  // skin of their own (speed_extra_skin, core/neighbor_list.hpp), so a few fast ones do not set
  // the rebuild rate for all; 0: none, every particle has the list's skin.
  double skin_speed_quantile = 0.99;

  // Scratch of the force stage: contribution of each listed pair to its partner j, in the
  // transposed order; zero while the pair does not interact.
  std::vector<PartnerShare> partner_share;
  // Scratch of the integrator, written by the predictor: each particle's packed copy with the
  // half kicks dt/2 a(t) it applied (read by the force stages and the corrector).
  std::vector<PartnerData> partner_data;
  // Contacts touching at the last force evaluation, per particle (pairs and walls); its own pairs
  // and walls alone (written by the force stages); per transposed slot, 1 while the pair touches
  // (NeighborList::tpos). Kept with System::dashpot_cap only; rebuilt from the contact states
  // when they do not match the particles and the list (Stepper::count_touching).
  std::vector<uint16_t> touching, own_touching;
  std::vector<uint8_t> partner_touching;
  // Scratch of the wall stage: the mesh candidates (indices into mesh_candidates()) that need
  // their walls queried this step, each chunk's at the chunk's start.
  std::vector<uint32_t> wall_active;
  // Scratch of the stages' parallel loops: which thread takes which chunk of the items.
  ChunkQueue work;
  // Scratch of the pair stage: per (type, type) of the contact table, row-major, their
  // TypePairGeometry; types_uniform: every particle in the run (parked ones, massless, left out)
  // has its type's radius and mass, else the pair loop computes per contact. Set at each list
  // build (Stepper::rebuild, which prime() runs): a radius or mass edited later needs prime()
  // again, as the neighbour list does.
  std::vector<TypePairGeometry> type_pairs;
  bool types_uniform = false;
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
