// Stiff and extreme cases (issue 7): stiffness over five decades with dt = auto (collisions and
// settled beds against analytic overlaps and loads), restitution at the ends of its range, a pan
// above and below its critical speed, gradient angles 0 and 90 deg, the paper's 16:1 size ratio
// in one bed, a water content far beyond the bridge closures' validity, overlapping initial
// placement, and the `pelletizer accuracy` report on a tiny ladder.
#include <gtest/gtest.h>
#include <omp.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <random>
#include <sstream>

#include "core/bridge_cohesion.hpp"
#include "core/stepper.hpp"
#include "core/timestep.hpp"
#include "geometry/wall_mesh.hpp"
#include "scene/diagnostics.hpp"
#include "scene/run.hpp"
#include "scene/scene_build.hpp"
#include "scene/scene_config.hpp"
#include "scene/scene_model.hpp"

namespace pellet {
namespace {
namespace fs = std::filesystem;

constexpr double kPi = 3.14159265358979323846;
const double kDefaultSpc = RunSpec{}.steps_per_contact;

// OpenMP threads for a scope (n > 0), restored after: the small systems here run fastest on one,
// as run.cpp does for run.threads.
struct ScopedThreads {
  int saved = omp_get_max_threads();
  explicit ScopedThreads(int n) {
    if (n > 0) omp_set_num_threads(n);
  }
  ~ScopedThreads() { omp_set_num_threads(saved); }
};

// ---- two-sphere collisions with dt = auto ----

struct Collision {
  double restitution = NAN;   // -(v_rel after) / (v_rel before), along the line of centres
  double energy_ratio = NAN;  // kinetic energy after / before
  double max_speed = 0;       // largest particle speed seen (m/s)
  bool separated = false;     // the surfaces parted again
  double gap_after = NAN;     // surface gap 10 contact times after separation (m)
  double dt = 0, tc = 0;
};

// Two spheres of radius r head-on at relative speed v0; dt and damping by choose_timestep with
// `spc` steps per contact, as run.dt = auto does (within the packed-bed limits, the damping
// derived for the discrete scheme).
Collision collide(double kn, double e, bool clamp, double spc, double phase = 0.01,
                  double r = 0.001, double v0 = 0.5) {
  const double density = 2600;
  const law::PairMaterial mat = law::make_material(kn, 2.0 / 7.0 * kn, e, 0.5, clamp);
  System s;
  s.contacts = ContactTable(1, 1, mat);
  s.gravity = {0, 0, 0};
  s.pairs.configure(0.2 * r, 0.0);
  const double mass = density * 4.0 / 3.0 * kPi * r * r * r;
  const TimestepChoice choice =
      choose_timestep(s.contacts, {mass}, false, 0, spc, law::Damping::model, s.dashpot, true);
  const TimestepReport& ts = choice.report;
  Collision c;
  c.tc = ts.tc_min;
  c.dt = s.dt = choice.dt;
  // The surfaces meet `phase` of the way into the first step. The restitution depends on this
  // phase at O(dt / t_c) (the dashpot acts for the whole first step of a contact), so the
  // k_n sweep holds it fixed; AccuracyRestitutionPhase measures the spread.
  const double gap = phase * v0 * s.dt;
  s.particles.add({-r - 0.5 * gap, 0, 0}, r, density, 0, {0.5 * v0, 0, 0});
  s.particles.add({r + 0.5 * gap, 0, 0}, r, density, 0, {-0.5 * v0, 0, 0});
  EXPECT_LT(s.dt, ts.dt_stable);
  auto kinetic = [&] {
    double k = 0;
    for (size_t i = 0; i < 2; ++i) k += 0.5 * s.particles.mass[i] * norm2(s.particles.v[i]);
    return k;
  };
  const double k0 = kinetic();
  Stepper<NoCohesion> st;
  st.prime(s);
  bool touched = false;
  const int limit = int(40 * spc);
  for (int it = 0; it < limit; ++it) {
    st.step(s);
    for (size_t i = 0; i < 2; ++i) c.max_speed = std::max(c.max_speed, norm(s.particles.v[i]));
    const bool touching = norm(s.particles.x[0] - s.particles.x[1]) < 2 * r;
    touched = touched || touching;
    if (touched && !touching) {
      c.separated = true;
      break;
    }
  }
  c.restitution = (s.particles.v[1].x - s.particles.v[0].x) / v0;
  c.energy_ratio = kinetic() / k0;
  if (c.separated) {
    st.run(s, uint64_t(10 * spc));
    c.gap_after = norm(s.particles.x[0] - s.particles.x[1]) - 2 * r;
  }
  return c;
}

// k_n over five decades, dt = auto: restitution within 1 % of the input (unclamped dashpot, for
// which the linear model's restitution is exactly e), no blow-up.
TEST(Extreme, StiffnessSweepRestitutionWithAutoDt) {
  for (double kn : {1e2, 1e3, 1e4, 1e5, 1e6, 1e7}) {
    for (double e : {0.1, 0.9}) {
      // The scene's clamped law at dt = auto against its analytic restitution (the same ODE
      // integrated independently, clamped_restitution).
      const Collision c = collide(kn, e, /*clamp=*/true, kDefaultSpc);
      ASSERT_TRUE(c.separated) << "kn=" << kn << " e=" << e;
      // Tolerance 4 %: at one onset phase the restitution is off the phases' mean (which the
      // derived damping makes the law's) by up to 3 % at t_c/10 (core/discrete_restitution.hpp);
      // the law is scale free, so it is the same at every k.
      const double e_clamped = clamped_restitution(e);
      EXPECT_NEAR(c.restitution, e_clamped, 0.04 * e_clamped) << "kn=" << kn << " e=" << e;
      const Collision ref = collide(1e3, e, /*clamp=*/true, kDefaultSpc);
      EXPECT_NEAR(c.restitution, ref.restitution, 1e-6 * ref.restitution)
          << "kn=" << kn << " e=" << e;
      EXPECT_LE(c.max_speed, 0.25 + 1e-12) << "kn=" << kn;  // never faster than the approach
      // The unclamped law (restitution exactly e) needs finer steps: its force jumps to zero
      // between steps when the surfaces part (see test_collision).
      const Collision u = collide(kn, e, /*clamp=*/false, 400);
      ASSERT_TRUE(u.separated) << "kn=" << kn << " e=" << e;
      EXPECT_NEAR(u.restitution, e, 0.01 * e) << "kn=" << kn << " e=" << e;
    }
  }
}

// e = 1: velocity Verlet conserves the energy of a collision up to O(dt^2) (the exact value at
// a given dt depends on where in a step the contact ends, so it is not monotone): within a bound
// 0.2 (pi / spc)^2 that shrinks with dt.
TEST(Extreme, ElasticCollisionConservesEnergyWithinShrinkingBound) {
  double prev = INFINITY;
  for (double spc : {10.0, 20.0, 40.0, 80.0}) {
    const Collision c = collide(1e4, 1.0, true, spc);
    ASSERT_TRUE(c.separated);
    const double err = std::fabs(c.energy_ratio - 1);
    std::printf("e = 1, spc %g: |E_after / E_before - 1| = %.3g\n", spc, err);
    EXPECT_LT(err, 0.2 * std::pow(kPi / spc, 2)) << "spc=" << spc;  // the bound shrinks as dt^2
    prev = std::min(prev, err);
  }
  EXPECT_LT(prev, 1e-4);
}

// e = 0.01: heavily damped (damping ratio 0.83); no blow-up, and no sticking artefact: the
// spheres leave with a small positive relative velocity and keep separating.
TEST(Extreme, NearlyPlasticCollisionSeparates) {
  for (bool clamp : {false, true}) {
    for (double kn : {1e2, 1e7}) {
      const Collision c = collide(kn, 0.01, clamp, kDefaultSpc);
      ASSERT_TRUE(c.separated) << "clamp=" << clamp << " kn=" << kn;
      EXPECT_GT(c.restitution, 0) << "clamp=" << clamp;
      EXPECT_LT(c.restitution, clamp ? 0.3 : 0.02) << "clamp=" << clamp;
      EXPECT_GT(c.gap_after, 0) << "the spheres stuck together";
      EXPECT_LE(c.max_speed, 0.25 + 1e-12);
    }
  }
}

// Two spheres placed overlapping (a checkpoint or a hand-made System can hold that; the scene
// builder never places overlaps): they are pushed apart with at most the stored spring energy,
// relative speed <= sqrt(k / m*) * overlap, never an explosion.
TEST(Extreme, OverlappingPlacementResolvedWithBoundedSpeed) {
  const double r = 0.001, kn = 1000, density = 2600;
  for (double overlap_frac : {0.5, 1.0, 1.9}) {  // up to nearly coincident centres
    const law::PairMaterial mat = law::make_material(kn, 2.0 / 7.0 * kn, 0.1, 0.5, true);
    System s;
    s.contacts = ContactTable(1, 1, mat);
    s.gravity = {0, 0, 0};
    s.pairs.configure(0.2 * r, 0.0);
    const double delta = overlap_frac * r, d = 2 * r - delta;
    s.particles.add({-0.5 * d, 0, 0}, r, density, 0);
    s.particles.add({0.5 * d, 1e-9, 0}, r, density, 0);
    const double mstar = s.particles.mass[0] / 2;
    s.dt = choose_timestep(s.contacts, {s.particles.mass[0]}, false, 0, kDefaultSpc,
                           law::Damping::model, s.dashpot, true)
               .dt;
    Stepper<NoCohesion> st;
    st.prime(s);
    double vmax = 0;
    bool apart = false;
    for (int it = 0; it < 100 * kDefaultSpc && !apart; ++it) {
      st.step(s);
      vmax = std::max(vmax, norm(s.particles.v[1] - s.particles.v[0]));
      apart = norm(s.particles.x[0] - s.particles.x[1]) > 2 * r;
    }
    EXPECT_TRUE(apart) << overlap_frac;
    EXPECT_TRUE(std::isfinite(vmax));
    EXPECT_LE(vmax, std::sqrt(kn / mstar) * delta * 1.01) << "overlap " << overlap_frac << " r";
  }
}

// The restitution's dependence on where in a step the contact starts (O(dt / t_c)): at the
// default steps per contact the spread over the phase is a few % for e = 0.1 and shrinks
// about in proportion to dt.
TEST(Extreme, RestitutionOnsetPhaseSpreadShrinksWithDt) {
  double spread_prev = INFINITY;
  for (double spc : {20.0, 40.0, 80.0}) {
    double lo = INFINITY, hi = -INFINITY;
    for (double phase : {0.01, 0.2, 0.4, 0.6, 0.8, 0.99}) {
      const Collision c = collide(1e3, 0.1, false, spc, phase);
      lo = std::min(lo, c.restitution), hi = std::max(hi, c.restitution);
    }
    const double spread = (hi - lo) / 0.1;
    std::printf("spc %g: restitution %.4f .. %.4f (e = 0.1), spread %.3g\n", spc, lo, hi, spread);
    EXPECT_LT(spread, 8.0 / spc) << spc;
    EXPECT_LT(spread, spread_prev) << spc;
    spread_prev = spread;
  }
}

// ---- settled beds over the stiffness sweep, dt = auto ----

// Spheres of radius kBedR on a floor (plane z = 0) and, when half_width > 0, inside four
// frictionless side planes |x|, |y| <= half_width; k_n for pairs and walls, k_t = 2/7 k_n,
// e = 0.1 (clamped), friction mu between spheres and on the floor; dt and damping by
// choose_timestep with spc steps per contact (spc = kDefaultSpc: run.dt = auto).
constexpr double kBedR = 0.005, kBedDensity = 2600, kG = 9.81;

System bed_system(double kn, double mu, double half_width, double spc = kDefaultSpc) {
  System s;
  const law::PairMaterial mat = law::make_material(kn, 2.0 / 7.0 * kn, 0.1, mu, true);
  s.contacts = ContactTable(1, 2, mat);
  s.contacts.set_wall(1, 0, law::make_material(kn, 2.0 / 7.0 * kn, 0.1, 0.0, true));
  s.gravity = {0, 0, -kG};
  s.walls.planes.push_back({{0, 0, 0}, {0, 0, 1}, 0});
  if (half_width > 0) {
    s.walls.planes.push_back({{-half_width, 0, 0}, {1, 0, 0}, 1});
    s.walls.planes.push_back({{half_width, 0, 0}, {-1, 0, 0}, 1});
    s.walls.planes.push_back({{0, -half_width, 0}, {0, 1, 0}, 1});
    s.walls.planes.push_back({{0, half_width, 0}, {0, -1, 0}, 1});
  }
  s.pairs.configure(0.2 * kBedR, 0.0);
  s.walls.configure(0.2 * kBedR, 0.0);
  s.dashpot_cap = RunSpec{}.dashpot_cap;  // the scenes' scheme
  const double m = kBedDensity * 4.0 / 3.0 * kPi * std::pow(kBedR, 3);
  s.dt = choose_timestep(s.contacts, {m}, true, 0, spc, law::Damping::model, s.dashpot, true,
                         s.dashpot_cap)
             .dt;
  return s;
}

// Translational kinetic energy (J). A sphere may keep spinning about its contact normal for good
// (the model has no twisting resistance), so the settling criterion leaves the spins out; they
// are checked not to grow.
double translational_energy(const ParticleStore& p) {
  double k = 0;
  for (size_t i = 0; i < p.size(); ++i) k += 0.5 * p.mass[i] * norm2(p.v[i]);
  return k;
}
double rotational_energy(const ParticleStore& p) {
  double k = 0;
  for (size_t i = 0; i < p.size(); ++i) k += 0.5 * norm2(p.w[i]) / p.inv_inertia[i];
  return k;
}

// Vertical force of the floor on the bed, from the state alone: the normal law
// max(k delta - eta v_n, 0) of every sphere below z = r (the floor's friction is horizontal, the
// side walls are frictionless).
double floor_force(const System& s) {
  const ParticleStore& p = s.particles;
  const law::PairMaterial& m = s.contacts.wall(0, 0);
  double f = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    const double delta = p.radius[i] - p.x[i].z;
    if (delta > 0)
      f += std::max(m.kn * delta + m.cn_sqrt_kn * std::sqrt(p.mass[i]) * p.v[i].z, 0.0);
  }
  return f;
}

struct Settled {
  bool settled = false, finite = true;
  uint64_t steps = 0;       // until settled
  double max_speed = 0;     // m/s, over the whole run
  double ke_ratio = NAN;    // largest translational energy during the hold / threshold
  double rot_growth = NAN;  // rotational energy at the end of the hold / at settling
  double rot_end = NAN;     // rotational energy at the end of the hold (J)
};

// Runs until the translational energy has stayed below `threshold` (J) for 400 steps (sampled
// every 50: longer than the slowest elastic period of the beds here, ~160 steps, so a turning
// point of an oscillation does not pass for rest), at most max_steps; then holds as long again
// (at least 2000 steps) and records the largest energy seen.
Settled settle(System& s, double threshold, uint64_t max_steps) {
  const ScopedThreads threads(1);
  Settled out;
  Stepper<NoCohesion> st;
  st.prime(s);
  auto chunk = [&] {
    st.run(s, 50);
    for (size_t i = 0; i < s.particles.size(); ++i) {
      out.finite = out.finite && isfinite(s.particles.x[i]) && isfinite(s.particles.v[i]);
      out.max_speed = std::max(out.max_speed, norm(s.particles.v[i]));
    }
    return translational_energy(s.particles);
  };
  int quiet = 0;
  while (s.step < max_steps && quiet < 8) quiet = chunk() < threshold ? quiet + 1 : 0;
  out.settled = quiet == 8;
  out.steps = s.step;
  if (!out.settled) return out;
  const double rot0 = rotational_energy(s.particles);
  double ke = 0;
  for (uint64_t k = 0; k < std::max<uint64_t>(out.steps, 2000); k += 50) ke = std::max(ke, chunk());
  out.ke_ratio = ke / threshold;
  out.rot_end = rotational_energy(s.particles);
  out.rot_growth = out.rot_end / std::max(rot0, 1e-300);
  return out;
}

// Speed bound for a bed released from rest with no overlap: with the contacts linear springs
// (none opens), the kinetic energy never exceeds half the gravitational work of the static
// displacement, KE <= (1/2) sum_i m_i g drop_i (the minimum of (1/2) u K u - f u is
// -(1/2) f u_static), so no sphere moves faster than sqrt(sum_i m_i g drop_i / m_min).
double speed_bound(const std::vector<Vec3>& x0, const ParticleStore& p) {
  double work = 0, mmin = INFINITY;
  for (size_t i = 0; i < p.size(); ++i) {
    work += p.mass[i] * kG * (x0[p.id[i]].z - p.x[i].z);
    mmin = std::min(mmin, p.mass[i]);
  }
  return std::sqrt(work / mmin);
}

// A column of 5 equal spheres (r = 5 mm) on the floor and, beside it, single spheres of radius
// r, 1.5 r and 2 r, placed touching at rest, settle at every k_n from 1e2 to 1e7 N/m with
// dt = auto; the overlaps then are the analytic ones: the k-th contact from the top of the column
// carries the weight of k spheres, delta_k = k m g / k_n (the floor contact 5 m g / k_n); a single
// sphere delta = m_i g / k_n. The column stays straight: its forces have exactly zero horizontal
// components, so it needs no side walls. The problem is linear (no contact opens), so in units
// of dt it is the same at every k_n and settles in the same number of steps (printed).
TEST(Extreme, SettledColumnOverStiffnessSweepMatchesAnalyticOverlaps) {
  for (double kn : {1e2, 1e3, 1e4, 1e5, 1e6, 1e7}) {
    System s = bed_system(kn, 0.5, 0);
    const int n = 5;
    for (int k = 0; k < n; ++k) s.particles.add({0, 0, kBedR * (1 + 2 * k)}, kBedR, kBedDensity, 0);
    const double single[] = {1.0, 1.5, 2.0};
    for (int k = 0; k < 3; ++k)
      s.particles.add({0.03 * (k + 1), 0.01, single[k] * kBedR}, single[k] * kBedR, kBedDensity, 0);
    const std::vector<Vec3> x0 = s.particles.x;
    const double m = s.particles.mass[0], delta_s = m * kG / kn;
    // Threshold: 1e-12 of the column's elastic energy at rest, sum_k (1/2) k_n (k delta_s)^2; an
    // oscillation left with that energy has an amplitude of ~1e-6 delta_s.
    double elastic = 0;
    for (int k = 1; k <= n; ++k) elastic += 0.5 * kn * std::pow(k * delta_s, 2);
    const Settled r = settle(s, 1e-12 * elastic, 100000);
    ASSERT_TRUE(r.settled) << "kn=" << kn;
    EXPECT_TRUE(r.finite);
    EXPECT_LT(r.ke_ratio, 1) << "kn=" << kn;
    const ParticleStore& p = s.particles;
    EXPECT_LT(translational_energy(p) / p.size(), 1e-12 * m * kG * kBedR) << "kn=" << kn;
    EXPECT_LT(r.max_speed, speed_bound(x0, p)) << "kn=" << kn;
    std::vector<size_t> by_id(p.size());
    for (size_t i = 0; i < p.size(); ++i) by_id[p.id[i]] = i;
    // Overlaps to 1e-5 relative: ten times the amplitude the threshold allows (~1e-6 delta_s);
    // the positions' round-off is 1e-17 m against delta_s = 1.3e-9 m at 1e7 N/m. Measured: 4e-14
    // at 1e2 N/m growing with k_n to 3e-9 at 1e7 N/m (that round-off).
    double worst = 0;
    for (int k = 0; k < n; ++k) {
      const Vec3& x = p.x[by_id[k]];
      EXPECT_EQ(x.x, 0);
      EXPECT_EQ(x.y, 0);
      const double delta = k == 0 ? kBedR - x.z : 2 * kBedR - (x.z - p.x[by_id[k - 1]].z);
      const double expect = (n - k) * delta_s;  // the contact below sphere k carries n - k spheres
      EXPECT_NEAR(delta, expect, 1e-5 * expect) << "kn=" << kn << " contact " << k;
      worst = std::max(worst, std::fabs(delta / expect - 1));
    }
    for (int k = 0; k < 3; ++k) {
      const size_t i = by_id[n + k];
      const double expect = p.mass[i] * kG / kn;
      EXPECT_NEAR(p.radius[i] - p.x[i].z, expect, 1e-5 * expect) << "kn=" << kn << " single " << k;
      worst = std::max(worst, std::fabs((p.radius[i] - p.x[i].z) / expect - 1));
    }
    double weight = 0;
    for (size_t i = 0; i < p.size(); ++i) weight += p.mass[i] * kG;
    EXPECT_NEAR(floor_force(s), weight, 1e-5 * weight) << "kn=" << kn;
    std::printf(
        "column k_n = %g: dt %.3g s, settled in %llu steps, max speed %.3g m/s (bound "
        "%.3g), overlaps within %.2g of k m g / k_n, floor force / weight - 1 = %.2g\n",
        kn, s.dt, (unsigned long long)r.steps, r.max_speed, speed_bound(x0, p), worst,
        floor_force(s) / weight - 1);
  }
}

// A square pyramid of 30 spheres (r = 5 mm; layers of 4 x 4, 3 x 3, 2 x 2, 1, each sphere in the
// hollow of four below) in a box of frictionless side planes 8 r wide that the bottom layer just
// fills, placed touching at rest.
System pyramid(double kn, double mu, double spc) {
  System s = bed_system(kn, mu, 4 * kBedR, spc);
  for (int layer = 0; layer < 4; ++layer) {
    const int n = 4 - layer;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        s.particles.add({(i - 0.5 * (n - 1)) * 2 * kBedR, (j - 0.5 * (n - 1)) * 2 * kBedR,
                         kBedR * (1 + std::sqrt(2.0) * layer)},
                        kBedR, kBedDensity, uint16_t(0));
  }
  return s;
}

// Settles a pyramid; checks that it stays finite, stays slower than the speed bound, comes to
// rest (translational energy below 1e-12 of the elastic energy scale N (m g)^2 / (2 k_n), so
// below 1e-12 m g r per sphere at every k_n) and stays at rest, and that the floor then carries
// the whole weight N m g (to 1e-6: the amplitude left at the threshold is ~1e-6 of the static
// overlaps).
void check_pyramid(System& s, const char* what) {
  const ParticleStore& p = s.particles;
  const double kn = s.contacts.pair(0, 0).kn, m = p.mass[0], n = double(p.size());
  const std::vector<Vec3> x0 = p.x;
  const double scale = n * std::pow(m * kG, 2) / (2 * kn);
  const Settled r = settle(s, 1e-12 * scale, 200000);
  EXPECT_TRUE(r.settled) << what << " kn=" << kn << ": not at rest after " << r.steps << " steps";
  EXPECT_TRUE(r.finite) << what;
  if (!r.settled) return;
  EXPECT_LT(r.ke_ratio, 1) << what << " kn=" << kn;
  // The spins do not grow during the hold, unless they sit at the round-off floor (1e-32 ..
  // 1e-25 m g r per sphere over the sweep, where the ratio wanders by ~10 % without a trend);
  // the instability this guards against left 7e-4 m g r per sphere, 16 decades above 1e-20.
  EXPECT_TRUE(r.rot_growth <= 1 + 1e-9 || r.rot_end / n < 1e-20 * m * kG * kBedR)
      << what << " kn=" << kn << ": rotational energy grew by " << r.rot_growth << " to "
      << r.rot_end / n / (m * kG * kBedR) << " m g r per sphere";
  EXPECT_LT(translational_energy(p) / n, 1e-12 * m * kG * kBedR) << what << " kn=" << kn;
  // 5 % over the linear bound: the bottom layer's side contacts start exactly touching and some
  // open and close (the law is linear only while a contact stays closed).
  EXPECT_LT(r.max_speed, 1.05 * speed_bound(x0, p)) << what << " kn=" << kn;
  const double weight = n * m * kG, f = floor_force(s);
  EXPECT_NEAR(f, weight, 1e-6 * weight) << what << " kn=" << kn;
  std::printf(
      "%s k_n = %g: dt %.3g s, at rest after %llu steps, max speed %.3g m/s (bound %.3g), "
      "floor force / weight - 1 = %.2g\n",
      what, kn, s.dt, (unsigned long long)r.steps, r.max_speed, speed_bound(x0, p), f / weight - 1);
}

// The pyramid at every k_n from 1e2 to 1e7 N/m. Frictionless, with dt = auto: the load each
// layer carries is then determinate, and the normal forces across the interface below layer l
// (from the overlaps alone) add up to the weight of the layers from l up, k_n sum delta n_z =
// m g (16 + 9 + 4 + 1 from the floor, 14 below layer 1, 5, 1). With friction 0.5 it settles and
// the floor carries the weight at dt = t_c / 40; at dt = auto see
// FrictionalPyramidComesToRestAtTcOverTwentyAndAtAutoDt.
TEST(Extreme, SettledPyramidOverStiffnessSweepCarriesWeight) {
  for (double kn : {1e2, 1e3, 1e4, 1e5, 1e6, 1e7}) {
    System s = pyramid(kn, 0.0, kDefaultSpc);
    check_pyramid(s, "frictionless pyramid, dt = auto:");
    const ParticleStore& p = s.particles;
    const double mg = p.mass[0] * kG;
    auto layer = [&](size_t i) {
      return int(std::lround((p.x[i].z / kBedR - 1) / std::sqrt(2.0)));
    };
    double load[4] = {0, 0, 0, 0};  // vertical normal force from below on layer l
    for (size_t i = 0; i < p.size(); ++i) {
      if (layer(i) == 0) load[0] += kn * std::max(kBedR - p.x[i].z, 0.0);
      for (size_t j = 0; j < p.size(); ++j) {
        const Vec3 d = p.x[i] - p.x[j];
        const double delta = 2 * kBedR - norm(d);
        if (layer(i) == layer(j) + 1 && delta > 0) load[layer(i)] += kn * delta * d.z / norm(d);
      }
    }
    const double above[4] = {30, 14, 5, 1};
    for (int l = 0; l < 4; ++l)
      EXPECT_NEAR(load[l], above[l] * mg, 1e-6 * above[l] * mg) << "kn=" << kn << " layer " << l;
    std::printf("  layer loads / (m g): %.7f %.7f %.7f %.7f (30, 14, 5, 1)\n", load[0] / mg,
                load[1] / mg, load[2] / mg, load[3] / mg);
    System f = pyramid(kn, 0.5, 4 * kDefaultSpc);
    check_pyramid(f, "pyramid, friction 0.5, dt = t_c/40:");
  }
}

// Found writing the test above: with friction, dt = auto (t_c / 20) was unstable for a sphere
// with many contacts while the tangential spring and dashpot used the predicted velocity v + dt a:
// from round-off the spins grew into a slipping limit cycle (at 1e3 N/m: rotational energy ~7e-4
// m g r per sphere, the floor force off the weight by up to 5e-4), not at rest after 200,000
// steps at 1e3 .. 1e7 N/m (38,000 at 1e2). That scheme's limit, w0 dt < sqrt(2 + 4 z^2) - 2 z
// ~ 1 / (2 z), holds for one contact; a sphere's spin couples to all its n contacts, whose mode
// has w0 and z sqrt(n) times a single contact's, so the limit falls ~1 / n. With the half-step
// velocity (core/stepper.hpp) it is 2 (sqrt(1 + z^2) - z) ~ 1 / z (timestep.hpp), and at t_c / 20
// the pyramid is at rest after 850 steps at every k_n (floor force / weight - 1 within 1.1e-10,
// max speed 0.05 of the bound). The growth ratio alone, rot_growth <= 1 + 1e-9, failed at
// 1e5 and 1e6 N/m (1.086 and 1.069), hence the round-off floor in check_pyramid. Not an
// instability: the spins decay faster than the translations now, so at settling the rotational
// energy is already at its round-off floor (~6e-28 and ~7e-27 m g r per sphere at 1e5 and 1e6 N/m,
// 1e-32 .. 1e-25 over 1e2 .. 1e7 N/m, the translational floor 20-200 times that), where it wanders
// by some 10 % (up to 4 x over 20,000 steps) with no growth; a random spin of 1e-4 rad/s given to
// every sphere of the settled pyramid (9e-13 m g r) falls by 14 decades within 1,000 steps at every
// k_n. At t_c / 40 the spins are still above the floor when the translations settle, so the
// ratio is below 1 there. Random 27-sphere beds in the same box (dropped from up to 20 r, 4
// seeds, 1e2 N/m, t_c / 20), after 60 s: with the predicted velocity translational energy
// 8e-14 .. 2e-6 and rotational 0.01-0.02 m g r per sphere; now 3e-30 .. 5e-29, and in two seeds
// one sphere keeps spinning about the normal of its only frictional contact (no twisting
// resistance), its energy constant to 4 digits from 20 s to 60 s.
// The pyramid is a close packing: a sphere of its inner layers sticks to 4 below and up to 4
// above, so its spins share up to 8 contacts, twice the random bed's that dt = auto allows for
// (core/timestep.hpp, dt_packed_spin): with the dashpots uncapped, at t_c / 14 it came to rest
// at k_n = 1e3 .. 1e7 but not within 200,000 steps at 1e2, so such a packing took
// run.steps_per_contact = 20. With the cap (the default, and bed_system's) it rests at dt = auto
// (t_c / 10) as well.
TEST(Extreme, FrictionalPyramidComesToRestAtTcOverTwentyAndAtAutoDt) {
  for (double spc : {20.0, kDefaultSpc})
    for (double kn : {1e2, 1e3, 1e4, 1e5, 1e6, 1e7}) {
      System s = pyramid(kn, 0.5, spc);
      const std::string what =
          "pyramid, friction 0.5, dt = t_c / " + std::to_string(int(spc)) + ":";
      check_pyramid(s, what.c_str());
    }
}

// A sphere pressed between four frictional planes (+-x, +-y, overlap 1e-5 m each, no gravity),
// spinning about z at 1e-3 rad/s: the four tangential springs and dashpots resist the spin, which
// should decay. For the spin the four contacts act together: I = 0.4 m r^2, stiffness 4 k_t r^2,
// damping 4 eta_t r^2, so w0 = sqrt(10 k_t / m) and z = c_t / sqrt(0.4) (c_t = 1.65 for
// e = 0.01: z = 2.61). Its limit, 2 (sqrt(1 + z^2) - z) = 0.370 of the half-step tangential
// velocity (timestep.hpp, TimestepReport::dt_packed_spin), is t_c / 18.5: dt = auto stops 5 %
// below it (t_c / 10 is beyond it: the spin grew to 0.49 rad/s). Measured before the limit joined
// dt = auto: decays at w0 dt = 0.360 (t_c / 18.5), grows at 0.381 (t_c / 17.5). With the predicted
// velocity (limit sqrt(2 + 4 z^2) - 2 z = 0.19) it grew 260-fold into a slipping limit cycle (0.26
// rad/s) at t_c / 20, t_c / 24 and t_c / 32.
TEST(Extreme, SpinBetweenFourFrictionalWallsDecaysAtAutoDt) {
  const double r = 0.005, k = 1000, overlap = 1e-5;
  System s;
  s.contacts = ContactTable(1, 1, law::make_material(k, 2.0 / 7.0 * k, 0.01, 0.5, true));
  s.gravity = {0, 0, 0};
  for (const Vec3& n : {Vec3{1, 0, 0}, Vec3{-1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, -1, 0}})
    s.walls.planes.push_back({-(r - overlap) * n, n, 0});
  s.pairs.configure(0.2 * r, 0);
  s.particles.add({0, 0, 0}, r, kBedDensity, 0, {}, {0, 0, 1e-3});
  const TimestepChoice c = choose_timestep(s.contacts, {s.particles.mass[0]}, true, 0, kDefaultSpc,
                                           law::Damping::model, s.dashpot, true);
  s.dt = c.dt;
  ASSERT_LT(s.dt, c.report.dt_stable);
  EXPECT_TRUE(c.limited);  // t_c / 10 is beyond the spin limit at e = 0.01
  EXPECT_NEAR(s.dt, kPackedMargin * std::min(c.report.dt_packed, c.report.dt_packed_spin),
              1e-8 * s.dt);
  Stepper<NoCohesion> st;
  st.run(s, uint64_t(100 * c.report.tc_min / s.dt));  // 100 contact times
  EXPECT_LT(norm(s.particles.w[0]), 1e-3) << "the spin grew";
}

// ---- small pan scenes in process ----

struct PanRun {
  std::string guard;                 // empty: no guard tripped
  std::vector<std::string> spilled;  // park_spilled's reports: over the open rim, as run.cpp does
  double omega_ratio = NAN;          // mean particle angular velocity about the pan axis / pan's
  double upper_fraction = NAN;       // fraction of particles in the upper half of the pan plane
  double rim_fraction = NAN;         // fraction within one diameter of the rim wall
  // The same three averaged over the chunks of the spin's second half (a chaotic flow of a few
  // dozen spheres is a poor sample at one instant).
  double mean_omega_ratio = NAN, mean_upper_fraction = NAN, mean_rim_fraction = NAN;
  double max_speed = 0;
  bool finite = true;
  std::vector<std::string> warnings;
};

// Called after every chunk of steps with the state and the scene.
using PanObserver = std::function<void(const System&, const BuiltScene&)>;

// Builds and runs a scene (dry or wet) the way run.cpp does: every `chunk` steps, particles that
// went over the open rim are parked and reported (out.spilled), then the guards are checked;
// measures at the end. The pan frame: body coordinates of the non-spinning tilted frame
// (Rx(beta)^T (x - origin)); parked particles are left out of the measures.
struct PanShape {
  double omega_ratio = 0, upper_fraction = 0, rim_fraction = 0;
};
PanShape pan_shape(const System& s, double pan_diameter) {
  const PanMotion& m = s.walls.meshes[0].motion;
  const Mat3 tilt = tilt_rotation(m.tilt).transposed();
  const ParticleStore& p = s.particles;
  double ratio = 0;
  int upper = 0, rim = 0, live = 0;
  const double R = 0.5 * pan_diameter;
  for (size_t i = 0; i < p.size(); ++i) {
    if (p.parked(i)) continue;
    ++live;
    const Vec3 x = tilt * (p.x[i] - m.origin), v = tilt * p.v[i];
    const double rho2 = x.x * x.x + x.y * x.y;
    ratio += (x.x * v.y - x.y * v.x) / std::max(rho2, 1e-12) / (m.omega != 0 ? m.omega : 1);
    if (x.y > 0) ++upper;
    if (std::sqrt(rho2) > R - 2 * 2 * p.radius[i]) ++rim;
  }
  return {ratio / live, double(upper) / live, double(rim) / live};
}

PanRun run_pan(const std::vector<std::string>& overrides, const PanObserver& observe = {},
               int64_t chunk = 200) {
  const Scene sc = load_scene("", overrides);
  BuiltScene b = build_scene(sc, true);
  System& s = b.system;
  const ScopedThreads threads(sc.run.threads);
  PanRun out;
  out.warnings = b.warnings;
  const GuardLimits limits = guard_limits(sc, b);
  PanShape shape_sum;
  int shape_samples = 0;
  auto drive = [&](auto& st) {
    const int64_t settle_step = std::llround(b.settle_end / s.dt),
                  end_step = std::llround(b.end_time / s.dt);
    st.prime(s);
    while (int64_t(s.step) < end_step) {
      if (int64_t(s.step) == settle_step) set_pan_motion(b, true);
      int64_t target = std::min<int64_t>(end_step, int64_t(s.step) + chunk);
      if (int64_t(s.step) < settle_step) target = std::min(target, settle_step);
      st.run(s, uint64_t(target - int64_t(s.step)));
      for (std::string& r : park_spilled(s, limits)) out.spilled.push_back(std::move(r));
      if (observe) observe(s, b);
      if (s.time >= 0.5 * (b.settle_end + b.end_time)) {
        const PanShape now = pan_shape(s, sc.pan.diameter);
        shape_sum.omega_ratio += now.omega_ratio;
        shape_sum.upper_fraction += now.upper_fraction;
        shape_sum.rim_fraction += now.rim_fraction;
        ++shape_samples;
      }
      const std::string why = check_guards(s, limits);
      if (!why.empty()) {
        out.guard = why;
        return;
      }
    }
  };
  SceneModelReport model;
  with_scene_stepper(sc, b, drive, &model);
  out.warnings.insert(out.warnings.end(), model.warnings.begin(), model.warnings.end());
  const ParticleStore& p = s.particles;
  for (size_t i = 0; i < p.size(); ++i) {
    if (p.parked(i)) continue;
    out.finite = out.finite && isfinite(p.x[i]) && isfinite(p.v[i]) && isfinite(p.w[i]);
    out.max_speed = std::max(out.max_speed, norm(p.v[i]));
  }
  const PanShape end = pan_shape(s, sc.pan.diameter);
  out.omega_ratio = end.omega_ratio;
  out.upper_fraction = end.upper_fraction;
  out.rim_fraction = end.rim_fraction;
  if (shape_samples > 0) {
    out.mean_omega_ratio = shape_sum.omega_ratio / shape_samples;
    out.mean_upper_fraction = shape_sum.upper_fraction / shape_samples;
    out.mean_rim_fraction = shape_sum.rim_fraction / shape_samples;
  }
  return out;
}

std::vector<std::string> small_pan(double rpm, double tilt_deg = 50) {
  // A deep rim (0.14 m): above n_c a particle bouncing up the wall must not leave over the
  // open top, so the test sees what the wall does, not the rim height.
  return {"--pan.diameter=0.28",
          "--pan.rim_height=0.14",
          "--pan.segments=64",
          "--pan.rpm=" + std::to_string(rpm),
          "--pan.gradient_angle=" + std::to_string(tilt_deg),
          "--particles.diameters=0.008",
          "--particles.counts=60",
          "--particles.settle_time=0.3",
          "--run.duration=1.2",
          "--run.threads=1"};
}
// Critical speed n_c = 42.3 sqrt(sin(beta) / D) rpm (model.md sec. 1) = 70 rpm here. At 2.5 n_c
// the charge is carried round with the pan, on the rim wall and all round it; at 0.5 n_c it stays
// in the lower half and cascades. Each measure is averaged over the spin's second half and over
// three placements (particles.seed 1-3): the flow of 60 spheres is chaotic, and one trajectory at
// one instant spread over 0.30-0.66 in the mean angular velocity above n_c (ten seeds, dt =
// t_c / 10). Measured over ten seeds, averaged over the second half: above n_c 0.52 of the pan's
// angular velocity, 79 % on the rim, 43 % in the upper half (dt = t_c / 10; 0.53, 79 %, 44 % at
// t_c / 40 with the dashpots uncapped); below it -0.05 (-0.12), 92 % on the rim, none in the
// upper half.
TEST(Extreme, AboveCriticalSpeedCentrifugesBelowCascades) {
  const double nc = 42.3 * std::sqrt(std::sin(50 * kPi / 180) / 0.28);
  ASSERT_NEAR(nc, 70, 0.5);
  PanShape above, below;
  const int seeds = 3;
  for (int seed = 1; seed <= seeds; ++seed)
    for (const bool fast : {true, false}) {
      std::vector<std::string> o = small_pan((fast ? 2.5 : 0.5) * nc);
      o.push_back("--particles.seed=" + std::to_string(seed));
      const PanRun r = run_pan(o);
      ASSERT_TRUE(r.guard.empty()) << r.guard;
      EXPECT_TRUE(r.spilled.empty()) << "the 140 mm rim holds the charge";
      PanShape& sum = fast ? above : below;
      sum.omega_ratio += r.mean_omega_ratio / seeds;
      sum.rim_fraction += r.mean_rim_fraction / seeds;
      sum.upper_fraction += r.mean_upper_fraction / seeds;
    }
  std::printf(
      "above n_c: omega ratio %.3f, rim %.2f, upper %.2f; below: omega ratio %.3f, rim %.2f, upper "
      "%.2f\n",
      above.omega_ratio, above.rim_fraction, above.upper_fraction, below.omega_ratio,
      below.rim_fraction, below.upper_fraction);
  EXPECT_GT(above.omega_ratio, below.omega_ratio + 0.3);
  EXPECT_GT(above.omega_ratio, 0.35);
  EXPECT_GT(above.rim_fraction, 0.6);
  EXPECT_GT(above.upper_fraction, 0.3);
  EXPECT_LT(below.upper_fraction, 0.15);
  EXPECT_LT(below.omega_ratio, 0.2);
}

// Where the particle centres are relative to the pan mesh, sampled after every chunk: the signed
// distance of each live centre (not parked, below the rim top) to the mesh, taken along the
// normal of the closest triangle (positive on the particle side). The pan's inside is convex, so
// the sign is right also where the closest point lies on an edge or a vertex.
struct WallSide {
  double min_clearance = INFINITY;  // smallest signed distance / radius (< 0: centre behind)
  double max_overlap = 0;           // largest wall overlap r - distance (m)
  int behind_at_end = 0;            // centres behind the wall at the last sample
  size_t samples = 0;
};

PanObserver watch_wall_side(WallSide& w) {
  return [&w](const System& s, const BuiltScene& b) {
    const ParticleStore& p = s.particles;
    const PanPose pose = pan_pose_at(s.walls.meshes[0].motion, s.time);
    const double top = bounding_box(b.mesh->mesh()).hi.z;
    w.behind_at_end = 0;
    ++w.samples;
    for (size_t i = 0; i < p.size(); ++i) {
      const Vec3 xb = pose.to_body(p.x[i]);
      if (p.parked(i) || xb.z > top) continue;
      uint32_t tri = 0;
      const Vec3 q = b.mesh->closest_point(xb, &tri);
      const double sd = dot(xb - q, b.mesh->normal(tri)) >= 0 ? norm(xb - q) : -norm(xb - q);
      w.min_clearance = std::min(w.min_clearance, sd / p.radius[i]);
      w.max_overlap = std::max(w.max_overlap, p.radius[i] - sd);
      if (sd < 0) ++w.behind_at_end;
    }
  };
}

// A dense bed of the smallest spheres (core/timestep.hpp, kPackedModeContacts): 600 dry 2 mm
// spheres settled into a resting 24 mm cup (about 12 layers), at dt = auto = t_c / 10. With the
// dashpots capped (the default) it comes to rest: rms speed 1.0-2.7e-4 m/s over the last 0.06 s,
// about 10 of the 600 spinning faster than 1 rad/s (loose ones on top; the same bed rests at
// t_c / 8 and t_c / 6). Uncapped at the same dt it boils: 3e-3 m/s, 95 % of the spheres spinning
// (the spins' packed-bed limit is then t_c / 13.1, the normal modes' t_c / 10.1; uncapped it rests
// at t_c / 14, 1.5e-4 m/s). Thresholds: rest below 5e-4 m/s with under 5 % spinning, boiling above
// 1.5e-3 m/s with over half spinning.
TEST(Extreme, DenseBedRestsAtAutoDtBoilsUncapped) {
  struct Bed {
    double rms_speed = NAN, spinning = NAN;
    int contacts = 0;
    double dt = 0;
    TimestepReport ts;
  };
  Bed bed[2];
  const std::vector<std::string> scene = {
      "--pan.diameter=0.024",     "--pan.rim_height=0.05",
      "--pan.segments=32",        "--pan.rpm=0",
      "--pan.gradient_angle=0",   "--particles.diameters=0.002",
      "--particles.counts=600",   "--particles.settle_time=0.32",
      "--liquid.water_content=0", "--run.duration=0.06",
      "--run.threads=1"};
  for (int k = 0; k < 2; ++k) {
    std::vector<std::string> o = scene;
    if (k == 1) {
      char dt[40];
      std::snprintf(dt, sizeof dt, "--run.dt=%.17g", bed[0].dt);
      o.insert(o.end(), {dt, "--run.dashpot_cap=false"});
    }
    Bed& out = bed[k];
    {
      const BuiltScene b = build_scene(load_scene("", o), false);
      out.dt = b.system.dt;
      out.ts = b.timestep;
    }
    // Over the last 0.06 s (sampled every 200 steps): the mean rms speed and the mean fraction of
    // spheres spinning faster than 1 rad/s, and the contacts at the end.
    int samples = 0;
    double rms_sum = 0, spinning_sum = 0;
    const PanRun r = run_pan(o, [&](const System& s, const BuiltScene& b) {
      if (s.time < b.settle_end - 1e-12) return;
      const ParticleStore& p = s.particles;
      double v2 = 0;
      int spinning = 0;
      for (size_t i = 0; i < p.size(); ++i) {
        v2 += norm2(p.v[i]);
        if (norm2(p.w[i]) > 1) ++spinning;
      }
      rms_sum += std::sqrt(v2 / double(p.size()));
      spinning_sum += double(spinning) / double(p.size());
      ++samples;
      out.rms_speed = rms_sum / samples;
      out.spinning = spinning_sum / samples;
      out.contacts = 0;
      for (uint8_t st : s.pairs.state) out.contacts += (st & kTouching) ? 1 : 0;
    });
    ASSERT_TRUE(r.guard.empty()) << k << ": " << r.guard;
    ASSERT_TRUE(r.finite);
  }
  const double tc = bed[0].ts.tc_min;
  std::printf(
      "dense bed at t_c / %.2f: capped -> rms speed %.3g m/s, %.3f spinning, %d contacts "
      "(dt_packed = t_c / %.2f, spins t_c / %.2f); uncapped -> %.3g m/s, %.3f spinning, %d "
      "contacts (dt_packed = t_c / %.2f, spins t_c / %.2f)\n",
      tc / bed[0].dt, bed[0].rms_speed, bed[0].spinning, bed[0].contacts, tc / bed[0].ts.dt_packed,
      tc / bed[0].ts.dt_packed_spin, bed[1].rms_speed, bed[1].spinning, bed[1].contacts,
      tc / bed[1].ts.dt_packed, tc / bed[1].ts.dt_packed_spin);
  EXPECT_NEAR(bed[0].dt, tc / kDefaultSpc, 1e-9 * tc);
  EXPECT_LT(bed[0].dt, bed[0].ts.dt_packed);
  EXPECT_LT(bed[0].dt, bed[0].ts.dt_packed_spin);
  EXPECT_GT(bed[1].dt, bed[1].ts.dt_packed_spin);
  EXPECT_LT(bed[1].dt, bed[1].ts.dt_stable);
  EXPECT_LT(bed[0].rms_speed, 5e-4);
  EXPECT_LT(bed[0].spinning, 0.05);
  EXPECT_GT(bed[1].rms_speed, 1.5e-3);
  EXPECT_GT(bed[1].spinning, 0.5);
}

// dt = auto keeps within the packed-bed limits (normal modes and spins), 5 % below the tighter
// one where t_c / run.steps_per_contact is beyond it, with a note saying so; an explicit run.dt
// is taken as given. With the dashpots uncapped: t_c / 14 is within them for e = 0.1 (the spins'
// limit is t_c / 13.1), not for e = 0.05. Capped (the default) the limits are at t_c / 4.1 for
// any e: the default t_c / 10 is within them, t_c / 3 is not.
TEST(Extreme, AutoDtStaysWithinThePackedBedLimit) {
  struct Case {
    bool cap;
    double e, spc;
    bool limited;
  };
  for (const Case& c : {Case{false, 0.1, 14, false}, Case{false, 0.05, 14, true},
                        Case{true, 0.1, kDefaultSpc, false}, Case{true, 0.05, kDefaultSpc, false},
                        Case{true, 0.1, 3, true}}) {
    const double e = c.e;
    SCOPED_TRACE("cap " + std::to_string(c.cap) + ", spc " + std::to_string(c.spc));
    const std::vector<std::string> o = {
        "--contact.restitution=" + std::to_string(e), "--particles.diameters=0.002",
        "--particles.counts=10", "--run.steps_per_contact=" + std::to_string(c.spc),
        std::string("--run.dashpot_cap=") + (c.cap ? "true" : "false")};
    const BuiltScene b = build_scene(load_scene("", o), false);
    const TimestepReport& ts = b.timestep;
    const double limit = std::min(ts.dt_packed, ts.dt_packed_spin), dt = b.system.dt;
    if (c.limited) {
      EXPECT_NEAR(dt, kPackedMargin * limit, 1e-8 * dt) << e;
      EXPECT_LT(dt, ts.tc_min / c.spc) << e;
    } else {
      EXPECT_EQ(dt, ts.tc_min / c.spc) << e;
      EXPECT_LT(dt, limit) << e;
    }
    const bool noted = std::any_of(b.notes.begin(), b.notes.end(), [](const std::string& n) {
      return n.find("packed-bed stability limit") != std::string::npos;
    });
    EXPECT_EQ(noted, c.limited) << e;
    std::vector<std::string> given = o;
    given.push_back("--run.dt=2e-5");
    EXPECT_EQ(build_scene(load_scene("", given), false).system.dt, 2e-5) << e;
  }
}

// Gradient angle 0 (axis vertical: a turntable) and 90 deg (axis horizontal: a drum with one
// closed end): no NaN, no instability, no guard; at 0 deg nothing spills either (at 90 deg a
// sphere may roll out of the open end: GradientNinetyNothingEscapes).
TEST(Extreme, GradientAngleZeroAndNinety) {
  for (double tilt : {0.0, 90.0}) {
    std::vector<std::string> o = small_pan(39, tilt);
    o.insert(o.end(), {"--run.duration=0.4", "--particles.counts=20", "--pan.rim_height=0.14"});
    const PanRun r = run_pan(o);
    EXPECT_TRUE(r.guard.empty()) << "tilt " << tilt << ": " << r.guard;
    if (tilt == 0) {
      EXPECT_TRUE(r.spilled.empty()) << r.spilled.size() << " spilled";
    }
    EXPECT_TRUE(r.finite) << tilt;
  }
}

// Gradient 90 deg (issue 7): 20 spheres of 8 mm in a 140 mm deep drum. Nothing leaves through
// the wall; spheres may leave over the open end, and are then parked and reported as run.cpp
// does (before, this test stopped at the guard's "has left the pan ... above its rim": one
// sphere, id 17, at t = 0.438 s, body frame (-0.044, -0.141, 0.176) m, 36 mm beyond the rim top).
// Why they leave, traced step by step: the fill region is a disc at the closed end (body z 5-13
// mm), so the spheres fall up to 0.27 m across the drum onto the rim (~2 m/s). Sphere 17 lands on
// spheres 7 and 10, which lie nearer the end wall: the contact normals lean 30-53 deg off the pan
// plane and give it 0.65 m/s along the axis (steps 1843-1880, t = 0.212-0.216 s). It then rolls
// along the rim (|w| r within 2 % of |v|; overlap 6.8e-6 m = m g / k, its weight; centre r -
// overlap in front of the facets at every sample) at a constant 0.74 m/s along the axis: nothing
// in the model slows a rolling sphere (no rolling resistance) and gravity has no axial component
// at 90 deg. It rolls off the open end at t = 0.39 s, and would whatever the rim height. By
// t = 0.7 s 5 of the 20 have left that way (9 by 1.3 s). It is the physics of an open horizontal
// drum, not tunnelling: GradientNinetyRollingSphereLeavesOverOpenEnd checks the mechanism
// against its analytic values.
TEST(Extreme, GradientNinetyNothingEscapes) {
  std::vector<std::string> o = small_pan(39, 90);
  o.insert(o.end(), {"--run.duration=0.4", "--particles.counts=20", "--pan.rim_height=0.14"});
  WallSide side;
  const PanRun r = run_pan(o, watch_wall_side(side), 10);
  EXPECT_TRUE(r.guard.empty()) << r.guard;  // nothing through the wall, no NaN, no deep overlap
  EXPECT_TRUE(r.finite);
  // No centre ever behind the wall: the hardest impact, a fall across the drum plus the rim speed,
  // v = sqrt(2 g D) + omega R = 2.34 + 0.57 m/s, overlaps a wall by at most v sqrt(m / k) = 2.4 mm
  // (undamped spring, m* = m = 0.70 g), 60 % of the radius.
  const double m = 2600 * 4.0 / 3.0 * kPi * std::pow(0.004, 3);
  const double v = std::sqrt(2 * 9.81 * 0.28) + 39 * 2 * kPi / 60 * 0.14;
  const double bound = v * std::sqrt(m / 1000);
  ASSERT_GT(side.samples, 100u);
  EXPECT_GT(side.min_clearance, 0);
  EXPECT_LT(side.max_overlap, bound);
  EXPECT_EQ(side.behind_at_end, 0);
  for (const std::string& s : r.spilled) std::printf("%s\n", s.c_str());
  std::printf(
      "90 deg: %zu of 20 left over the open end; min clearance %.3f r, max wall overlap "
      "%.3g m (bound %.3g m)\n",
      r.spilled.size(), side.min_clearance, side.max_overlap, bound);
}

// The mechanism behind GradientNinetyNothingEscapes, against analytic values: a sphere on the rim
// of a resting 90 deg drum, sliding along the axis at v0 without spin, slides until it rolls
// (after t_s = 2 v0 / (7 mu g)), then rolls at 5/7 v0 for good (angular momentum about the
// contact point is conserved while it slips; a rolling sphere feels no friction and the model has
// no rolling resistance), and leaves over the open end when its centre passes the rim top.
TEST(Extreme, GradientNinetyRollingSphereLeavesOverOpenEnd) {
  std::vector<std::string> o = small_pan(0, 90);
  o.insert(o.end(), {"--particles.counts=1", "--particles.settle_time=0", "--run.duration=1"});
  const Scene sc = load_scene("", o);
  BuiltScene b = build_scene(sc, false);
  System& s = b.system;
  const GuardLimits limits = guard_limits(sc, b);
  const PanPose pose = pan_pose_at(s.walls.meshes[0].motion, 0);
  // Body frame: the lowest point of the rim lies along the body direction of gravity (in the pan
  // plane at 90 deg). Centre one radius plus 1e-5 m above the polygon's apothem, 2 cm from the end
  // wall, moving along the axis.
  const double r = 0.004, v0 = 0.5, mu = sc.contact.friction, g = 9.81;
  const Vec3 down = normalized(pose.dir_to_body({0, 0, -1}));
  ASSERT_LT(std::fabs(down.z), 1e-12);
  const double apothem = 0.14 * std::cos(kPi / 64);
  const Vec3 x0 = (apothem - r - 1e-5) * down + Vec3{0, 0, 0.02};
  s.particles.add(pose.to_world(x0), r, sc.particles.density, 0, pose.dir_to_world({0, 0, v0}));
  s.wall_history.resize(1);
  const ScopedThreads threads(1);
  Stepper<NoCohesion> st;
  st.prime(s);
  const double t_slip = 2 * v0 / (7 * mu * g);
  double v_axial = NAN, t_exit = NAN;
  std::vector<std::string> spilled;
  while (s.time < 1 && spilled.empty()) {
    st.run(s, 10);
    const double vz = pose.dir_to_body(s.particles.v[0]).z;
    if (s.time > 2 * t_slip && std::isnan(v_axial)) v_axial = vz;
    if (s.time > 2 * t_slip && pose.to_body(s.particles.x[0]).z < 0.14) {
      // Rolling: constant axial speed, within 1e-4 relative (what the tangential spring's small
      // oscillation after the slip phase leaves: 3e-5 at dt = auto, t_c / 14; 9e-7 at
      // t_c / 20), and no slip.
      EXPECT_NEAR(vz, v_axial, 1e-4 * v0) << "t = " << s.time;
      t_exit = s.time;
    }
    spilled = park_spilled(s, limits);
    ASSERT_EQ(check_guards(s, limits), "");
  }
  // 5/7 v0 to 0.1 %: the slip phase ends within a step or two (dt = t_c / 14 of the wall
  // contact) and the tangential spring stores a little of the momentum.
  EXPECT_NEAR(v_axial, 5.0 / 7.0 * v0, 1e-3 * v0);
  ASSERT_EQ(spilled.size(), 1u);
  // The centre passes the rim top (z = 0.14 m) at t = t_slip + (0.14 - 0.02 - s_slip) / (5/7 v0)
  // with s_slip = (v0 + 5/7 v0) / 2 t_slip; within 1 %: the sampling every 10 steps (1.2 ms,
  // 0.35 %) and the end of the slip phase; parked once it has tipped over the edge.
  const double s_slip = 0.5 * (v0 + 5.0 / 7.0 * v0) * t_slip;
  const double t_top = t_slip + (0.14 - 0.02 - s_slip) / (5.0 / 7.0 * v0);
  EXPECT_NEAR(t_exit, t_top, 0.01 * t_top);
  std::printf(
      "rolling along the 90 deg rim: v %.5f m/s (5/7 v0 = %.5f), last inside at t = %.4f s "
      "(analytic %.4f s)\n",
      v_axial, 5.0 / 7.0 * v0, t_exit, t_top);
}

// The paper's 16:1 size ratio in one bed: 2 x 16 mm, 4 x 8, 12 x 4, 40 x 2 and 600 x 1 mm spheres
// in a generated 70 mm pan, 45 mm deep (32 facets, 50 deg, 39 rpm, k = 1000 N/m), settled for
// 0.12 s and spun for 0.08 s. The t_c of the 1 mm pair (1.0e-4 s) sets dt, so the run is 20,000
// steps whatever the counts; its cost grows with the 1 mm count. The 1 mm spheres gather at the
// low side, where the coarse ones roll down onto them and press them against the bottom and the
// rim (at the end an 8 mm sphere rests on 10 of them; the 16 mm ones end on top of the heap).
// That is the case where a soft spring lets a large sphere push a small one through the wall or
// swallow it (model.md secs. 4-5). 600 rather than 300: with 600 a 16 mm sphere pressed a 1 mm
// one to 0.97 of its radius and another 1 mm sphere came within 0.02 radii of the wall plane;
// with 300 only to 0.46 and 0.54 radii. 5-9 s in Release on one (shared) core.
// Sampled every 14 steps (0.14 ms; squeezing a 1 mm sphere under a 16 mm one lasts ~10 ms).
TEST(Extreme, SizeRatioSixteenNothingTunnelsOrIsSwallowed) {
  const std::vector<std::string> o = {"--pan.diameter=0.07",
                                      "--pan.rim_height=0.045",
                                      "--pan.segments=32",
                                      "--pan.rpm=39",
                                      "--pan.gradient_angle=50",
                                      "--particles.diameters=0.016,0.008,0.004,0.002,0.001",
                                      "--particles.counts=2,4,12,40,600",
                                      "--particles.fill_height=0.04",
                                      "--particles.settle_time=0.12",
                                      "--run.duration=0.08",
                                      "--run.threads=1"};
  const double k = 1000, g = 9.81, omega = 39 * 2 * kPi / 60, rs = 0.0005;
  WallSide side;
  double worst = 0, worst_end = 0;  // overlap / smaller radius, spheres >= 4 mm against smaller
  double v16 = 0, m16 = 0, weight = 0;
  const PanObserver wall = watch_wall_side(side);
  const PanObserver observe = [&](const System& s, const BuiltScene& b) {
    wall(s, b);
    const ParticleStore& p = s.particles;
    worst_end = weight = 0;
    for (size_t i = 0; i < p.size(); ++i) {
      if (p.parked(i)) continue;
      weight += p.mass[i] * g;
      if (p.radius[i] == 0.008) v16 = std::max(v16, norm(p.v[i])), m16 = p.mass[i];
      if (p.radius[i] < 0.002) continue;
      for (size_t j = 0; j < p.size(); ++j) {
        if (p.radius[j] >= p.radius[i] || p.parked(j)) continue;
        const double ratio = (p.radius[i] + p.radius[j] - norm(p.x[i] - p.x[j])) / p.radius[j];
        worst_end = std::max(worst_end, ratio);
        worst = std::max(worst, ratio);
      }
    }
  };
  const PanRun r = run_pan(o, observe, 14);
  EXPECT_TRUE(r.guard.empty()) << r.guard;
  EXPECT_TRUE(r.spilled.empty()) << r.spilled.size() << " spilled";
  EXPECT_TRUE(r.finite);
  ASSERT_GT(side.samples, 1000u);
  // Overlap bound from energy: the deepest squeeze puts the kinetic energy of a 16 mm sphere at its
  // fastest (v16, sampled) into one contact spring (a 1 mm sphere between it and a wall or a
  // second 16 mm sphere: delta <= v16 sqrt(m16 / k)), on top of a static load of at most the whole
  // charge's weight (delta <= W / k). It holds for a pair and for a wall contact.
  const double bound = v16 * std::sqrt(m16 / k) + weight / k;
  EXPECT_LT(worst * rs, bound);
  EXPECT_LT(side.max_overlap, bound);
  // The back side rule pushes a centre back from up to r + backside_margin behind the wall; the
  // bound keeps every 1 mm sphere within that reach (2.2 mm < 5.5 mm), so none can be lost.
  ASSERT_LT(bound, rs + WallMeshOptions{}.backside_margin);
  // At the end every centre is inside, and no small sphere's centre lies inside a larger sphere:
  // the bed is quasi-static, so an overlap is at most the charge's weight plus its centripetal
  // load (omega^2 R / g = 0.06) over k.
  EXPECT_EQ(side.behind_at_end, 0);
  EXPECT_LT(worst_end * rs, weight * (1 + omega * omega * 0.035 / g) / k);
  EXPECT_LT(worst_end, 1);
  std::printf(
      "16:1 bed: min wall clearance %.3f r, max wall overlap %.3g m; worst overlap %.3f x "
      "the smaller radius (bound %.3f), %.3f at the end (static bound %.3f); v16 max %.3f "
      "m/s\n",
      side.min_clearance, side.max_overlap, worst, bound / rs, worst_end,
      weight * (1 + omega * omega * 0.035 / g) / k / rs, v16);
}

// w = 0.5 (V* of every pair far beyond the closures' validity): warned, forces bounded (no guard,
// speeds of the order of the pan's), no NaN.
TEST(Extreme, LargeWaterContentWarnedBoundedFinite) {
  std::vector<std::string> o = small_pan(39);
  o.insert(o.end(),
           {"--particles.diameters=0.008,0.004", "--particles.counts=20,60",
            "--liquid.water_content=0.5", "--particles.settle_time=0.2", "--run.duration=0.3"});
  const PanRun r = run_pan(o);
  bool warned = false;
  for (const auto& w : r.warnings)
    warned = warned || w.find("beyond their validity") != std::string::npos;
  EXPECT_TRUE(warned);
  EXPECT_TRUE(r.guard.empty()) << r.guard;
  EXPECT_TRUE(r.spilled.empty()) << r.spilled.size() << " spilled";
  EXPECT_TRUE(r.finite);
  EXPECT_LT(r.max_speed, 2.0);  // rim speed 0.57 m/s; a free fall across the pan ~1.5 m/s
}

// ---- the accuracy report on a tiny ladder ----

int pelletizer(const std::string& args) {
  const std::string cmd =
      std::string(PELLET_BINARY_DIR) + "/src/pelletizer " + args + " > /dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> f;
  std::string cur;
  bool quoted = false;
  for (char c : line) {
    if (c == '"')
      quoted = !quoted;
    else if (c == ',' && !quoted)
      f.push_back(cur), cur.clear();
    else
      cur += c;
  }
  f.push_back(cur);
  return f;
}

// `pelletizer accuracy` on the quick scene shrunk to 102 particles and 0.05 s, with `options`,
// into `dir`; its accuracy.csv, rows of the header's length only (a failure is reported).
struct AccuracyCsv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  size_t col(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    EXPECT_NE(it, header.end()) << name;
    return std::min(size_t(it - header.begin()), header.size() - 1);
  }
};
AccuracyCsv tiny_accuracy_report(const fs::path& dir, const std::string& options) {
  EXPECT_EQ(pelletizer(std::string("accuracy ") + PELLET_SOURCE_DIR +
                       "/cases/quick.cfg --quiet --out " + dir.string() + " " + options +
                       " --particles.counts=2,10,30,60 --particles.settle_time=0.03 "
                       "--run.duration=0.02"),
            0);
  AccuracyCsv csv;
  std::ifstream in(dir / "accuracy.csv");
  std::string line;
  if (!std::getline(in, line)) {
    ADD_FAILURE() << "no " << (dir / "accuracy.csv").string();
    return csv;
  }
  csv.header = split_csv(line);
  while (std::getline(in, line)) {
    auto f = split_csv(line);
    if (f.size() == csv.header.size())
      csv.rows.push_back(std::move(f));
    else
      ADD_FAILURE() << "row of " << f.size() << " fields: " << line;
  }
  return csv;
}

TEST(Extreme, AccuracyReportOnTinyLadder) {
  const fs::path dir =
      fs::temp_directory_path() / ("pellet_accuracy_" + std::to_string(::getpid()));
  const AccuracyCsv csv =
      tiny_accuracy_report(dir, "--steps 5,10,20 --no-mesh --no-floor --no-bridges");
  ASSERT_FALSE(csv.header.empty());
  const size_t knob = csv.col("knob"), spc = csv.col("steps_per_contact"), wall = csv.col("wall_s"),
               com = csv.col("com_error_m");
  const size_t rel = csv.col("rel_error"), cell = csv.col("cell_speed_rel_error"),
               status = csv.col("status");
  csv.col("max_height_error_m");
  csv.col("energy_error_J");
  std::vector<double> com_err, rest_err, rest_err_old, cell_err, com_err_old;
  for (const auto& f : csv.rows) {
    if (f[knob] == "time step" && f[spc] != "20") com_err.push_back(std::stod(f[com]));
    if (f[knob] == "time step, dashpots uncapped") com_err_old.push_back(std::stod(f[com]));
    if (f[knob] == "restitution e=0.1, dashpots uncapped")
      rest_err_old.push_back(std::stod(f[rel]));
    // Cell speeds: a relative error for each coarser rung, 0 for the reference against itself.
    if (f[knob] == "time step" && f[status] == "ok") cell_err.push_back(std::stod(f[cell]));
    if (f[knob] == "time step" && f[status] == "reference") {
      EXPECT_EQ(std::stod(f[cell]), 0.0);
    }
    if (f[knob] == "restitution e=0.1") rest_err.push_back(std::stod(f[rel]));
    if (f[knob] == "time step") {
      EXPECT_GT(std::stod(f[wall]), 0);
    }
  }
  ASSERT_EQ(com_err.size(), 2u);
  EXPECT_GT(com_err[0], com_err[1]);  // dt = t_c/5 further from the reference than t_c/10
  // The old scheme's rungs against the same reference (the finest rung is not repeated).
  ASSERT_EQ(com_err_old.size(), 2u);
  for (double e : com_err_old) EXPECT_GT(e, 0);
  // With the damping derived for the scheme, the head-on restitution is the law's within 1 %
  // at t_c/10 and t_c/20 (over other onset phases than the derivation's). The dashpot cap does
  // not bind in an isolated collision there: capped and uncapped give the same numbers.
  ASSERT_EQ(rest_err.size(), 3u);
  EXPECT_LT(rest_err[1], 0.01);
  EXPECT_LT(rest_err[2], 0.01);
  ASSERT_EQ(rest_err_old.size(), 3u);
  EXPECT_DOUBLE_EQ(rest_err_old[1], rest_err[1]);
  EXPECT_DOUBLE_EQ(rest_err_old[2], rest_err[2]);
  ASSERT_EQ(cell_err.size(), 2u);
  for (double e : cell_err) {
    EXPECT_GT(e, 0);
    EXPECT_LT(e, 2);  // a relative error of mean speeds, not a blow-up
  }
  ASSERT_TRUE(fs::exists(dir / "accuracy.md"));
  std::ifstream md_in(dir / "accuracy.md");
  const std::string md((std::istreambuf_iterator<char>(md_in)), std::istreambuf_iterator<char>());
  EXPECT_NE(md.find("| cell speed |"), std::string::npos) << "order row";
  EXPECT_NE(md.find("cell-speed err"), std::string::npos) << "table column";
  EXPECT_TRUE(fs::exists(dir / "error_cell_speed.png"));
  // e = 0.1, dashpots capped: the packed-bed limits are at t_c / 4.1, so every rung is within
  // them; the restitution is the law's within 1 % from t_c / 10 on (at t_c / 5 no damping gives
  // it), and without a chaos floor that is the rule.
  EXPECT_NE(md.find("| dt within the packed-bed stability limits (a settled bed beyond them "
                    "rattles or boils) | 5 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("**10**"), std::string::npos) << md;
  fs::remove_all(dir);
}

// The chaos floor is the largest of its perturbed runs' differences from the unperturbed run,
// each run with its own draw (so their differences are not all alike), in every observable.
TEST(Extreme, AccuracyChaosFloorIsTheLargestOfItsRuns) {
  const fs::path dir =
      fs::temp_directory_path() / ("pellet_accuracy_floor_" + std::to_string(::getpid()));
  const AccuracyCsv csv = tiny_accuracy_report(dir, "--steps 10,20 --no-mesh --no-bridges");
  ASSERT_FALSE(csv.header.empty());
  const size_t knob = csv.col("knob"), status = csv.col("status");
  const std::vector<size_t> fields = {csv.col("com_error_m"), csv.col("max_height_error_m"),
                                      csv.col("energy_error_J"), csv.col("cell_speed_rel_error")};
  std::vector<std::vector<double>> runs;
  std::vector<double> floor;
  for (const auto& f : csv.rows) {
    if (f[knob] != "chaos floor run" && f[knob] != "chaos floor") continue;
    ASSERT_EQ(f[status], "ok") << f[knob];
    std::vector<double> v;
    for (size_t c : fields) v.push_back(std::stod(f[c]));
    if (f[knob] == "chaos floor")
      floor = v;
    else
      runs.push_back(v);
  }
  ASSERT_EQ(runs.size(), 3u);
  ASSERT_EQ(floor.size(), fields.size());
  for (size_t c = 0; c < fields.size(); ++c) {
    double largest = 0;
    for (const auto& r : runs) largest = std::max(largest, r[c]);
    EXPECT_EQ(floor[c], largest) << csv.header[fields[c]];
  }
  EXPECT_GT(runs[0][0], 0) << "a perturbed run ended where the unperturbed one did";
  EXPECT_NE(runs[0][0], runs[1][0]) << "two draws gave the same centre-of-mass difference";
  fs::remove_all(dir);
}

// The report's restitution rows measure the scene's own normal law against that law's exact
// restitution (core/clamped_damping.hpp): the clamped law with model.md's damping gives 0.2527
// for e = 0.1, the unclamped one exactly e; against the wrong exact value (e = 0.1 for the
// clamped law) the error would be 150 %. With the damping derived for the scheme at each dt the
// error is within 1 % at every rung, capped or not (the cap does not bind in an isolated
// collision at these rungs: the same numbers). Without a chaos floor or a mesh rung the rule is
// the restitution and the packed-bed limits alone: t_c/10, the coarsest rung (the limits are at
// t_c / 4.1 with the cap).
TEST(Extreme, AccuracyRestitutionIsThatOfTheScenesLaw) {
  for (const bool clamp : {true, false}) {
    SCOPED_TRACE(clamp ? "clamped" : "unclamped");
    const fs::path dir =
        fs::temp_directory_path() /
        ("pellet_accuracy_rest_" + std::to_string(clamp) + "_" + std::to_string(::getpid()));
    const AccuracyCsv csv = tiny_accuracy_report(
        dir, std::string("--steps 10,20,40,160 --no-mesh --no-floor --no-bridges "
                         "--contact.clamp_attractive=") +
                 (clamp ? "true" : "false"));
    ASSERT_FALSE(csv.header.empty());
    const size_t knob = csv.col("knob"), spc = csv.col("steps_per_contact"),
                 rel = csv.col("rel_error");
    std::map<std::string, double> err, err_old;  // steps per contact -> e = 0.1 error
    for (const auto& f : csv.rows) {
      if (f[knob] == "restitution e=0.1") err[f[spc]] = std::stod(f[rel]);
      if (f[knob] == "restitution e=0.1, dashpots uncapped") err_old[f[spc]] = std::stod(f[rel]);
    }
    ASSERT_EQ(err.size(), 4u);
    for (const auto& [rung, e] : err) EXPECT_LT(e, 0.01) << "t_c/" << rung;
    ASSERT_EQ(err_old.size(), 4u);
    for (const auto& [rung, e] : err) EXPECT_DOUBLE_EQ(err_old[rung], e) << "t_c/" << rung;
    std::ifstream md_in(dir / "accuracy.md");
    const std::string md((std::istreambuf_iterator<char>(md_in)), std::istreambuf_iterator<char>());
    EXPECT_NE(md.find(clamp ? "gives 0.2527" : "e = 0.1 gives 0.1;"), std::string::npos) << md;
    if (clamp) {
      EXPECT_NE(md.find("**10**"), std::string::npos) << md;
      EXPECT_NE(md.find("| head-on restitution within 1 % | 10 |"), std::string::npos) << md;
    }
    fs::remove_all(dir);
  }
}

}  // namespace
}  // namespace pellet
