// The damping derived for the discrete scheme (core/discrete_restitution.hpp): the 1-D model of a
// head-on collision is the engine's, and the derived damping gives the engine the law's
// restitution at a coarse dt (the mean over where in a step the contact begins).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/clamped_damping.hpp"
#include "core/discrete_restitution.hpp"
#include "helpers.hpp"

namespace pellet {
namespace {

using testing::make_system;

constexpr double kK = 1000, kDensity = 2600, kV0 = 0.5;

// Two spheres of radius r head-on through the Stepper at h = w0 dt (w0 = sqrt(k / m*)); the
// contact begins `phase` of a step before a step's end. Returns the restitution.
double engine_head_on(const law::PairMaterial& mat, law::DashpotVelocity velocity, double h,
                      double phase, double r = 0.001) {
  System s = make_system(mat, 1.0, 0.2 * r);
  s.dashpot = velocity;
  s.particles.add({-r, 0, 0}, r, kDensity, 0, {0.5 * kV0, 0, 0});
  s.particles.add({r, 0, 0}, r, kDensity, 0, {-0.5 * kV0, 0, 0});
  const double mstar = testing::reduced_mass(s, 0, 1);
  s.dt = h / std::sqrt(mat.kn / mstar);
  // Gap phase v0 dt: the surfaces meet `phase` of a step before the end of the first step.
  s.particles.x[0].x -= 0.5 * phase * kV0 * s.dt;
  s.particles.x[1].x += 0.5 * phase * kV0 * s.dt;
  Stepper<NoCohesion> st;
  st.prime(s);
  bool touched = false;
  for (int it = 0; it < 100000; ++it) {
    st.step(s);
    const bool touching = norm(s.particles.x[0] - s.particles.x[1]) < 2 * r;
    touched = touched || touching;
    if (touched && !touching) break;
  }
  return (s.particles.v[1].x - s.particles.v[0].x) / kV0;
}

// Contact duration of m's law in units of 1 / w0 (w0 t_c).
double w0_tc(const law::PairMaterial& m, law::Damping damping) {
  return material_contact_duration(m, 1.0, damping) * std::sqrt(m.kn / 1.0);
}

// The model's collision is the engine's, phase by phase, for both dashpot velocities, clamped
// and not: to round-off (the engine works in metres and seconds, the model in k = m* = 1; the
// predicted velocity's half kicks are single precision in the engine, PartnerData: 1e-7).
TEST(DiscreteRestitution, ModelIsTheEnginesHeadOn) {
  for (auto velocity : {law::DashpotVelocity::half_step, law::DashpotVelocity::predicted})
    for (bool clamp : {true, false})
      for (double spc : {10.0, 20.0}) {
        const law::PairMaterial mat = law::make_material(kK, 2.0 / 7.0 * kK, 0.1, 0.5, clamp);
        const double h = w0_tc(mat, law::Damping::model) / spc;
        for (double phase : {0.1, 0.37, 0.8}) {
          const double model =
              law::discrete_restitution_at_phase(h, mat.cn, clamp, velocity, phase);
          const double engine = engine_head_on(mat, velocity, h, phase);
          const double tol = velocity == law::DashpotVelocity::half_step ? 1e-9 : 1e-7;
          EXPECT_NEAR(engine, model, tol * model)
              << "spc " << spc << " phase " << phase << " clamp " << clamp;
        }
      }
}

// At t_c/10 and t_c/14 the damping derived for the half-step dashpot gives the engine the law's
// restitution within 1 % as a mean over 24 onset phases (not the derivation's 32), for model.md's
// damping (clamped: 0.2527), exact_clamped (0.1) and e = 0.5; the spread over the phases is
// reported. Without it, e = 0.1 at t_c/10 comes out 10 % low.
TEST(DiscreteRestitution, DerivedDampingGivesTheEngineTheLawsRestitution) {
  const auto velocity = law::DashpotVelocity::half_step;
  for (auto [e, damping] : {std::pair{0.1, law::Damping::model},
                            {0.1, law::Damping::exact_clamped},
                            {0.5, law::Damping::model}})
    for (double spc : {10.0, 14.0}) {
      law::PairMaterial mat = law::make_material(kK, 2.0 / 7.0 * kK, e, 0.5, true, damping);
      const double target = law::law_restitution(mat), h = w0_tc(mat, damping) / spc;
      auto mean_over_phases = [&](const law::PairMaterial& m, double& lo, double& hi) {
        constexpr int kPhases = 24;
        double sum = 0;
        lo = INFINITY, hi = -INFINITY;
        for (int k = 0; k < kPhases; ++k) {
          const double r = engine_head_on(m, velocity, h, (k + 0.3) / kPhases);
          sum += r, lo = std::min(lo, r), hi = std::max(hi, r);
        }
        return sum / kPhases;
      };
      double lo, hi;
      const double raw = mean_over_phases(mat, lo, hi);
      const double c = law::discrete_damping_factor(h, target, true, velocity, mat.cn_law);
      ASSERT_TRUE(std::isfinite(c));
      mat.cn = c;
      mat.cn_sqrt_kn = c * std::sqrt(mat.kn);
      const double derived = mean_over_phases(mat, lo, hi);
      std::printf(
          "e = %g (%s), t_c/%g: law %.4f; law's damping %.4f; derived c = %.4f (law's %.4f) -> "
          "%.4f, over the phases %.4f-%.4f\n",
          e, damping == law::Damping::model ? "model" : "exact_clamped", spc, target, raw, c,
          mat.cn_law, derived, lo, hi);
      EXPECT_NEAR(derived, target, 0.01 * target) << "e " << e << " spc " << spc;
      if (e == 0.1 && damping == law::Damping::model && spc == 10) {
        EXPECT_LT(raw, 0.95 * target);
      }
    }
}

// The same through a scene's tables: a sphere dropped onto a plane wall at t_c/10 of the wall
// contact (m* = m), its damping derived by derive_discrete_damping with the walls.
TEST(DiscreteRestitution, WallContactGetsTheLawsRestitution) {
  const double r = 0.002;
  const law::PairMaterial mat = law::make_material(kK, 2.0 / 7.0 * kK, 0.1, 0.5, true);
  System probe = make_system(mat, 1.0, 0.2 * r);
  probe.particles.add({0, 0, 0}, r, kDensity, 0);
  const double m = probe.particles.mass[0];
  const double tc = material_contact_duration(mat, m, law::Damping::model);
  double sum = 0;
  constexpr int kPhases = 16;
  for (int k = 0; k < kPhases; ++k) {
    System s = make_system(mat, tc / 10, 0.2 * r);
    s.walls.planes.push_back({{0, 0, 0}, {0, 0, 1}, 0});
    const auto lines = derive_discrete_damping(s.contacts, {m}, true, s.dt, s.dashpot);
    ASSERT_EQ(lines.size(), 2u);  // the pair and the wall
    EXPECT_TRUE(lines[1].derived);
    EXPECT_EQ(lines[1].name, "type 0 - wall 0");
    const double phase = (k + 0.5) / kPhases;
    s.particles.add({0, 0, r + phase * kV0 * s.dt}, r, kDensity, 0, {0, 0, -kV0});
    Stepper<NoCohesion> st;
    st.prime(s);
    bool touched = false;
    for (int it = 0; it < 100000; ++it) {
      st.step(s);
      const bool touching = s.particles.x[0].z < r;
      touched = touched || touching;
      if (touched && !touching) break;
    }
    sum += s.particles.v[0].z / kV0;
  }
  const double target = law::law_restitution(mat);
  EXPECT_NEAR(sum / kPhases, target, 0.01 * target);
}

// The derived damping tends to the law's as dt shrinks (the scheme converges): within 1 % at
// t_c/160, and closer at each finer rung.
TEST(DiscreteRestitution, DerivedDampingTendsToTheLawsWithDt) {
  const law::PairMaterial mat = law::make_material(kK, 2.0 / 7.0 * kK, 0.1, 0.5, true);
  const double target = law::law_restitution(mat);
  double prev = INFINITY;
  for (double spc : {10.0, 20.0, 40.0, 80.0, 160.0}) {
    const double h = w0_tc(mat, law::Damping::model) / spc;
    const double c =
        law::discrete_damping_factor(h, target, true, law::DashpotVelocity::half_step, mat.cn_law);
    const double dev = std::fabs(c / mat.cn_law - 1);
    EXPECT_LT(dev, prev) << spc;
    prev = dev;
  }
  EXPECT_LT(prev, 0.01);
}

// Where no damping can give the target (a dt far too coarse), NaN, and the tables keep the law's.
TEST(DiscreteRestitution, NoDampingFoundKeepsTheLaws) {
  const law::PairMaterial mat = law::make_material(kK, 2.0 / 7.0 * kK, 0.1, 0.5, true);
  EXPECT_TRUE(std::isnan(law::discrete_damping_factor(
      3.0, law::law_restitution(mat), true, law::DashpotVelocity::half_step, mat.cn_law)));
  ContactTable t(1, 0, mat);
  const double m = 1e-5, dt = 3.0 / std::sqrt(kK / (m / 2));
  const auto lines = derive_discrete_damping(t, {m}, false, dt, law::DashpotVelocity::half_step);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_FALSE(lines[0].derived);
  EXPECT_EQ(t.pair(0, 0).cn, mat.cn_law);
}

}  // namespace
}  // namespace pellet
