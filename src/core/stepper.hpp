// One time step as named stages (velocity Verlet, kick-drift-kick):
//   predict      v_half = v + dt/2 F/m, w_half = w + dt/2 T/I, x += dt v_half (into the
//                packed PartnerData the force stages read)
//   neighbors    rebuild the pair list / wall candidates when the skin is used up
//   pair_forces  the contact model's laws for every listed pair (core/pair_stage.hpp)
//   wall_forces  the same laws against planes and meshes (core/wall_stage.hpp)
//   correct      gather pair forces in a fixed order, add gravity, v = v_half + dt/2 F/m,
//                w = w_half + dt/2 T/I
// run() fuses each corrector with the next predictor (one pass over the particles, the same
// arithmetic); step() runs the stages one by one.
// Forces are evaluated at x(t+dt), each velocity-dependent term with the velocity it needs:
//  - normal dashpot: System::dashpot picks it (law::DashpotVelocity). half_step (the default):
//    v(t+dt/2), the velocity that moved the particles, as LAMMPS and LIGGGHTS; its packed-bed
//    limit is n (h^2 + 4 h z) < 4 (core/timestep.hpp), t_c/10.6 at e = 0.1 for n = 4.
//    predicted: v(t+dt/2) + dt/2 a(t), an estimate of v(t+dt) whose restitution error is
//    O(dt^2) instead of O(dt), but whose limit is n (h^2 + 8 h z) < 4 (t_c/19.2). Either way
//    the discrete scheme's restitution is below the law's at a coarse dt; scenes re-derive
//    the damping for it (core/discrete_restitution.hpp, contact.discrete_damping). The
//    contact's first step weights the dashpot by the part of the step the contact existed
//    (law::contact_onset), so where in a step a contact begins matters less (the spread over
//    onset phases is O(dt/t_c): -2 % to +5 % of e at t_c/10, -1.3 % to +1.9 % at t_c/14).
//    The spin of a sphere held by several sticking contacts has its own limit, set by the
//    explicit tangential dashpot (timestep.hpp, dt_packed_spin: t_c/13.1 at e = 0.1).
//  - System::dashpot_cap: each contact's dashpots are capped at its share of its particles'
//    masses (law::DashpotCap, from each particle's contacts touching at the last force
//    evaluation: System::touching, kept by the force stages and the gather), which keeps the
//    whole bed within a stability bound whatever the damping (timestep.hpp, stable_dt_capped:
//    t_c/4.1 for the packed-bed modes at e = 0.1). It binds only where a contact alone would be
//    near its limit: not in isolated collisions at t_c/10, nowhere at t_c/40 in the quick scene.
//  - tangential spring increment and tangential dashpot: the half-step velocity
//    v(t+dt/2) (PartnerData::v_half, w_half). The spring then follows the positions exactly
//    (xi += dt v(t+dt/2) is the contact point's displacement), and the sticking contact is the
//    central difference scheme, stable for w0 dt < 2 (sqrt(1 + z^2) - z) (timestep.hpp,
//    stable_dt_spring). That matters where a sphere's spin couples to n contacts (w0 and z grow
//    as sqrt(n)): with the predicted velocity, dense frictional beds at dt = t_c/20 went into a
//    spin/slip limit cycle from round-off. prime() has no half step: there both use v(t).
// Determinism: every particle's force is summed in one fixed order (own pairs, walls, then the
// pairs it is partner of, by pair index), so 1 and N threads give bit-identical results, and
// the threads may share out the particles in any way (System::work, core/chunk_queue.hpp).
#pragma once
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <new>

#include "core/cohesion.hpp"
#include "core/contact_laws.hpp"
#include "core/force_stage.hpp"
#include "core/pair_stage.hpp"
#include "core/reorder.hpp"
#include "core/rolling_resistance.hpp"
#include "core/system.hpp"
#include "core/wall_stage.hpp"

namespace pellet {

// The contact model, composed at compile time: Base, its normal and tangential laws
// (law::BaseLaws, core/contact_laws.hpp; model.md's spring-dashpot and Coulomb spring by
// default); Cohesion and Rolling, the laws beyond them (core/cohesion.hpp,
// core/rolling_resistance.hpp), whose empty NoCohesion and NoRolling compile to none of their
// code. Each law declares its history and its reach: the base laws and rolling act only while the
// surfaces touch; cohesion's reach (its rupture gaps) is set in the lists by
// scene/scene_model.hpp.
template <class Cohesion, class Rolling = NoRolling, class Base = law::SpringDashpotCoulomb>
class Stepper {
  static_assert(Base::reach == 0 && Rolling::reach == 0,
                "the force stages evaluate the base laws and rolling only where the surfaces "
                "touch: a law that reaches further composes as cohesion does");

 public:
  explicit Stepper(Cohesion cohesion = {}, Rolling rolling = {})
      : coh_(std::move(cohesion)), roll_(std::move(rolling)) {}
  const Cohesion& cohesion() const { return coh_; }

  // Advances the system by `steps` time steps: the same arithmetic as `steps` calls of step(),
  // bit for bit, but each step's corrector and the next step's predictor run as one pass over
  // the particles (gather_and_predict), which then reads the particle arrays once instead of
  // twice and leaves v, w, f and t to the last corrector: until run() returns they are stale.
  void run(System& s, uint64_t steps) {
    if (!s.primed) prime(s);
    ensure_touching(s);
    if (steps == 0) return;
    double t0 = omp_get_wtime();
    Moved moved = predict(s);
    s.times.predict += omp_get_wtime() - t0;
    for (uint64_t k = 0;; ++k) {
      s.time += s.dt;
      ++s.step;
      forces_of_step(s, moved);
      t0 = omp_get_wtime();
      if (k + 1 == steps) {
        gather(s, /*kick=*/true);
        s.times.correct += omp_get_wtime() - t0;
        return;
      }
      moved = gather_and_predict(s);
      s.times.correct += omp_get_wtime() - t0;
    }
  }

  // Computes forces at the current state (first call, or after the state was edited).
  void prime(System& s) {
    declare_history(s);
    rebuild(s, /*allow_reorder=*/false);
    if (dashpot_capped(s)) count_touching(s);
    pack_partners(s);
    forces(s, /*half_step=*/false);
    gather(s, /*kick=*/false);
    s.primed = true;
  }

  void step(System& s) {
    ensure_touching(s);
    double t0 = omp_get_wtime();
    const Moved moved = predict(s);
    s.time += s.dt;
    ++s.step;
    s.times.predict += omp_get_wtime() - t0;
    forces_of_step(s, moved);
    t0 = omp_get_wtime();
    gather(s, /*kick=*/true);
    s.times.correct += omp_get_wtime() - t0;
  }

 private:
  // Empty laws (NoCohesion, NoRolling) take no room: a dry stepper is one byte.
  [[no_unique_address]] Cohesion coh_;
  [[no_unique_address]] Rolling roll_;

  // The lists and the wall slots carry the history the laws declare (Rolling::history Vec3 per
  // contact); a system that held another width starts that history from zero.
  static void declare_history(System& s) {
    constexpr int width = Rolling::history;
    if (s.pairs.history_width() != width) s.pairs.set_history_width(width);
    WallHistory& h = s.wall_history;
    if (h.width != width || h.history.size() != h.slots.size() * size_t(width)) {
      h.width = width;
      h.history.assign(h.slots.size() * size_t(width), Vec3{});
    }
  }
  void forces(System& s, bool half_step) {
    pair_forces(s);
    wall_forces(s, half_step);
  }
  void pair_forces(System& s) const { PairStage<Cohesion, Rolling, Base>(coh_, roll_).run(s); }
  void wall_forces(System& s, bool half_step) const {
    WallStage<Cohesion, Rolling, Base>(coh_, roll_).run(s, half_step);
  }

  // Fills System::partner_data from the particle arrays with zero kicks (prime: the velocities
  // are v(t) itself); predict fills it in its own pass.
  static void pack_partners(System& s) {
    const ParticleStore& p = s.particles;
    const int64_t n = static_cast<int64_t>(p.size());
    s.partner_data.resize(p.size());
    PartnerData* pd = s.partner_data.data();
    const bool cap = dashpot_capped(s);
    const uint16_t* touching = s.touching.data();
#pragma omp parallel for schedule(static)
    for (int64_t i = 0; i < n; ++i) {
      const DashpotSplit sp = cap ? dashpot_split(p, i, touching[i]) : DashpotSplit{};
      pd[i] = pack_partner(p.x[i], p.radius[i], p.v[i], p.mass[i], p.w[i], p.type[i], {}, {}, sp.n,
                           sp.t);
    }
  }

  // With System::dashpot_cap: particle i's PartnerData::split_n and split_t from its contacts
  // touching at the last force evaluation (System::touching); zeros without the cap.
  struct DashpotSplit {
    float n = 0, t = 0;
  };
  [[gnu::always_inline]] static DashpotSplit dashpot_split(const ParticleStore& p, int64_t i,
                                                           uint16_t touching) {
    const double contacts = std::max<uint16_t>(touching, 1);
    const double r = p.radius[i];
    return {float(contacts * p.inv_mass[i]),
            float(contacts * (p.inv_mass[i] + r * r * p.inv_inertia[i]))};
  }

  // System::touching and partner_touching from the contact states (NeighborList::state, the wall
  // slots): what the force stages and the gather keep up from step to step, for a system whose
  // states came from elsewhere (prime, a checkpoint).
  static void count_touching(System& s) {
    const size_t n = s.particles.size();
    const NeighborList& nl = s.pairs;
    s.touching.assign(n, 0);
    resize_for_overwrite(s.own_touching, n);
    if (nl.start.size() == n + 1)
      for (size_t i = 0; i < n; ++i)
        for (uint32_t k = nl.start[i]; k < nl.start[i + 1]; ++k)
          if (nl.state[k] & kTouching) ++s.touching[i], ++s.touching[nl.partner[k]];
    for (size_t i = 0; i < n; ++i) {
      const int64_t row = wall_history_row(s, i);
      if (row < 0) continue;
      const WallSlot* sl = s.wall_history.of(static_cast<size_t>(row));
      for (int k = 0; k < kWallSlots; ++k)
        if (sl[k].state & kTouching) ++s.touching[i];
    }
    partner_touching_from_states(s);
  }
  static void partner_touching_from_states(System& s) {
    const NeighborList& nl = s.pairs;
    const int64_t pairs = static_cast<int64_t>(nl.num_pairs());
    resize_for_overwrite(s.partner_touching, nl.num_pairs());
    uint8_t* flag = s.partner_touching.data();
#pragma omp parallel for schedule(static)
    for (int64_t k = 0; k < pairs; ++k) flag[nl.tpos[k]] = nl.state[k] & kTouching;
  }
  // count_touching where the kept counts do not fit the system (a checkpoint was loaded).
  static void ensure_touching(System& s) {
    if (dashpot_capped(s) && (s.touching.size() != s.particles.size() ||
                              s.partner_touching.size() != s.pairs.num_pairs()))
      count_touching(s);
  }

  // Since the last pair-list build: the two largest of d_i - e_i summed (m; displacement less
  // extra skin, NeighborList::needs_rebuild_given); since the last wall-candidate build: the
  // largest squared displacement (m^2).
  struct Moved {
    double pairs = INFINITY, walls = INFINITY;
  };
  // The two largest of a set of squared displacements (m^2), for the pair list's rule.
  struct TopTwo {
    double first = 0, second = 0;
    void add(double v) {
      if (v > second) {
        second = std::min(v, first);
        first = std::max(v, first);
      }
    }
    void merge(const TopTwo& o) {
      add(o.first);
      add(o.second);
    }
  };

  // The stages between the predictor and the corrector: lists, pair forces, wall forces.
  void forces_of_step(System& s, const Moved& moved) {
    const double t1 = omp_get_wtime();
    neighbors(s, moved);
    const double t2 = omp_get_wtime();
    s.times.neighbors += t2 - t1;
    pair_forces(s);
    const double t3 = omp_get_wtime();
    s.times.pair_forces += t3 - t2;
    wall_forces(s, /*half_step=*/true);
    s.times.wall_forces += omp_get_wtime() - t3;
  }

  // v_half = v + dt/2 a; x += dt v_half; the force stages read v_half and the predicted
  // v(t+dt) = v_half + dt/2 a from PartnerData; p.v and p.w keep v(t) until the corrector.
  // The same pass measures how far the particles moved since the lists were built, so the
  // rebuild test costs no extra sweep over the positions.
  static Moved predict(System& s) {
    const ParticleStore& p = s.particles;
    const uint16_t* touching = s.touching.data();
    return predict_pass(s, [&](int64_t i, Vec3& v, Vec3& w, Vec3& f, Vec3& t, uint16_t& n) {
      v = p.v[i], w = p.w[i], f = p.f[i], t = p.t[i];
      if (dashpot_capped(s)) n = touching[i];
    });
  }

  // The predictor over every particle, from its v(t), w(t), F(t), T(t) and (with the dashpot
  // cap) its touching contacts as state_of(i, v, w, f, t, n) gives them (read from the arrays,
  // or just computed by the fused corrector).
  template <class StateOf>
  static Moved predict_pass(System& s, StateOf state_of) {
    ParticleStore& p = s.particles;
    const double h = 0.5 * s.dt, dt = s.dt;
    const int64_t n = static_cast<int64_t>(p.size());
    const std::vector<Vec3>& xp = s.pairs.positions_at_build();
    const std::vector<Vec3>& xw = s.walls.positions_at_build();
    const Vec3* xpair = xp.size() == p.size() ? xp.data() : nullptr;
    const Vec3* xwall = xw.size() == p.size() ? xw.data() : nullptr;
    // Extra skins (NeighborList::extra_skin): few particles have one; the others' d_i are
    // compared squared, and only the two largest take a square root.
    const std::vector<float>& es = s.pairs.extra_skin();
    const float* extra = xpair && es.size() == p.size() ? es.data() : nullptr;
    s.partner_data.resize(p.size());
    PartnerData* pd = s.partner_data.data();
    TopTwo dp;  // d_i^2 of the particles without extra skin (m^2)
    TopTwo de;  // d_i - e_i of those with (m; values <= 0 count as 0, which is conservative)
    double dw2 = 0;
    const bool cap = dashpot_capped(s);
#pragma omp declare reduction(top_two:TopTwo : omp_out.merge(omp_in))
    // Static blocks, not System::work: through the chunk queue this pass took 0.80-1.03 ms per
    // step instead of 0.61-0.69 (dry bed, dt = 1e-6, 2 threads), for a reason not found (the
    // maxima kept per chunk did not help). Its work per particle is even.
#pragma omp parallel for schedule(static) reduction(top_two : dp, de) reduction(max : dw2)
    for (int64_t i = 0; i < n; ++i) {
      Vec3 v, w, f, t;
      uint16_t contacts = 0;
      state_of(i, v, w, f, t, contacts);
      const Vec3 dv = (h * p.inv_mass[i]) * f;
      const Vec3 dw = (h * p.inv_inertia[i]) * t;
      const Vec3 v_half = v + dv;
      const Vec3 xi = p.x[i] + dt * v_half;
      p.x[i] = xi;
      const DashpotSplit sp = cap ? dashpot_split(p, i, contacts) : DashpotSplit{};
      pd[i] =
          pack_partner(xi, p.radius[i], v_half, p.mass[i], w + dw, p.type[i], dv, dw, sp.n, sp.t);
      if (xpair) {
        const double d2 = norm2(xi - xpair[i]);
        if (extra && extra[i] != 0)
          de.add(std::sqrt(d2) - double(extra[i]));
        else
          dp.add(d2);
      }
      if (xwall) dw2 = std::max(dw2, norm2(xi - xwall[i]));
    }
    Moved m;
    if (xpair) {
      TopTwo all;  // without extra skins: sqrt(dp.first) + sqrt(dp.second), as always
      all.add(std::sqrt(dp.first));
      all.add(std::sqrt(dp.second));
      all.merge(de);
      m.pairs = all.first + all.second;
    }
    if (xwall) m.walls = dw2;
    return m;
  }

  // wall_moved2: the largest squared displacement since the wall candidates were built (m^2),
  // or negative to measure it here.
  static void rebuild(System& s, bool allow_reorder, double wall_moved2 = -1) {
    ParticleStore& p = s.particles;
    std::vector<uint32_t> order;
    if (allow_reorder && s.reorder_every > 0 && s.pairs.builds() % s.reorder_every == 0) {
      order = space_filling_order(p.x, p.radius);
      p.permute(order);
      permute_vectors(order, s.partner_data);  // with this step's kicks
      // Per-candidate wall history stays put: the permuted near slots still name its rows.
      if (wall_history_per_particle(s.walls)) permute_wall_history(s.wall_history, order);
      s.walls.permute(order);
    }
    // The shares are dead until zeroed below: the build's scratch uses their memory.
    s.pairs.build(p, order,
                  {s.partner_share.data(), s.partner_share.capacity() * sizeof(PartnerShare)},
                  extra_skins(s, /*in_step=*/allow_reorder));
    zero_partner_share(s);
    if (dashpot_capped(s)) partner_touching_from_states(s);
    if (wall_history_per_particle(s.walls) && s.wall_history.slots.size() != p.size() * kWallSlots)
      s.wall_history.resize(p.size());
    // The wall candidates have their own (larger) skin; a reordering invalidates them.
    const bool walls_stale = wall_moved2 < 0 ? s.walls.needs_rebuild(p, s.time)
                                             : s.walls.needs_rebuild_given(wall_moved2, s.time);
    if (!order.empty() || walls_stale) rebuild_walls(s);
    prepare_type_pairs(s);
  }

  // The pair list's extra skins for the particles' speeds (speed_extra_skin, up to one skin
  // each: a particle up to 3 v_q lasts as long as one at v_q). in_step: the half-step velocities
  // of this step's predictor (System::partner_data, permuted with the particles); else (prime)
  // v itself.
  static std::vector<float> extra_skins(const System& s, bool in_step) {
    if (!(s.skin_speed_quantile > 0)) return {};
    const ParticleStore& p = s.particles;
    const int64_t n = static_cast<int64_t>(p.size());
    if (in_step && s.partner_data.size() != p.size()) return {};
    std::vector<float> speed(p.size());
    const PartnerData* pd = s.partner_data.data();
#pragma omp parallel for schedule(static)
    for (int64_t i = 0; i < n; ++i)
      speed[i] = static_cast<float>(std::sqrt(norm2(in_step ? pd[i].v_half : p.v[i])));
    return speed_extra_skin(speed, s.pairs.skin(), s.skin_speed_quantile, s.pairs.skin());
  }

  // System::type_pairs from the particles in the run (parked ones, massless, left out), and
  // whether every one has its type's radius and mass (types_uniform).
  static void prepare_type_pairs(System& s) {
    const ParticleStore& p = s.particles;
    const size_t nt = static_cast<size_t>(s.contacts.n_types());
    const double nan = std::numeric_limits<double>::quiet_NaN();
    // Per type the radius and mass its particles share: 0 while none is seen, NaN if they differ.
    std::vector<double> type_radius(nt, 0.0), type_mass(nt, 0.0);
    bool uniform = nt > 0;
    for (size_t i = 0; i < p.size(); ++i) {
      if (p.parked(i)) continue;
      const size_t t = p.type[i];
      if (t >= nt) {
        uniform = false;
        continue;
      }
      if (type_mass[t] == 0) {
        type_radius[t] = p.radius[i];
        type_mass[t] = p.mass[i];
      } else if (!(p.radius[i] == type_radius[t] && p.mass[i] == type_mass[t])) {
        type_radius[t] = type_mass[t] = nan;
        uniform = false;
      }
    }
    s.type_pairs.assign(nt * nt, TypePairGeometry{});
    for (size_t a = 0; a < nt; ++a)
      for (size_t b = 0; b < nt; ++b) {
        // The pair loop's own expressions, in its order (bit-identical values).
        const double ri = type_radius[a], rj = type_radius[b];
        const double mi = type_mass[a], mj = type_mass[b];
        const double inv_rs = 1.0 / (ri + rj);
        s.type_pairs[a * nt + b] = {ri * inv_rs, rj * inv_rs, std::sqrt(mi * mj / (mi + mj))};
      }
    s.types_uniform = uniform;
  }

  // Slots in the transposed order (NeighborList::tpos); a pair writes its slot while it
  // interacts and zeroes it when it stops, so a fresh list starts from zero. Zeroed in place,
  // with room for 1/8 more pairs like the list's own arrays: reallocated at each build that
  // listed a few more pairs, the 14 MB of the 55k bed at dt = 1e-5 cost their first-touch page
  // faults again each time.
  static void zero_partner_share(System& s) {
    const size_t n = s.pairs.num_pairs();
    resize_for_overwrite(s.partner_share, n);
    PartnerShare* d = s.partner_share.data();
    const int64_t count = static_cast<int64_t>(n);
#pragma omp parallel for schedule(static)
    // Placement new: the list build used this memory for its scratch (ListBuildScratch).
    for (int64_t k = 0; k < count; ++k) ::new (static_cast<void*>(d + k)) PartnerShare{};
  }

  static void rebuild_walls(System& s) {
    if (s.walls.meshes.empty()) return;
    if (wall_history_per_particle(s.walls)) {
      s.walls.build_candidates(s.particles, s.time);
      return;
    }
    // One history row per candidate: carry each particle's row over from its previous one
    // (the near slots before the build); particles that left the walls' reach lose it. Only
    // the rows that hold history are kept meanwhile, packed: a copy of every row was the
    // largest transient of a step (58 B per particle in the settled dry bed, where a third of
    // the particles are candidates and a tenth touch the pan).
    // (Scratch allocated here, not kept: a wall rebuild comes every 10^2 steps or so.)
    WallHistory& h = s.wall_history;
    const size_t n = s.particles.size();
    const size_t old_rows = h.slots.size() / kWallSlots;
    std::vector<int32_t> carried_row(n, -1);  // per particle: its row in `carried`, or -1
    int32_t n_carried = 0;
    for (size_t i = 0; i < n; ++i) {
      const int64_t o = s.walls.near_slot(i);
      if (o < 0 || static_cast<size_t>(o) >= old_rows) continue;
      const WallSlot* row = h.of(static_cast<size_t>(o));
      if (!std::all_of(row, row + kWallSlots, is_empty_slot)) carried_row[i] = n_carried++;
    }
    std::vector<WallSlot> carried(size_t(n_carried) * kWallSlots);
    const size_t hw = size_t(kWallSlots) * size_t(h.width);  // model history per row
    std::vector<Vec3> carried_history(size_t(n_carried) * hw);
    for (size_t i = 0; i < n; ++i)
      if (carried_row[i] >= 0) {
        const size_t from = static_cast<size_t>(s.walls.near_slot(i));
        std::copy_n(h.of(from), kWallSlots, carried.data() + size_t(carried_row[i]) * kWallSlots);
        if (hw)
          std::copy_n(h.history_of(from, 0), hw,
                      carried_history.data() + size_t(carried_row[i]) * hw);
      }
    std::vector<WallSlot>().swap(h.slots);
    std::vector<Vec3>().swap(h.history);
    s.walls.build_candidates(s.particles, s.time);
    const std::vector<uint32_t>& near = s.walls.mesh_candidates();
    h.resize(near.size());
    const int64_t rows = static_cast<int64_t>(near.size());
#pragma omp parallel for schedule(static)
    for (int64_t q = 0; q < rows; ++q) {
      const int32_t c = carried_row[near[q]];
      WallSlot* to = h.of(static_cast<size_t>(q));
      if (c >= 0)
        std::copy_n(carried.data() + size_t(c) * kWallSlots, kWallSlots, to);
      else
        std::fill_n(to, kWallSlots, WallSlot{});
      if (hw) {
        Vec3* hto = h.history_of(static_cast<size_t>(q), 0);
        if (c >= 0)
          std::copy_n(carried_history.data() + size_t(c) * hw, hw, hto);
        else
          std::fill_n(hto, hw, Vec3{});
      }
    }
  }

  static void neighbors(System& s, const Moved& moved) {
    if (s.pairs.needs_rebuild_given(moved.pairs))
      rebuild(s, /*allow_reorder=*/true, moved.walls);
    else if (s.walls.needs_rebuild_given(moved.walls, s.time))
      rebuild_walls(s);
  }

  // Particle i's total force and torque after the force stages: its own pairs and walls (p.f,
  // p.t), then the pairs it is partner of, in pair order, then gravity. Pairs out of contact
  // hold zero: adding it leaves the sum bit for bit as if skipped. With the dashpot cap also its
  // contacts touching (own pairs and walls, then the pairs it is partner of), else 0.
  [[gnu::always_inline]] static void total_force(const System& s, int64_t i, Vec3& f, Vec3& t,
                                                 uint16_t& touching) {
    const ParticleStore& p = s.particles;
    const NeighborList& nl = s.pairs;
    const PartnerShare* share = s.partner_share.data();
    f = p.f[i], t = p.t[i];
    const uint32_t q0 = nl.tstart[i], q1 = nl.tstart[i + 1];
    for (uint32_t q = q0; q < q1; ++q) {
      f += share[q].force;
      t += share[q].torque;
    }
    f += p.mass[i] * s.gravity;
    touching = 0;
    if (dashpot_capped(s)) {
      const uint8_t* flag = s.partner_touching.data();
      uint32_t n = s.own_touching[i];
      for (uint32_t q = q0; q < q1; ++q) n += flag[q];
      touching = static_cast<uint16_t>(std::min<uint32_t>(n, UINT16_MAX));
    }
  }

  // gather(s, kick = true) and then predict(s), fused: per particle the same operations in the
  // same order, so the result is bit-identical to the two passes. v, w, f and t are not
  // written (the next stages read PartnerData; run() ends with a plain gather).
  static Moved gather_and_predict(System& s) {
    const ParticleStore& p = s.particles;
    const PartnerData* pd = s.partner_data.data();
    const double h = 0.5 * s.dt;
    return predict_pass(s, [&](int64_t i, Vec3& v, Vec3& w, Vec3& f, Vec3& t, uint16_t& n) {
      total_force(s, i, f, t, n);
      v = pd[i].v_half + (h * p.inv_mass[i]) * f;  // v(t), w(t): the corrector's
      w = pd[i].w_half + (h * p.inv_inertia[i]) * t;
    });
  }

  static void gather(System& s, bool kick) {
    ParticleStore& p = s.particles;
    const double h = 0.5 * s.dt;
    const int64_t n = static_cast<int64_t>(p.size());
    const PartnerData* pd = s.partner_data.data();
    uint16_t* touching = dashpot_capped(s) ? s.touching.data() : nullptr;
#pragma omp parallel for schedule(static)
    for (int64_t i = 0; i < n; ++i) {
      Vec3 f, t;
      uint16_t contacts;
      total_force(s, i, f, t, contacts);
      p.f[i] = f;
      p.t[i] = t;
      if (touching) touching[i] = contacts;
      if (kick) {  // v(t+dt) = v_half + dt/2 a(t+dt)
        p.v[i] = pd[i].v_half + (h * p.inv_mass[i]) * f;
        p.w[i] = pd[i].w_half + (h * p.inv_inertia[i]) * t;
      }
    }
  }
};

}  // namespace pellet
