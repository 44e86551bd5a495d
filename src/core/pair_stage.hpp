// The pair stage (core/stepper.hpp): every listed pair's forces through the contact model's laws
// (Base, Cohesion, Rolling), read from the packed partner records (System::partner_data). A pair
// adds its force and torque on its owner to the owner's p.f, p.t and writes those on its partner
// into the partner's share slot (System::partner_share, NeighborList::tpos), which the gather
// sums in a fixed order; it keeps the pair's history (spring, state, the laws' history) and,
// with the dashpot cap, the touching counts.
#pragma once
#include <cmath>
#include <cstdint>

#include "core/cohesion.hpp"
#include "core/contact_laws.hpp"
#include "core/force_stage.hpp"
#include "core/rolling_resistance.hpp"
#include "core/system.hpp"
#include "core/vec4.hpp"

namespace pellet {

template <class Cohesion, class Rolling, class Base>
class PairStage {
 public:
  PairStage(const Cohesion& cohesion, const Rolling& rolling) : coh_(cohesion), roll_(rolling) {}

  // Both sides from System::partner_data: the tangential terms use the half-step velocities,
  // the normal dashpot those of System::dashpot (equal at prime, where the kicks are zero).
  // The cap (System::dashpot_cap) goes with the half-step dashpot only; with the predicted one
  // the pairs are not capped.
  void run(System& s) const {
    const bool predicted = s.dashpot == law::DashpotVelocity::predicted;
    const bool cap = dashpot_capped(s);
    if (s.types_uniform) {
      if (predicted)
        run_with<true, true, false>(s);
      else
        cap ? run_with<true, false, true>(s) : run_with<true, false, false>(s);
    } else {
      if (predicted)
        run_with<false, true, false>(s);
      else
        cap ? run_with<false, false, true>(s) : run_with<false, false, false>(s);
    }
  }

 private:
  // kTypeTable: the lever arms and the reduced mass of a touching pair from
  // System::type_pairs (every particle of a type has its type's radius and mass), else computed
  // from the pair's own radii and masses; the same values either way. kPredicted: the normal
  // dashpot sees the predicted velocities (DashpotVelocity::predicted), else the half-step ones.
  // kCap: the dashpot cap and its touching counts; without it none of their code.
  template <bool kTypeTable, bool kPredicted, bool kCap>
  void run_with(System& s) const {
    // In chunks (System::work): the wet bed's particles do not carry equal work (its first
    // half holds 55 % of the touching pairs), and the threads do not run at equal speed.
    parallel_chunks(
        s, static_cast<int64_t>(s.particles.size()), [this, &s](int64_t begin, int64_t end) {
          // Everything the loop reads is a local of this body, not a capture: the uint8_t state
          // stores may alias any object (a char type), so values reached through the closure, the
          // System or the vectors would be loaded again after each of them.
          ParticleStore& p = s.particles;
          NeighborList& nl = s.pairs;
          const double dt = s.dt;
          const uint32_t* const start = nl.start.data();
          const uint32_t* const partner = nl.partner.data();
          uint8_t* const state = nl.state.data();
          Vec3* const springs = nl.spring.data();
          const uint32_t n_pairs = static_cast<uint32_t>(nl.num_pairs());
          // Each pair's contribution to its partner goes to the slot where the partner's gather
          // reads it contiguously (tpos): scattered writes here instead of scattered reads there.
          PartnerShare* const share = s.partner_share.data();
          const uint32_t* const tpos = nl.tpos.data();
          const PartnerData* const pd = s.partner_data.data();
          Vec3* const force = p.f.data();
          Vec3* const torque = p.t.data();
          const TypePairGeometry* const type_pairs = s.type_pairs.data();
          const size_t n_types = static_cast<size_t>(s.contacts.n_types());
          const law::PairMaterial* const materials = s.contacts.pair_materials();
          const Cohesion& coh = coh_;
          const Rolling& roll = roll_;
          // The dashpot cap (System::dashpot_cap): each touching pair counts for both particles,
          // its own side here and its partner's in the transposed flags, set where it begins and
          // cleared where it ends.
          constexpr bool cap = kCap;
          uint8_t* const partner_touching = s.partner_touching.data();
          uint16_t* const own_touching = s.own_touching.data();
          Vec3* const rolling = Rolling::enabled ? nl.history.data() : nullptr;  // M_k per pair
          for (int64_t ii = begin; ii < end; ++ii) {
            const uint32_t i = static_cast<uint32_t>(ii);
            const PartnerData& pi = pd[i];
            // V4: the Vec3 arithmetic one SIMD instruction per operation (core/vec4.hpp).
            const V4 xi = V4::of(pi.x), vhi = V4::of(pi.v_half), whi = V4::of(pi.w_half);
            const double ri = pi.radius, mi = pi.mass;
            const uint16_t ti = pi.type;
            const double split_ni = pi.split_n, split_ti = pi.split_t;
            uint16_t n_touching = 0;
            V4 fi, tqi;
            for (uint32_t k = start[i], e = start[i + 1]; k < e; ++k) {
              // The partners are scattered: ask for the one kPairPrefetchAhead pairs on now, so its
              // line arrives while this pair computes (the list is contiguous across particles).
              if (k + kPairPrefetchAhead < n_pairs) {
                const char* ahead =
                    reinterpret_cast<const char*>(&pd[partner[k + kPairPrefetchAhead]]);
                __builtin_prefetch(ahead);  // both lines of the 128-byte record
                __builtin_prefetch(ahead + 64);
              }
              const uint32_t j = partner[k];
              const PartnerData& pj = pd[j];
              const V4 d = xi - V4::of(pj.x);
              const double dist2 = norm2(d);
              const double rj = pj.radius, rs = ri + rj;
              uint8_t st = state[k];
              if (dist2 >= rs * rs) {
                if constexpr (cap)
                  if (st & kTouching) partner_touching[tpos[k]] = 0;
                if constexpr (Cohesion::enabled) {
                  if (st & kBridgeAlive) {
                    const double dist = std::sqrt(dist2);
                    const double gap = dist - rs;
                    if (!bridge_alive(true, gap, coh.pair_rupture_gap(ti, pj.type))) {
                      state[k] = 0;
                      springs[k] = {};
                      if constexpr (Rolling::enabled) rolling[k] = {};
                      share[tpos[k]] = {};
                      continue;
                    }
                    const V4 nrm = (1.0 / dist) * d;
                    const V4 f = -coh.pair_force(ti, pj.type, gap) * nrm;
                    fi += f;
                    share[tpos[k]] = {(-f).vec3(), {}};
                    state[k] = kBridgeAlive;
                    springs[k] = {};
                    if constexpr (Rolling::enabled) rolling[k] = {};
                    continue;
                  }
                }
                if (st) {
                  state[k] = 0;
                  springs[k] = {};
                  if constexpr (Rolling::enabled) rolling[k] = {};
                  share[tpos[k]] = {};
                }
                continue;
              }
              // A short chain of dependent operations per contact: 1/dist from 1/dist^2, which does
              // not wait for the square root, and nothing before the law waits for the normal.
              const double dist = std::sqrt(dist2);
              const double inv_dist2 = 1.0 / dist2;
              const V4 nrm = dist2 > 0 ? (dist * inv_dist2) * d : V4::of(Vec3{0, 0, 1});
              const double delta = rs - dist;
              // Lever arms to the contact point a_i = dist R_i / (R_i + R_j), a_i + a_j = dist (see
              // law::contact_velocity), times the normal: a_i n = (R_i / (R_i + R_j)) d.
              double bi, bj, sqrt_mstar;
              if constexpr (kTypeTable) {
                const TypePairGeometry& g = type_pairs[ti * n_types + pj.type];
                bi = g.b_a, bj = g.b_b, sqrt_mstar = g.sqrt_mstar;
              } else {
                const double inv_rs = 1.0 / rs, mj = pj.mass;
                bi = ri * inv_rs, bj = rj * inv_rs;
                sqrt_mstar = std::sqrt(mi * mj / (mi + mj));
              }
              // Half-step contact velocity, and the one the normal dashpot sees (the predicted
              // one or the same; equal at prime, where the kicks are 0).
              const V4 vhj = V4::of(pj.v_half), whj = V4::of(pj.w_half);
              const V4 vc_half = law::contact_velocity(vhi, whi, bi, vhj, whj, bj, d);
              V4 vc = vc_half;
              if constexpr (kPredicted)
                vc = law::contact_velocity(vhi + V4::of(pi.kick_v), whi + V4::of(pi.kick_w), bi,
                                           vhj + V4::of(pj.kick_v), whj + V4::of(pj.kick_w), bj, d);
              // The dashpots' cap (law::DashpotCap): both particles' splits.
              law::DashpotCap dashpot_cap;
              if constexpr (cap) {
                if (!(st & kTouching)) partner_touching[tpos[k]] = 1;
                ++n_touching;
                dashpot_cap = {split_ni + double(pj.split_n), split_ti + double(pj.split_t), dt};
              }
              V4 spring = V4::of(springs[k]);
              const law::ContactForceT<V4> c =
                  Base::contact(materials[ti * n_types + pj.type], sqrt_mstar, nrm, delta, vc,
                                vc_half, dt, spring, !(st & kTouching), dashpot_cap);
              springs[k] = spring.vec3();
              V4 f = c.force;
              st = kTouching;
              if constexpr (Cohesion::enabled) {  // touching: bridge_alive holds (gap < 0)
                f -= coh.pair_force(ti, pj.type, -delta) * nrm;
                st |= kBridgeAlive;
              }
              const V4 dxf = cross(d, c.ft);  // torques a_i n x ft = b_i d x ft
              fi += f;
              tqi -= bi * dxf;
              if constexpr (Rolling::enabled) {
                V4 mk = V4::of(rolling[k]);
                const V4 mr =
                    law::rolling_torque(roll.pair(ti, pj.type), nrm, whi - whj, c.fn, dt, mk);
                rolling[k] = mk.vec3();
                tqi += mr;
                share[tpos[k]] = {(-f).vec3(), (-bj * dxf - mr).vec3()};
              } else {
                share[tpos[k]] = {(-f).vec3(), (-bj * dxf).vec3()};
              }
              state[k] = st;
            }
            force[i] = fi.vec3();
            torque[i] = tqi.vec3();
            if constexpr (cap) own_touching[i] = n_touching;
          }
        });
  }

  // How far ahead the loop prefetches the scattered partner records (tuned on the 55k paper bed).
  static constexpr uint32_t kPairPrefetchAhead = 16;  // listed pairs
  const Cohesion& coh_;
  const Rolling& roll_;
};

}  // namespace pellet
