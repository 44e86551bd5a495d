// Engine-level tests of the liquid bridges (model.md section 3) as the force stage composes them
// (BridgeCohesion in Stepper): bridges form at first touch, pull with the closure's force,
// break beyond the rupture gap and re-form only at the next touch, for particle pairs and on a
// mesh wall; a dry scene runs no bridge code; wet versus dry in the rotating tilted pan.
//
// Common scene: spheres of 2600 kg/m^3, k_n = 1000 N/m, k_t = 2/7 k_n, water (gamma = 0.0725
// N/m, theta = 0, toroidal closure, zero-suction rupture), water content w = 0.08, f_b = 0.05.
// Then V* = V_b / r_eff^3 does not depend on size: pairs of equal spheres
// V* = 2 f_b w (rho_s / rho_l) (4 pi / 3) = 0.0871, sphere-wall V* = 0.0871 / 16 = 0.00545.
//
// Expected values come from the direct closure solve (liquid::bridge_force_direct,
// liquid::rupture_gap), independent of the engine's force table. The table's stated error
// bound is 1e-3 of the contact force (liquid/README.md; measured <= 1.2e-4), its rupture-gap
// error <= 1.1e-4 relative: those are the tolerances where the table stands between the engine
// and the closure.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <type_traits>
#include <vector>

#include "core/bridge_cohesion.hpp"
#include "core/cohesion.hpp"
#include "geometry/mesh_generators.hpp"
#include "geometry/wall_mesh.hpp"
#include "helpers.hpp"
#include "liquid/bridge.hpp"

namespace pellet {
namespace {

constexpr double kPi = law::kPi;
constexpr double kK = 1000;  // N/m
constexpr double kDensity = 2600;
constexpr double kWater = 0.08;                // water content (kg/kg)
constexpr double kTableError = 1e-3;           // stated force-table error, of the contact force
constexpr double kTableRuptureError = 1.1e-4;  // stated table rupture-gap error (relative)

double sphere_mass(double r) { return kDensity * 4.0 / 3.0 * kPi * r * r * r; }
double liquid_of(double r, double w) { return liquid::particle_liquid_volume(w, sphere_mass(r)); }

// One size class per radius, water content w, the same closure for pairs and the wall.
BridgeSetup bridge_setup_for(const std::vector<double>& radii, double w,
                             liquid::BridgeParams params = {}) {
  BridgeSetup b;
  b.particle_params = b.wall_params = params;
  b.type_radius = radii;
  for (double r : radii) b.type_liquid.push_back(liquid_of(r, w));
  return b;
}

// A system of n_types size classes, one wall material, no gravity; the neighbour search and the
// wall candidates reach the bridges' rupture gaps (as scene/run.cpp wires a wet scene).
System make_wet_system(const BridgeCohesion& coh, double e, double mu, double dt, double skin) {
  System s;
  s.contacts = ContactTable(coh.n_types(), 1, law::make_material(kK, 2.0 / 7.0 * kK, e, mu));
  s.gravity = {0, 0, 0};
  s.dt = dt;
  s.pairs.configure(skin, coh.pair_reach_table(), coh.n_types());
  s.walls.configure(skin, coh.wall_reach_table());
  return s;
}

// Contact duration of a pair of reduced mass mstar (k = kK, restitution e).
double contact_time(double mstar, double e) {
  return law::contact_duration(kK, mstar, law::damping_factor(e) * std::sqrt(mstar * kK));
}

// Runs the few-particle tests on one thread: their steps are microseconds, where waking a second
// thread would cost more than the step on the shared cores. Results do not depend on it.
class OneThread {
 public:
  OneThread() : saved_(omp_get_max_threads()) { omp_set_num_threads(1); }
  ~OneThread() { omp_set_num_threads(saved_); }

 private:
  int saved_;
};

// ---------------------------------------------------------------------------------------------
// 1. Two wet spheres brought into touch in zero gravity bind, and settle at the static overlap
// k delta = F_bridge(contact).
//
// They approach from a gap of 0.5 S_c (below the rupture gap, but no bridge exists yet) at
// 0.01 m/s relative: until they touch nothing acts on them. At touch the bridge forms and with
// e = 0.1 the rebound (~1 mm/s) is far too weak to stretch the bridge to rupture (bridge work
// ~F_c S_c / 3 ~ 4e-8 J vs 1/2 m* v^2 ~ 3e-12 J; in fact they never part). The oscillation about
// the equilibrium is damped while touching (rate zeta w0 ~ 8000 / s for 1 mm spheres); after 0.05 s
// it is gone to round-off. At rest the spring balances the bridge's contact force: k delta =
// F_table(contact), and F_table(contact) = F_direct(contact) within the table error.

struct BindCase {
  double ra, rb;
};

class PairBridgeBinds : public ::testing::TestWithParam<BindCase> {};

TEST_P(PairBridgeBinds, SettlesAtStaticOverlapOfBridgeContactForce) {
  const OneThread one;
  const auto [ra, rb] = GetParam();
  const BridgeSetup setup = bridge_setup_for({ra, rb}, kWater);
  const BridgeCohesion coh(setup);
  const double reff = liquid::r_eff_pair(ra, rb);
  const double vb = liquid::bridge_volume_pair(setup.type_liquid[0], setup.type_liquid[1]);
  const double f_contact = liquid::bridge_force_direct(reff, vb, 0, setup.particle_params);
  const double s_c = liquid::rupture_gap(reff, vb, setup.particle_params);
  const double delta_eq = f_contact / kK;
  const double e = 0.1;
  const double ma = sphere_mass(ra), mb = sphere_mass(rb), mstar = ma * mb / (ma + mb);
  System s = make_wet_system(coh, e, 0.5, contact_time(mstar, e) / 50, 0.2 * std::min(ra, rb));
  const double v0 = 0.01, g0 = 0.5 * s_c;
  // Centre of mass at rest at the origin.
  const double xa = -(ra + rb + g0) * mb / (ma + mb), xb = xa + ra + rb + g0;
  s.particles.add({xa, 0, 0}, ra, kDensity, 0, {v0 * mb / (ma + mb), 0, 0});
  s.particles.add({xb, 0, 0}, rb, kDensity, 1, {-v0 * ma / (ma + mb), 0, 0});
  const Vec3 va0 = s.particles.v[0];
  auto gap = [&] { return norm(s.particles.x[1] - s.particles.x[0]) - ra - rb; };
  Stepper<BridgeCohesion> st(coh);
  st.prime(s);
  bool touched = false;
  int force_before_touch = 0;
  double max_gap_after = -1, max_dev_late = 0;
  const double t_end = 0.05;
  while (s.time < t_end) {
    st.step(s);
    const double g = gap();
    if (g < 0) touched = true;
    if (!touched && (norm(s.particles.f[0]) != 0 || s.particles.v[0] != va0)) ++force_before_touch;
    if (touched) max_gap_after = std::max(max_gap_after, g);
    if (s.time > 0.8 * t_end) max_dev_late = std::max(max_dev_late, std::fabs(-g - delta_eq));
  }
  const double delta = -gap();
  const int64_t k = s.pairs.find(0, 1) >= 0 ? s.pairs.find(0, 1) : s.pairs.find(1, 0);
  ASSERT_GE(k, 0);
  std::printf(
      "[ wet  ] ra %.4g rb %.4g: F_c %.6e N, S_c %.4e m; max gap after touch %.3e m; "
      "overlap %.6e m vs F_c/k %.6e m (rel %.2e); engine table error %.2e\n",
      ra, rb, f_contact, s_c, max_gap_after, delta, delta_eq, delta / delta_eq - 1,
      coh.table_error());
  EXPECT_EQ(force_before_touch, 0) << "a bridge acted before the first touch";
  EXPECT_TRUE(touched);
  EXPECT_LT(max_gap_after, s_c) << "the bridge should never have been stretched to rupture";
  EXPECT_TRUE(s.pairs.state[k] & kBridgeAlive);
  // Equilibrium: exactly the engine's own (table) contact force...
  const double f_engine = coh.pair_force(s.particles.type[0], s.particles.type[1], -delta);
  EXPECT_NEAR(kK * delta, f_engine, 1e-9 * f_engine);
  // ...and the closure's within the table's error.
  EXPECT_NEAR(delta, delta_eq, kTableError * delta_eq);
  // The oscillation has decayed: the last 20 % of the run stays at the equilibrium.
  EXPECT_LE(max_dev_late, 1e-6 * delta_eq);
  EXPECT_LE(norm(s.particles.v[0]) + norm(s.particles.v[1]), 1e-9);
  // Momentum is conserved (equal and opposite bridge forces).
  const Vec3 p = ma * s.particles.v[0] + mb * s.particles.v[1];
  EXPECT_LE(norm(p), 1e-12 * ma * v0);
}

INSTANTIATE_TEST_SUITE_P(Radii, PairBridgeBinds,
                         ::testing::Values(BindCase{0.001, 0.001}, BindCase{0.001, 0.002}),
                         [](const auto& info) {
                           return info.param.ra == info.param.rb ? "Equal" : "OneToTwo";
                         });

// ---------------------------------------------------------------------------------------------
// 2. Hysteresis. Both spheres' motion is prescribed (inv_mass = 0: the integrator leaves v
// unchanged, the force stage still sees the real masses), so the force on sphere 1 can be read
// at every gap. Sphere 0 rests at the origin; sphere 1 (same size) moves along +-x at u:
//  a. approach from 0.5 S_c: no force at any gap > 0 (no bridge before the first touch);
//  b. touch, press in to 2 um, pull out: while touching F = max(k delta - eta v_n, 0) - F_c;
//  c. pull apart to 1.5 S_c: F = -F_closure(gap) while gap <= S_c, 0 beyond, bridge bit gone;
//  d. approach again from 1.5 S_c: no force at any gap > 0, also below S_c;
//  e. touch again and pull out to 0.5 S_c: the bridge is back (F = -F_closure(gap)).

class PairBridgeHysteresis : public ::testing::TestWithParam<double> {};

TEST_P(PairBridgeHysteresis, FormsAtTouchFollowsClosureBreaksAtRuptureGap) {
  const OneThread one;
  const double r = 0.001, theta = GetParam() * kPi / 180;
  liquid::BridgeParams params;
  params.theta = theta;
  const BridgeSetup setup = bridge_setup_for({r}, kWater, params);
  const BridgeCohesion coh(setup);
  const double reff = liquid::r_eff_pair(r, r);
  const double vb = liquid::bridge_volume_pair(setup.type_liquid[0], setup.type_liquid[0]);
  const double f_c = liquid::bridge_force_direct(reff, vb, 0, params);
  const double s_c = liquid::rupture_gap(reff, vb, params);
  const double s_c_engine = coh.pair_reach_table()[0];
  EXPECT_NEAR(s_c_engine, s_c, kTableRuptureError * s_c);
  const double e = 0.1, m = sphere_mass(r), mstar = m / 2;
  const double eta = law::damping_factor(e) * std::sqrt(mstar * kK);
  const double u = 0.02, dt = 1e-5;  // 2e-7 m per step, ~1700 samples over S_c
  System s = make_wet_system(coh, e, 0.5, dt, 0.2 * r);
  s.particles.add({0, 0, 0}, r, kDensity, 0);
  s.particles.add({2 * r + 0.5 * s_c, 0, 0}, r, kDensity, 0, {-u, 0, 0});
  for (size_t i = 0; i < 2; ++i) s.particles.inv_mass[i] = s.particles.inv_inertia[i] = 0;
  Stepper<BridgeCohesion> st(coh);
  st.prime(s);
  auto gap = [&] { return s.particles.x[1].x - 2 * r; };
  auto bridge_bit = [&] {
    const int64_t k = s.pairs.find(0, 1);
    return k >= 0 && (s.pairs.state[k] & kBridgeAlive);
  };
  struct Phase {
    int samples = 0, wrong = 0;
    double max_err = 0, f_min = INFINITY, f_max = -INFINITY;
    void add(double f, double expected, double tol) {
      ++samples;
      const double err = std::fabs(f - expected);
      max_err = std::max(max_err, err);
      if (err > tol) ++wrong;
      f_min = std::min(f_min, f);
      f_max = std::max(f_max, f);
    }
  };
  Phase approach1, touch1, stretch, broken, approach2, touch2, stretch2;
  const double tol = kTableError * f_c;
  const double delta_max = 2e-6;
  int alive_beyond_sc = 0, dead_within = 0;
  // Moves sphere 1 at velocity vx until stop(gap) holds, checking each step with check(gap, f).
  auto move = [&](double vx, auto&& stop, auto&& check) {
    s.particles.v[1] = {vx, 0, 0};
    for (int it = 0; it < 100000; ++it) {
      st.step(s);
      const double g = gap();
      check(g, s.particles.f[1].x);
      if (stop(g)) return;
    }
    FAIL() << "phase did not end";
  };
  auto contact_expected = [&](double g, double vx) {
    return std::max(-kK * g - eta * vx, 0.0) - f_c;
  };
  // a. Approach without a bridge.
  move(
      -u, [&](double g) { return g < 0; },
      [&](double g, double f) {
        if (g > 0) approach1.add(f, 0, 0);
      });
  // b. Press in to delta_max, then pull out until the surfaces part.
  move(
      -u, [&](double g) { return g <= -delta_max; },
      [&](double g, double f) {
        if (g < 0) touch1.add(f, contact_expected(g, -u), tol);
      });
  move(
      u, [&](double g) { return g > 0; },
      [&](double g, double f) {
        if (g < 0) touch1.add(f, contact_expected(g, u), tol);
      });
  // c. Stretch to 1.5 S_c.
  double f_last_alive = 0, g_last_alive = 0;
  move(
      u, [&](double g) { return g > 1.5 * s_c; },
      [&](double g, double f) {
        if (g <= s_c_engine) {
          stretch.add(f, -liquid::bridge_force_direct(reff, vb, g, params), tol);
          f_last_alive = f;
          g_last_alive = g;
          if (!bridge_bit()) ++dead_within;
        } else {
          broken.add(f, 0, 0);
          if (bridge_bit()) ++alive_beyond_sc;
        }
      });
  // d. Approach again: no bridge until touch.
  move(
      -u, [&](double g) { return g < 0; },
      [&](double g, double f) {
        if (g > 0) approach2.add(f, 0, 0);
      });
  // e. Touched: the bridge forms again. Press in, then pull apart to 0.5 S_c.
  move(
      -u, [&](double g) { return g <= -delta_max; },
      [&](double g, double f) {
        if (g < 0) touch2.add(f, contact_expected(g, -u), tol);
      });
  move(
      u, [&](double g) { return g > 0.5 * s_c; },
      [&](double g, double f) {
        if (g < 0)
          touch2.add(f, contact_expected(g, u), tol);
        else
          stretch2.add(f, -liquid::bridge_force_direct(reff, vb, g, params), tol);
      });
  std::printf(
      "[ wet  ] theta %.0f deg: F_c %.5e N, S_c %.5e m (engine %.5e); samples "
      "approach %d, touch %d, stretch %d (max err %.2e F_c), broken %d, approach2 %d, "
      "stretch2 %d (max err %.2e F_c); last force before rupture %.4e N at %.5f S_c\n",
      GetParam(), f_c, s_c, s_c_engine, approach1.samples, touch1.samples, stretch.samples,
      stretch.max_err / f_c, broken.samples, approach2.samples, stretch2.samples,
      stretch2.max_err / f_c, f_last_alive, g_last_alive / s_c);
  // No force before the first touch, at any gap in (0, 0.5 S_c].
  EXPECT_GT(approach1.samples, 500);
  EXPECT_EQ(approach1.wrong, 0) << "largest |F| " << approach1.max_err << " N";
  // Contact: spring-dashpot plus the bridge's contact force.
  EXPECT_GT(touch1.samples, 10);
  EXPECT_EQ(touch1.wrong, 0) << "max err " << touch1.max_err / f_c << " F_c";
  // Stretched: the closure's curve, from F_c (attractive) down to its value at S_c.
  EXPECT_GT(stretch.samples, 1000);
  EXPECT_EQ(stretch.wrong, 0) << "max err " << stretch.max_err / f_c << " F_c";
  EXPECT_LT(stretch.f_min, -0.99 * f_c);  // the first sample, 2e-7 m (5e-4 S_c) from contact
  EXPECT_EQ(dead_within, 0);
  // Beyond the rupture gap: nothing, and the bridge bit is cleared.
  EXPECT_GT(broken.samples, 500);
  EXPECT_EQ(broken.wrong, 0);
  EXPECT_EQ(alive_beyond_sc, 0);
  // Approaching again from 1.5 S_c: still nothing, also for gaps below S_c.
  EXPECT_GT(approach2.samples, 1500);
  EXPECT_EQ(approach2.wrong, 0) << "largest |F| " << approach2.max_err << " N";
  // Touched again: the bridge re-formed and pulls as before.
  EXPECT_GT(touch2.samples, 10);
  EXPECT_EQ(touch2.wrong, 0);
  EXPECT_GT(stretch2.samples, 500);
  EXPECT_EQ(stretch2.wrong, 0) << "max err " << stretch2.max_err / f_c << " F_c";
  EXPECT_LT(stretch2.f_max, -0.2 * f_c);  // up to 0.5 S_c the bridge pulls with >= 20 % F_c
  EXPECT_TRUE(bridge_bit());
}

// At this V* (0.087) the toroidal force still pulls at S_c (~0.10 F_c at theta = 0, ~0.37 F_c at
// 30 deg) and jumps to zero there; the 30 deg case also checks a contact angle's table.
INSTANTIATE_TEST_SUITE_P(ContactAngle, PairBridgeHysteresis, ::testing::Values(0.0, 30.0),
                         [](const auto& info) {
                           return "Theta" + std::to_string(static_cast<int>(info.param));
                         });

// ---------------------------------------------------------------------------------------------
// 3. A wet sphere on a mesh plate is held by its wall bridge: it needs a pull above
// F_wall(contact) to come off.
//
// The pull is gravity pointing up (+z, away from the plate) with a chosen magnitude a, so the
// external force is m a; with a real weight on top the pull would have to exceed
// F_wall + m g. The sphere (R = 2 mm, m = 8.71e-5 kg) starts at rest at its zero-gravity
// equilibrium overlap F_wall / k on the plate (the bridge forms at that first touch); a is raised
// smoothly, a(t) = a_end (1 - cos(pi t / T)) / 2 over T = 0.2 s (~170 wall contact times, so the
// contact follows quasi-statically: the dashpot's lag eta/k = 3.5e-4 s costs < 6e-4 F_wall), then
// held for 0.1 s.
//  - m a_end = 0.99 F_wall: stays touching throughout; final overlap (F_wall - m a_end) / k.
//  - m a_end = 1.01 F_wall: lifts off when m a(t) reaches F_wall (within the table error 1e-3
//    plus the lag, 2e-3 in all), then the bridge (weaker with the gap) lets go: beyond the
//    rupture gap the wall slot is free and the sphere flies off.
// Two positions: inside a triangle, and on a plate vertex shared by 6 triangles (one contact and
// one bridge there, not six).

struct WallPull {
  double factor;  // m a_end / F_wall
  double x, y;    // position on the plate
};

class WallBridgePull : public ::testing::TestWithParam<WallPull> {};

TEST_P(WallBridgePull, HoldsBelowContactForceLetsGoAbove) {
  const OneThread one;
  const WallPull c = GetParam();
  const double r = 0.002, m = sphere_mass(r), e = 0.1;
  const BridgeSetup setup = bridge_setup_for({r}, kWater);
  const BridgeCohesion coh(setup);
  const double reff = liquid::r_eff_wall(r);
  const double vb = liquid::bridge_volume_wall(setup.type_liquid[0]);
  const double f_w = liquid::bridge_force_direct(reff, vb, 0, setup.wall_params);
  const double s_w = liquid::rupture_gap(reff, vb, setup.wall_params);
  System s = make_wet_system(coh, e, 0.5, contact_time(m, e) / 50, 0.2 * r);
  MeshWall plate;
  plate.mesh = std::make_shared<const WallMesh>(make_plate(0.05, 4));  // 1.25 cm cells
  s.walls.meshes.push_back(plate);
  s.particles.add({c.x, c.y, r - f_w / kK}, r, kDensity, 0);
  Stepper<BridgeCohesion> st(coh);
  const double a_end = c.factor * f_w / m, ramp = 0.2, t_end = 0.3;
  auto accel = [&](double t) {
    return t >= ramp ? a_end : a_end * 0.5 * (1 - std::cos(kPi * t / ramp));
  };
  st.prime(s);
  double lift_pull = -1, max_gap = -INFINITY;
  int max_bridges = 0;
  while (s.time < t_end - 0.5 * s.dt) {
    s.gravity = {0, 0, accel(s.time + s.dt)};  // the force stage evaluates at t + dt
    st.step(s);
    const double g = s.particles.x[0].z - r;
    if (g > 0 && lift_pull < 0) lift_pull = m * s.gravity.z;
    max_gap = std::max(max_gap, g);
    int bridges = 0;
    const int64_t row = wall_history_row(s, 0);  // -1: out of the plate's reach, no history
    for (int k = 0; row >= 0 && k < kWallSlots; ++k)
      bridges += (s.wall_history.of(size_t(row))[k].state & kBridgeAlive) != 0;
    max_bridges = std::max(max_bridges, bridges);
  }
  const double gap = s.particles.x[0].z - r;
  const int64_t row = wall_history_row(s, 0);
  int alive = 0;
  for (int k = 0; row >= 0 && k < kWallSlots; ++k)
    alive += s.wall_history.of(size_t(row))[k].state != 0;
  std::printf(
      "[ wet  ] wall pull %.2f F_w at (%.4g, %.4g): F_w %.6e N (%.2f m g), S_c %.4e m; "
      "lift-off pull %.6e N (%.2e F_w off F_w), final gap %.4e m, max gap %.3e m\n",
      c.factor, c.x, c.y, f_w, f_w / (m * 9.81), s_w, lift_pull, lift_pull / f_w - 1, gap, max_gap);
  EXPECT_EQ(max_bridges, 1) << "one wall bridge, whatever the triangulation";
  if (c.factor < 1) {
    EXPECT_LT(max_gap, 0) << "the sphere left the plate under a pull below F_wall";
    EXPECT_EQ(alive, 1);
    const double delta_expected = (f_w - m * a_end) / kK;
    EXPECT_NEAR(-gap, delta_expected, kTableError * f_w / kK);
    EXPECT_NEAR(s.particles.v[0].z, 0, 1e-9);
  } else {
    ASSERT_GT(lift_pull, 0) << "the sphere did not lift off";
    EXPECT_NEAR(lift_pull, f_w, 2e-3 * f_w);
    EXPECT_GT(gap, s_w) << "still within the rupture gap";
    EXPECT_EQ(alive, 0) << "a wall bridge survived beyond its rupture gap";
    EXPECT_GT(s.particles.v[0].z, 0);
  }
}

INSTANTIATE_TEST_SUITE_P(Plate, WallBridgePull,
                         ::testing::Values(WallPull{0.99, 0.0031, 0.0047},
                                           WallPull{1.01, 0.0031, 0.0047}, WallPull{0.99, 0, 0},
                                           WallPull{1.01, 0, 0}),
                         [](const auto& info) {
                           return std::string(info.param.factor < 1 ? "Below" : "Above") +
                                  (info.param.x == 0 ? "OnVertex" : "InFace");
                         });

// ---------------------------------------------------------------------------------------------
// 4. A dry scene runs no bridge code. At compile time: NoCohesion is empty and disabled, so
// Stepper<NoCohesion> holds nothing and its `if constexpr (Cohesion::enabled)` branches are not
// instantiated. At run time: bridges act only after a touch, so a wet scene (w = 0.08) in which
// nothing touches moves bit for bit like the dry one, although its spheres pass each other and a
// wall at half their rupture gaps; and a wet scene with no liquid (w = 0) moves bit for bit like
// the dry one even with collisions (BridgeCohesion used to throw for zero liquid: its table
// range then started at V* = 0; a zero-liquid bridge now has rupture gap 0 and force 0).

static_assert(!NoCohesion::enabled, "the dry law must disable the bridge branches");
static_assert(std::is_empty_v<NoCohesion>, "the dry law carries no state");
static_assert(sizeof(Stepper<NoCohesion>) == sizeof(NoCohesion),
              "a dry stepper holds nothing but the empty law");
// The rule the force stage applies to pairs and walls (core/cohesion.hpp).
TEST(Wet, BridgeHysteresisRule) {
  EXPECT_TRUE(bridge_alive(false, 0.0, 1e-4));    // forms at touch
  EXPECT_TRUE(bridge_alive(false, -1e-6, 1e-4));  // and in overlap
  EXPECT_FALSE(bridge_alive(false, 1e-5, 1e-4));  // does not form at a distance
  EXPECT_TRUE(bridge_alive(true, 1e-5, 1e-4));    // survives below S_c
  EXPECT_TRUE(bridge_alive(true, 1e-4, 1e-4));
  EXPECT_FALSE(bridge_alive(true, 1.01e-4, 1e-4));  // breaks beyond S_c
}

static_assert(BridgeCohesion::enabled && BridgeCohesionDirect::enabled);

// Spheres of radii 1 and 2 mm in passing lanes (x-velocities +-0.1 m/s, lanes a surface gap
// `lane_gap` times the pair's rupture gap apart), and one sphere sliding past a plane wall at
// `lane_gap` times its wall rupture gap. With collide, two more pairs hit head-on and one sphere
// hits the wall obliquely.
System lanes(const BridgeCohesion& reach, double lane_gap, bool collide) {
  const double r1 = 0.001, r2 = 0.002;
  System s = make_wet_system(reach, 0.3, 0.4, 2e-6, 0.2 * r1);
  s.walls.planes.push_back({{0, 0, -0.01}, {0, 0, 1}, 0});
  const std::vector<double> sc = reach.pair_reach_table(), sw = reach.wall_reach_table();
  const double rs[2] = {r1, r2};
  double y = 0;
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b) {
      const double g = lane_gap * sc[a * 2 + b];
      s.particles.add({-0.0004, y, 0}, rs[a], kDensity, a, {0.1, 0, 0}, {0, 0, 30});
      s.particles.add({0.0004, y + rs[a] + rs[b] + g, 0}, rs[b], kDensity, b, {-0.1, 0, 0});
      y += 0.02;
    }
  s.particles.add({0, 0, -0.01 + r2 + lane_gap * sw[1]}, r2, kDensity, 1, {0.05, 0.02, 0});
  if (collide) {
    s.particles.add({-0.002, 0.1, 0}, r1, kDensity, 0, {0.1, 0.001, 0});
    s.particles.add({0.002, 0.1, 0}, r2, kDensity, 1, {-0.1, 0, 0.002});
    s.particles.add({-0.0025, 0.14, 0}, r2, kDensity, 1, {0.1, 0, 0});
    s.particles.add({0.0025, 0.14, 0}, r2, kDensity, 1, {-0.1, 0, 0});
    s.particles.add({0.02, 0, -0.01 + r1 + 1e-4}, r1, kDensity, 0, {0.05, 0, -0.02});
  }
  return s;
}

// Runs `steps` steps; returns positions, velocities and spins after each 100th.
template <class Cohesion>
std::vector<Vec3> trajectory(System& s, const Cohesion& coh, int steps, int* min_lane_gaps) {
  Stepper<Cohesion> st(coh);
  st.prime(s);
  std::vector<Vec3> out;
  for (int k = 1; k <= steps; ++k) {
    st.step(s);
    if constexpr (Cohesion::enabled)
      if (min_lane_gaps && k % 10 == 0)
        s.pairs.for_each_pair([&](uint32_t i, uint32_t j, uint32_t) {
          const double g = norm(s.particles.x[i] - s.particles.x[j]) - s.particles.radius[i] -
                           s.particles.radius[j];
          if (g > 0 && g < coh.pair_rupture_gap(s.particles.type[i], s.particles.type[j]))
            ++*min_lane_gaps;
        });
    if (k % 100) continue;
    for (size_t i = 0; i < s.particles.size(); ++i) {
      out.push_back(s.particles.x[i]);
      out.push_back(s.particles.v[i]);
      out.push_back(s.particles.w[i]);
    }
  }
  return out;
}

TEST(DryRunsNoBridgeCode, WetWithoutContactsMovesLikeDry) {
  const OneThread one;
  const BridgeCohesion wet(bridge_setup_for({0.001, 0.002}, kWater));
  const int steps = 4000;  // 8 ms: the lanes pass their closest approach at 4 ms
  System dry_s = lanes(wet, 0.5, false), wet_s = lanes(wet, 0.5, false);
  dry_s.pairs.configure(dry_s.pairs.skin(), 0.0);
  dry_s.walls.configure(dry_s.walls.skin(), 0.0);
  int within = 0;
  const std::vector<Vec3> a = trajectory(dry_s, NoCohesion{}, steps, nullptr);
  const std::vector<Vec3> b = trajectory(wet_s, wet, steps, &within);
  ASSERT_EQ(a.size(), b.size());
  size_t differ = 0;
  for (size_t k = 0; k < a.size(); ++k) differ += a[k] != b[k];
  std::printf("[ wet  ] no contacts: %zu of %zu values differ; pair-steps within S_c: %d\n", differ,
              a.size(), within);
  EXPECT_EQ(differ, 0u);
  EXPECT_GT(within, 4 * 20) << "the lanes should pass within the rupture gap";
  // Nothing touched (the premise), and no bridge exists.
  for (uint8_t st : wet_s.pairs.state) EXPECT_EQ(st, 0);
}

TEST(DryRunsNoBridgeCode, ZeroLiquidMovesLikeDryWithContacts) {
  const OneThread one;
  const BridgeCohesion wet(bridge_setup_for({0.001, 0.002}, kWater));
  const BridgeCohesion none(bridge_setup_for({0.001, 0.002}, 0.0));
  const int steps = 6000;  // 12 ms: the collisions start at 5 ms and last < 1 ms
  System dry_s = lanes(wet, 0.5, true), wet_s = lanes(wet, 0.5, true);
  dry_s.pairs.configure(dry_s.pairs.skin(), 0.0);
  dry_s.walls.configure(dry_s.walls.skin(), 0.0);
  wet_s.pairs.configure(wet_s.pairs.skin(), none.pair_reach_table(), none.n_types());
  wet_s.walls.configure(wet_s.walls.skin(), none.wall_reach_table());
  const std::vector<Vec3> a = trajectory(dry_s, NoCohesion{}, steps, nullptr);
  const std::vector<Vec3> b = trajectory(wet_s, none, steps, nullptr);
  ASSERT_EQ(a.size(), b.size());
  size_t differ = 0;
  for (size_t k = 0; k < a.size(); ++k) differ += a[k] != b[k];
  // The collisions happened: the light sphere and the equal pair rebounded, the sphere bounced
  // off the wall.
  EXPECT_LT(dry_s.particles.v[9].x, 0);
  EXPECT_LT(dry_s.particles.v[11].x, 0);
  EXPECT_GT(dry_s.particles.v[12].x, 0);
  EXPECT_GT(dry_s.particles.v[13].z, 0);
  EXPECT_EQ(differ, 0u);
  for (double sc : none.pair_reach_table()) EXPECT_EQ(sc, 0);
  for (double sc : none.wall_reach_table()) EXPECT_EQ(sc, 0);
}

// A size class without liquid has no bridge, neither with the other classes' dry partners nor
// at the wall, while its pairs with wet spheres do (V_b = f_b (V_i + 0)).
TEST(DryRunsNoBridgeCode, DryClassAmongWetHasNoBridge) {
  const double r = 0.001;
  BridgeSetup setup = bridge_setup_for({r, r}, kWater);
  setup.type_liquid[1] = 0;
  const BridgeCohesion coh(setup);
  ParticleStore p;
  p.add({0, 0, 0}, r, kDensity, 0);
  p.add({0, 0, 0}, r, kDensity, 1);
  const double v01 = liquid::bridge_volume_pair(setup.type_liquid[0], 0);
  const double reff = liquid::r_eff_pair(r, r);
  EXPECT_EQ(coh.pair_rupture_gap(p.type[1], p.type[1]), 0);
  EXPECT_EQ(coh.pair_force(p.type[1], p.type[1], -1e-7), 0);
  EXPECT_EQ(coh.wall_rupture_gap(p.type[1]), 0);
  EXPECT_EQ(coh.wall_force(p.type[1], -1e-7), 0);
  const double f01 = liquid::bridge_force_direct(reff, v01, 0, setup.particle_params);
  EXPECT_NEAR(coh.pair_force(p.type[0], p.type[1], 0), f01, kTableError * f01);
  EXPECT_NEAR(coh.pair_rupture_gap(p.type[0], p.type[1]),
              liquid::rupture_gap(reff, v01, setup.particle_params),
              kTableRuptureError * coh.pair_rupture_gap(p.type[0], p.type[1]));
  EXPECT_GT(coh.wall_force(p.type[0], 0), 0);
  // Touching, the force is the value kept per type pair: the table's at gap 0, the limit of
  // its values at small positive gaps (where the stencil is evaluated).
  const double f_touch = coh.pair_force(p.type[0], p.type[1], -1e-7);
  EXPECT_EQ(f_touch, coh.pair_force(p.type[0], p.type[1], 0.0));
  EXPECT_NEAR(f_touch, coh.pair_force(p.type[0], p.type[1], 1e-14), 1e-9 * f_touch);
  const double w_touch = coh.wall_force(p.type[0], -1e-7);
  EXPECT_NEAR(w_touch, coh.wall_force(p.type[0], 1e-14), 1e-9 * w_touch);
}

// ---------------------------------------------------------------------------------------------
// 5. Wet versus dry in the rotating tilted pan: 280 x 70 mm, 50 deg, 39 rpm, 2-8 mm spheres,
// k = 1000 N/m, e = 0.1, mu = 0.484, w = 0.08 against w = 0. The bridges (pairs: F_c = 3.4e-4 N
// = 3.1 m g for 2 mm, 0.8 m g for 4 mm spheres; wall: 1.9 m g for 4 mm) hold the wet bed together
// and to the rising wall, so it is carried higher up than the dry one.

constexpr double kPanD = 0.28, kPanH = 0.07;
constexpr int kPanSegments = 64;
const double kOmega = 39 * 2 * kPi / 60;

struct PanBed {
  std::vector<double> t, z95;  // time and 95th percentile of the world z of the centres
  double seconds = 0;
  size_t n = 0, bridges = 0, wall_bridges = 0, bonded = 0;  // bonded: spheres with a bridge
  // Largest z95 over samples with t >= t0.
  double z95_max(double t0) const {
    double z = -INFINITY;
    for (size_t k = 0; k < t.size(); ++k)
      if (t[k] >= t0 - 1e-9) z = std::max(z, z95[k]);
    return z;
  }
};

struct PanRun {
  double w = 0;             // water content; 0 runs Stepper<NoCohesion>
  std::vector<int> counts;  // spheres of 8, 4, 2 mm diameter
  double t_end = 0.3, sample = 0.02;
  bool wall_bridges = true;  // false: particle-wall bridges without force (diagnostic)
};

// Places the spheres by random sequential addition in the low part of the tilted pan (body
// y < -0.06 m, z < 0.04 m, largest first) and runs it spinning from the start; every `sample` s
// records the 95th percentile of the world z of the centres relative to the pan centre (the
// origin, the centre of the pan bottom).
PanBed run_pan(const PanRun& run) {
  const std::vector<double> radii{0.004, 0.002, 0.001};
  const double e = 0.1, mu = 0.484;
  BridgeSetup setup = bridge_setup_for(radii, run.w > 0 ? run.w : kWater);
  if (!run.wall_bridges) setup.wall_params.gamma = 0;
  const BridgeCohesion coh(setup);
  const double m_min = sphere_mass(radii.back());
  System s = make_wet_system(coh, e, mu, contact_time(m_min / 2, e) / 20, 0.4 * radii.back());
  s.gravity = {0, 0, -9.81};
  if (run.w == 0) {
    s.pairs.configure(s.pairs.skin(), 0.0);
    s.walls.configure(s.walls.skin(), 0.0);
  }
  PanMotion pan;
  pan.tilt = 50 * kPi / 180;
  pan.omega = kOmega;
  MeshWall wall;
  wall.mesh = std::make_shared<const WallMesh>(make_pan(kPanD, kPanH, kPanSegments, 8));
  wall.motion = pan;
  s.walls.meshes.push_back(wall);
  const PanPose pose0 = pan_pose_at(pan, 0);
  const double inner = kPanD / 2 * std::cos(kPi / kPanSegments);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u01(0, 1);
  std::vector<Vec3> body;
  std::vector<double> rad;
  for (size_t c = 0; c < radii.size(); ++c) {
    const double r = radii[c];
    for (int n = 0; n < run.counts[c];) {
      const Vec3 x{(2 * u01(rng) - 1) * (inner - r), -inner + r + (inner - 0.06) * u01(rng),
                   r + 1e-4 + (0.04 - 2 * r) * u01(rng)};
      if (std::hypot(x.x, x.y) > inner - r - 1e-4) continue;
      bool free = true;
      for (size_t k = 0; k < body.size() && free; ++k) free = norm(x - body[k]) > r + rad[k] + 1e-4;
      if (!free) continue;
      body.push_back(x);
      rad.push_back(r);
      s.particles.add(pose0.to_world(x), r, kDensity, static_cast<uint16_t>(c));
      ++n;
    }
  }
  PanBed b;
  b.n = s.particles.size();
  const auto start = std::chrono::steady_clock::now();
  std::vector<double> z;
  auto record = [&] {
    z.clear();
    for (const Vec3& x : s.particles.x) z.push_back(x.z - pan.origin.z);
    std::nth_element(z.begin(), z.begin() + z.size() * 95 / 100, z.end());
    b.t.push_back(s.time);
    b.z95.push_back(z[z.size() * 95 / 100]);
  };
  auto go = [&](auto& st) {
    st.prime(s);
    record();
    const int64_t every = std::llround(run.sample / s.dt);
    while (s.time < run.t_end - 0.5 * s.dt) {
      st.run(s, every);
      record();
    }
  };
  if (run.w > 0) {
    Stepper<BridgeCohesion> st(coh);
    go(st);
  } else {
    Stepper<NoCohesion> st;
    go(st);
  }
  b.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::vector<uint8_t> bonded(s.particles.size(), 0);
  s.pairs.for_each_pair([&](uint32_t i, uint32_t j, uint32_t k) {
    if (!(s.pairs.state[k] & kBridgeAlive)) return;
    ++b.bridges;
    bonded[i] = bonded[j] = 1;
  });
  for (const WallSlot& sl : s.wall_history.slots) b.wall_bridges += (sl.state & kBridgeAlive) != 0;
  for (uint8_t o : bonded) b.bonded += o;
  return b;
}

void print_pan(const char* what, const std::vector<const PanBed*>& beds) {
  for (size_t k = 0; k < beds[0]->t.size(); ++k) {
    std::printf("[ pan  ] %s t %.3f  z95", what, beds[0]->t[k]);
    for (const PanBed* b : beds) std::printf(" %8.4f", b->z95[k]);
    std::printf("\n");
  }
  for (const PanBed* b : beds)
    std::printf(
        "[ pan  ] %s: %zu spheres, %.1f s; at the end %zu pair bridges (%zu spheres "
        "bonded), %zu wall bridges\n",
        what, b->n, b->seconds, b->bridges, b->bonded, b->wall_bridges);
}

// Short variant: 606 spheres (6 / 150 / 450 of 8 / 4 / 2 mm), 0.3 s (0.2 revolution). Both
// beds have avalanched into the low corner by 0.2 s (the dry z95 bottoms out there); over
// [0.2, 0.3] s the highest z95 of the wet bed must exceed the dry one's by more than 1 cm
// (2.5 diameters of the 4 mm spheres that make up most of the bed). Measured: dry -0.063 m,
// wet -0.026 m; 10-15 s on the two shared cores.
TEST(WetPan, WetBedRisesHigherThanDry) {
  PanRun run;
  run.counts = {6, 150, 450};
  run.t_end = 0.3;
  const PanBed dry = run_pan(run);
  run.w = kWater;
  const PanBed wet = run_pan(run);
  print_pan("dry / wet", {&dry, &wet});
  const double t0 = 0.2;
  std::printf("[ pan  ] highest z95 over t >= %.2f s: dry %.4f m, wet %.4f m\n", t0,
              dry.z95_max(t0), wet.z95_max(t0));
  EXPECT_GT(wet.z95_max(t0), dry.z95_max(t0) + 0.01);
  // The wet bed holds together (nearly every sphere keeps a bridge) and sticks to the pan.
  EXPECT_GT(wet.bonded, 0.9 * wet.n);
  EXPECT_GT(wet.wall_bridges, 0u);
  EXPECT_EQ(dry.bridges + dry.wall_bridges, 0u);
}

// Long variant: 1210 spheres (10 / 300 / 900), 0.6 s (0.39 revolution), plus a diagnostic wet
// run whose particle-wall bridges pull with zero force (gamma = 0 at the wall): it tells how much
// of the rise is the bed's cohesion and how much its sticking to the pan. ~2-3 minutes.
TEST(SlowWetPan, WetBedRisesHigherThanDryLonger) {
  PanRun run;
  run.counts = {10, 300, 900};
  run.t_end = 0.6;
  const PanBed dry = run_pan(run);
  run.w = kWater;
  const PanBed wet = run_pan(run);
  run.wall_bridges = false;
  const PanBed pairs_only = run_pan(run);
  print_pan("dry / wet / wet without wall force", {&dry, &wet, &pairs_only});
  const double t0 = 0.3;
  std::printf(
      "[ pan  ] highest z95 over t >= %.2f s: dry %.4f m, wet %.4f m, wet without wall "
      "force %.4f m\n",
      t0, dry.z95_max(t0), wet.z95_max(t0), pairs_only.z95_max(t0));
  EXPECT_GT(wet.z95_max(t0), dry.z95_max(t0) + 0.01);
  EXPECT_GT(wet.z95_max(t0), pairs_only.z95_max(t0));  // the wall bridges carry the bed up
  EXPECT_GT(wet.bonded, 0.9 * wet.n);
}

// One warning names the pairings whose bridges are outside the closures' validity. With
// w = 0.08, f_b = 0.05 and solids 2.6 times as dense as water, equal spheres hold
// V* = 0.05 * 2 * 0.08 * 2.6 * 4/3 pi = 0.0871 (r_eff = r) and a sphere on the wall 0.00545
// (r_eff = 2 r): inside. A 16 mm sphere with a 2 mm one: V = 0.05 (512 + 1) 0.208 * 4/3 pi mm^3
// = 22.35 mm^3 on r_eff = 16/9 mm, V* = 3.98: outside, and beyond what a toroid holds.
TEST(BridgeWarnings, OneLineNamesThePairingsOutsideTheClosures) {
  const BridgeCohesion coh(bridge_setup_for({0.008, 0.001}, kWater));
  ASSERT_EQ(coh.warnings().size(), 1u);
  const std::string& w = coh.warnings()[0];
  EXPECT_NE(w.find("for 1 of 5 pairings"), std::string::npos) << w;
  EXPECT_NE(w.find("16 mm - 2 mm 3.98 [a, b]"), std::string::npos) << w;
  EXPECT_NE(w.find("[a] no toroid"), std::string::npos) << w;  // footnotes in order of use
  EXPECT_NE(w.find("[b] no zero-suction catenoid"), std::string::npos) << w;
  EXPECT_EQ(w.find("16 mm - 16 mm"), std::string::npos) << w;
  EXPECT_EQ(w.find("wall"), std::string::npos) << w;
  EXPECT_TRUE(BridgeCohesion(bridge_setup_for({0.008, 0.004}, 0.01)).warnings().empty());
}

}  // namespace
}  // namespace pellet
