// The wall stage (core/stepper.hpp): each particle's contacts with the planes and the mesh walls
// (WallSet::hits) through the contact model's laws (Base, Cohesion, Rolling), matched to the
// particle's wall slots (their history: spring, state, the laws' history), its force and torque
// added to p.f, p.t; with the dashpot cap it adds the touching contacts to the counts.
#pragma once
#include <cmath>
#include <cstdint>

#include "core/cohesion.hpp"
#include "core/contact_laws.hpp"
#include "core/force_stage.hpp"
#include "core/rolling_resistance.hpp"
#include "core/system.hpp"

namespace pellet {

template <class Cohesion, class Rolling, class Base>
class WallStage {
 public:
  WallStage(const Cohesion& cohesion, const Rolling& rolling) : coh_(cohesion), roll_(rolling) {}

  void run(System& s, bool half_step) const {
    if (s.walls.empty()) return;
    ParticleStore& p = s.particles;
    WallSet& walls = s.walls;
    walls.prepare(s.time);
    WallHalfStep half;
    half.on = half_step;
    half.h = 0.5 * s.dt;
    half.n_planes = walls.planes.size();
    half.walls = &walls;
    if (!walls.planes.empty()) {  // planes reach every particle
      const int64_t n = static_cast<int64_t>(p.size());
      parallel_chunks(s, n, [&](int64_t begin, int64_t end) {
        for (int64_t i = begin; i < end; ++i)
          wall_forces_of(s, static_cast<uint32_t>(i), walls.near_slot(i), i, half);
      });
      return;
    }
    // Meshes only: the mesh candidates, but not those whose last query found no contact and
    // which have not moved its clearance since (WallSet::quiet; about two thirds of them in a
    // settled dry bed, a quarter in the wet one). In chunks of candidates (System::work; the
    // active ones crowd into part of the pan): each chunk lists its active candidates, then
    // computes them with their scattered data (packed copy, history row, force) prefetched.
    // Each candidate writes only its own particle's force, so which thread computes it does not
    // change the result.
    const std::vector<uint32_t>& near = walls.mesh_candidates();
    const int64_t count = static_cast<int64_t>(near.size());
    if (s.wall_active.size() < near.size()) s.wall_active.resize(near.size());
    uint32_t* active = s.wall_active.data();
    const PartnerData* pd = s.partner_data.data();
    parallel_chunks(s, count, [&](int64_t q0, int64_t q1) {
      int64_t end = q0;  // active candidates of the chunk: active[q0, end)
      for (int64_t q = q0; q < q1; ++q) {
        if (q + 4 * kPrefetchAhead < q1) __builtin_prefetch(&p.x[near[q + 4 * kPrefetchAhead]]);
        if (!walls.quiet(p.x[near[q]], q)) active[end++] = static_cast<uint32_t>(q);
      }
      for (int64_t k = q0; k < end; ++k) {
        if (k + kPrefetchAhead < end) {
          const uint32_t qa = active[k + kPrefetchAhead], ia = near[qa];
          const char* data = reinterpret_cast<const char*>(&pd[ia]);
          __builtin_prefetch(data);
          __builtin_prefetch(data + 64);
          const char* row = reinterpret_cast<const char*>(s.wall_history.of(qa));
          for (size_t b = 0; b < kWallSlots * sizeof(WallSlot); b += 64)
            __builtin_prefetch(row + b);
          __builtin_prefetch(&p.f[ia]);
          __builtin_prefetch(&p.t[ia]);
        }
        const uint32_t q = active[k];
        wall_forces_of(s, near[q], q, q, half);
      }
    });
  }

 private:
  // What the wall contacts need for their half-step velocity.
  struct WallHalfStep {
    bool on = false;                 // false at prime: the velocities are v(t) itself
    const WallSet* walls = nullptr;  // its prepared poses give each mesh's spin
    size_t n_planes = 0;             // wall index of the first mesh
    double h = 0;                    // dt / 2 (s)
  };

  // near_slot: i's index in mesh_candidates() or -1; row: its wall history row.
  void wall_forces_of(System& s, uint32_t i, int64_t near_slot, int64_t row,
                      const WallHalfStep& half) const {
    ParticleStore& p = s.particles;
    union HitBuffer {  // uninitialised: zeroing 8 hits per particle and step is measurable
      WallHit h[kMaxWallHits];
      HitBuffer() {}
    } buffer;
    WallHit* hits = buffer.h;
    // The particle from its packed copy: one or two cache lines instead of one per array.
    const PartnerData& pi = s.partner_data[i];
    const double ri = pi.radius;
    // The quiet candidates (WallSet::quiet) were left out by wall_forces.
    const int nh = s.walls.hits(pi.x, ri, pi.type, near_slot, hits, kMaxWallHits,
                                /*use_record=*/true);
    WallSlot* slots = s.wall_history.of(static_cast<size_t>(row));
    bool used[kWallSlots] = {false, false, false, false};
    int slot_of[kMaxWallHits];
    // Match hits to existing slots, free the unmatched, then give new contacts free slots.
    for (int h = 0; h < nh; ++h) {
      const int k = match_wall_slot(slots, hits[h].wall, hits[h].normal, used);
      slot_of[h] = (k >= 0 && slots[k].state != 0) ? k : -1;
      if (slot_of[h] >= 0) used[k] = true;
    }
    // The slot's model history (Rolling::history Vec3), zeroed with the slot.
    auto slot_history = [&](int k) { return s.wall_history.history_of(size_t(row), k); };
    auto clear_history = [&](int k) {
      if constexpr (Rolling::enabled) std::fill_n(slot_history(k), Rolling::history, Vec3{});
    };
    for (int k = 0; k < kWallSlots; ++k)
      if (!used[k] && slots[k].state) {
        slots[k] = WallSlot{};
        clear_history(k);
      }
    Vec3 f{}, tq{};
    const bool predicted = s.dashpot == law::DashpotVelocity::predicted;
    const double mi = pi.mass;
    // The dashpot cap (System::dashpot_cap): a wall has no mass to share, so only the particle's
    // split counts.
    law::DashpotCap dashpot_cap;
    if (dashpot_capped(s)) dashpot_cap = {double(pi.split_n), double(pi.split_t), s.dt};
    uint16_t n_touching = 0;
    for (int h = 0; h < nh; ++h) {
      const WallHit& hit = hits[h];
      const bool touching = hit.overlap > 0;
      if (slot_of[h] < 0) {
        if (!touching) continue;  // a bridge forms only at contact
        // A back-side contact with no history on that side: the particle did not come through
        // the wall from the front (it went over an open rim and is outside); pushing it back
        // "in" would fling it through the wall with a force of k (r + depth).
        if (hit.behind) continue;
        const int k = match_wall_slot(slots, hit.wall, hit.normal, used);
        if (k < 0) continue;  // more simultaneous wall contacts than slots: ignored
        used[k] = true;
        slot_of[h] = k;
      }
      WallSlot& sl = slots[slot_of[h]];
      sl.wall = hit.wall;
      sl.normal = UnitVec3f(hit.normal);
      if (!touching) {
        if constexpr (Cohesion::enabled) {
          if (bridge_alive(sl.state & kBridgeAlive, -hit.overlap, coh_.wall_rupture_gap(pi.type))) {
            f -= coh_.wall_force(pi.type, -hit.overlap) * hit.normal;
            sl.state = kBridgeAlive;
            sl.spring = {};
            clear_history(slot_of[h]);
            continue;
          }
        }
        sl = WallSlot{};
        clear_history(slot_of[h]);
        continue;
      }
      // Particle at t + dt/2 (its half-step velocities; at prime the kicks are 0 and this is the
      // predicted velocity too).
      const Vec3 vh = pi.v_half;
      Vec3 vc_half = vh - ri * cross(pi.w_half, hit.normal) - hit.wall_velocity;
      if (half.on && hit.wall >= half.n_planes) {
        // Wall at t + dt/2 too: hit.wall_velocity is that of the material under the contact point
        // c now; at mid-step the contact was at c - (dt/2) c' (c' = v_t, the centre's tangential
        // velocity), where a mesh spinning at W about a fixed axis moves at v_wall - (dt/2) W x c'.
        // Without this the pan's centripetal (dt/2) W^2 rho shows as slip: 1.5e-5 m/s 8 cm off
        // the axis at 39 rpm and t_c/50, 7 times the slip a body needs to co-rotate
        // (tests/core/test_mesh_walls.cpp).
        const Vec3 ct = vh - dot(vh, hit.normal) * hit.normal;
        vc_half += half.h * cross(half.walls->pose(hit.wall - half.n_planes).omega_world, ct);
      }
      // The normal dashpot's velocity: the half-step one, or the predicted v(t+dt) against the
      // wall's velocity under the contact point now.
      const Vec3 vc = predicted ? pi.v_predicted() - ri * cross(pi.w_predicted(), hit.normal) -
                                      hit.wall_velocity
                                : vc_half;
      const law::ContactForce c = Base::contact(
          s.contacts.wall(hit.material, pi.type), std::sqrt(mi), hit.normal, hit.overlap, vc,
          vc_half, s.dt, sl.spring, !(sl.state & kTouching), dashpot_cap);
      ++n_touching;
      f += c.force;
      tq -= ri * cross(hit.normal, c.ft);
      if constexpr (Rolling::enabled) {
        // The spin relative to the wall's material: a mesh turns at its pose's omega, a plane
        // does not turn.
        const Vec3 w_wall = hit.wall >= half.n_planes
                                ? half.walls->pose(hit.wall - half.n_planes).omega_world
                                : Vec3{};
        tq += law::rolling_torque(roll_.wall(pi.type), hit.normal, pi.w_half - w_wall, c.fn, s.dt,
                                  *slot_history(slot_of[h]));
      }
      sl.state = kTouching;
      if constexpr (Cohesion::enabled) {  // touching: bridge_alive holds (gap < 0)
        f -= coh_.wall_force(pi.type, -hit.overlap) * hit.normal;
        sl.state |= kBridgeAlive;
      }
    }
    p.f[i] += f;
    p.t[i] += tq;
    if (dashpot_capped(s)) s.own_touching[i] += n_touching;
  }

  // How far ahead the loop prefetches the scattered records of the candidates it computes.
  static constexpr uint32_t kPrefetchAhead = 6;  // wall-stage particles
  const Cohesion& coh_;
  const Rolling& roll_;
};

}  // namespace pellet
