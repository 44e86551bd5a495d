// Binary collisions against the analytic linear spring-dashpot solution (model.md section 2):
// restitution e and contact duration t_c = pi / sqrt(k/m* - (eta/2m*)^2), head-on and
// oblique (sticking and sliding friction) impacts.
#include <gtest/gtest.h>

#include <cmath>

#include "core/timestep.hpp"
#include "helpers.hpp"

namespace pellet {
namespace {

using testing::make_system;
using testing::reduced_mass;

struct CollisionResult {
  double restitution, duration;
};

// Two spheres approaching head-on along x at relative speed v0; returns the measured
// restitution and the time the surfaces overlapped.
CollisionResult head_on(double ra, double rb, double e, bool clamp, double steps_per_contact) {
  const double k = 1000, density = 2600, v0 = 0.5;
  law::PairMaterial mat = law::make_material(k, 2.0 / 7.0 * k, e, 0.5, clamp);
  System s = make_system(mat, 1.0, 0.2 * std::min(ra, rb));
  s.particles.add({-ra - 1e-5, 0, 0}, ra, density, 0, {0.5 * v0, 0, 0});
  s.particles.add({rb + 1e-5, 0, 0}, rb, density, 0, {-0.5 * v0, 0, 0});
  const double mstar = reduced_mass(s, 0, 1);
  const double eta = mat.cn * std::sqrt(mstar * k);
  const double tc = law::contact_duration(k, mstar, eta);
  s.dt = tc / steps_per_contact;
  // The damping derived for the discrete scheme at dt, as scenes do (one type of mass 2 m*).
  testing::derive_damping(s, {2 * mstar}, false);
  Stepper<NoCohesion> st;
  double t_first = -1, t_last = -1;
  auto touching = [&] { return norm(s.particles.x[0] - s.particles.x[1]) < ra + rb; };
  // Interpolate the crossing times linearly between steps for the duration measurement.
  auto gap = [&] { return norm(s.particles.x[0] - s.particles.x[1]) - ra - rb; };
  double g_prev = gap();
  st.prime(s);
  for (int it = 0; it < 100000; ++it) {
    const bool was = touching();
    st.step(s);
    const double g = gap();
    if (!was && touching()) t_first = s.time - s.dt * g / (g - g_prev);
    if (was && !touching()) {
      t_last = s.time - s.dt * g / (g - g_prev);
      break;
    }
    g_prev = g;
  }
  const double v_after = s.particles.v[1].x - s.particles.v[0].x;
  return {v_after / v0, t_last - t_first};
}

class HeadOn : public ::testing::TestWithParam<double> {};

TEST_P(HeadOn, RestitutionAndDurationMatchAnalytic) {
  const double e = GetParam();
  for (auto [ra, rb] : {std::pair{0.002, 0.002}, std::pair{0.008, 0.0005}}) {
    const double k = 1000, density = 2600;
    const double ma = density * 4.0 / 3.0 * law::kPi * ra * ra * ra;
    const double mb = density * 4.0 / 3.0 * law::kPi * rb * rb * rb;
    const double mstar = ma * mb / (ma + mb);
    const double tc =
        law::contact_duration(k, mstar, law::damping_factor(e) * std::sqrt(mstar * k));
    // Without clamping the linear spring-dashpot has exactly restitution e and duration t_c.
    // The unclamped dashpot force jumps to zero when the surfaces part, between two steps:
    // an O(dt / t_c) error that depends on where in the step that happens (about +-2 % of e at
    // 100 steps per contact for e = 0.1), hence 400 steps here. The clamped law the scenes use
    // ends at zero force and does not have this error (HeadOnClamped below, 200 steps).
    const CollisionResult r = head_on(ra, rb, e, /*clamp=*/false, 400);
    EXPECT_NEAR(r.restitution, e, 0.01 * e) << "ra=" << ra << " rb=" << rb;
    EXPECT_NEAR(r.duration, tc, 0.02 * tc) << "ra=" << ra << " rb=" << rb;
  }
}

INSTANTIATE_TEST_SUITE_P(Restitution, HeadOn, ::testing::Values(0.1, 0.5, 0.9));

// With the dashpot clamped (no attraction at the end of contact) the bodies separate once the
// total normal force reaches zero; compare with an independent fine RK4 integration of
// m* x'' = -max(k x + eta x', 0), x = overlap.
TEST(HeadOnClamped, MatchesIndependentIntegration) {
  const double r = 0.001, k = 1000, density = 2600, v0 = 0.5;
  for (double e : {0.1, 0.5}) {
    const double m = density * 4.0 / 3.0 * law::kPi * r * r * r, mstar = m / 2;
    const double eta = law::damping_factor(e) * std::sqrt(mstar * k);
    // RK4 on (x, u) with u = dx/dt, starting at contact with u = v0; stop when x < 0.
    double x = 0, u = v0;
    const double h = law::contact_duration(k, mstar, eta) / 2e5;
    auto acc = [&](double xx, double uu) { return -std::max(k * xx + eta * uu, 0.0) / mstar; };
    for (int it = 0; it < 10000000; ++it) {
      const double k1x = u, k1u = acc(x, u);
      const double k2x = u + 0.5 * h * k1u, k2u = acc(x + 0.5 * h * k1x, u + 0.5 * h * k1u);
      const double k3x = u + 0.5 * h * k2u, k3u = acc(x + 0.5 * h * k2x, u + 0.5 * h * k2u);
      const double k4x = u + h * k3u, k4u = acc(x + h * k3x, u + h * k3u);
      x += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
      u += h / 6 * (k1u + 2 * k2u + 2 * k3u + k4u);
      if (x < 0) break;
    }
    const double e_ref = -u / v0;
    const CollisionResult res = head_on(r, r, e, /*clamp=*/true, 200);
    EXPECT_NEAR(res.restitution, e_ref, 0.01 * e_ref) << "e=" << e;
    EXPECT_GT(res.restitution, e) << "clamping can only raise the restitution";
  }
}

// A sphere hits an analytic plane obliquely. Contact point velocity u = v_t + w x (-R n).
struct Oblique {
  double vt_after, w_after, vn_after;
};
Oblique oblique_on_plane(double vn, double vt, double mu, double e, bool clamp) {
  const double r = 0.002, k = 1000, density = 2600;
  law::PairMaterial mat = law::make_material(k, 2.0 / 7.0 * k, e, mu, clamp);
  System s = make_system(mat, 1.0, 0.2 * r);
  s.walls.planes.push_back({{0, 0, 0}, {0, 0, 1}, 0});
  s.particles.add({0, 0, r + 1e-6}, r, density, 0, {vt, 0, -vn});
  const double m = s.particles.mass[0];
  s.dt = law::contact_duration(k, m, mat.cn * std::sqrt(m * k)) / 400;
  Stepper<NoCohesion> st;
  st.prime(s);
  bool touched = false;
  for (int it = 0; it < 100000; ++it) {
    st.step(s);
    const bool touching = s.particles.x[0].z < r;
    if (touching) touched = true;
    if (touched && !touching) break;
  }
  return {s.particles.v[0].x, s.particles.w[0].y, s.particles.v[0].z};
}

TEST(ObliqueImpact, SlidingTangentialImpulseIsMuTimesNormalImpulse) {
  // Clamped normal force: Coulomb's bound mu F_n then holds over the whole contact, so the
  // impulses obey J_t = mu J_n exactly (an attractive dashpot tail would carry no friction).
  const double r = 0.002, mu = 0.3, e = 0.5, vn = 0.5, vt = 2.0;  // slides throughout
  const Oblique o = oblique_on_plane(vn, vt, mu, e, /*clamp=*/true);
  const double jn = o.vn_after + vn;  // normal impulse / m
  const double jt = vt - o.vt_after;  // tangential impulse / m
  EXPECT_GT(jn, (1 + e) * vn);        // clamping raises the rebound a little
  EXPECT_NEAR(jt, mu * jn, 1e-3 * mu * jn);
  // Spin from the friction torque: I w = R m jt, I = 2/5 m R^2 -> w = 5 jt / (2 R),
  // about +y for motion along +x on a floor (rolling direction).
  EXPECT_NEAR(o.w_after, 2.5 * jt / r, 1e-3 * 2.5 * jt / r);
}

TEST(ObliqueImpact, StickingFollowsTangentialOscillator) {
  // Sticking (large mu): the contact point velocity u obeys m_t u' = -k_t xi - eta_t u, a
  // damped oscillator with 1/m_t = 1/m + R^2/I = 7/(2m). With the clamped normal force,
  // friction acts until the normal force k x + eta x' first reaches zero, at
  // w_d t* = pi - atan(2 z sqrt(1 - z^2) / (1 - 2 z^2)) (z = normal damping ratio).
  const double r = 0.002, k = 1000, density = 2600, e = 0.5, vn = 0.5, vt = 0.05;
  const Oblique o = oblique_on_plane(vn, vt, 100.0, e, /*clamp=*/true);
  const double m = density * 4.0 / 3.0 * law::kPi * r * r * r;
  const double kt = 2.0 / 7.0 * k, mt = 2.0 / 7.0 * m;
  const double eta_n = law::damping_factor(e) * std::sqrt(m * k);
  const double eta_t = law::damping_factor(e) * std::sqrt(m * kt);
  const double wn = std::sqrt(k / m), zn = eta_n / (2 * std::sqrt(k * m));
  const double wdn = wn * std::sqrt(1 - zn * zn);
  const double t_end =
      (law::kPi - std::atan(2 * zn * std::sqrt(1 - zn * zn) / (1 - 2 * zn * zn))) / wdn;
  const double w0 = std::sqrt(kt / mt), zeta = eta_t / (2 * std::sqrt(kt * mt));
  const double wd = w0 * std::sqrt(1 - zeta * zeta);
  const double u_end = vt * std::exp(-zeta * w0 * t_end) *
                       (std::cos(wd * t_end) - zeta * w0 / wd * std::sin(wd * t_end));
  const double jt = mt * (vt - u_end) / m;  // tangential impulse / m
  EXPECT_NEAR(vt - o.vt_after, jt, 0.01 * std::fabs(jt));
  EXPECT_NEAR(o.w_after, 2.5 * jt / r, 0.01 * std::fabs(2.5 * jt / r));
  // The contact point velocity reverses: the tangential spring gives it back.
  EXPECT_LT(o.vt_after - r * o.w_after, 0.0);
}

}  // namespace
}  // namespace pellet

namespace pellet {
namespace {
// The start-up note's figure: the clamped law's restitution computed by clamped_restitution
// agrees with the engine's clamped collision (an independent integration of the same ODE).
TEST(HeadOnClamped, StartupEstimateMatchesEngine) {
  for (double e : {0.1, 0.5, 0.9}) {
    const double est = clamped_restitution(e);
    const CollisionResult res = head_on(0.001, 0.001, e, /*clamp=*/true, 200);
    EXPECT_NEAR(est, res.restitution, 0.005 * est) << "e=" << e;
    EXPECT_GE(est, e - 1e-9);
  }
}

// The stepper's base laws are a template parameter (law::BaseLaws): a normal law of the test's
// own, Hertz's F = K delta^(3/2) without damping (K = k_n / sqrt(delta_ref)), composed with the
// default tangential law. A head-on collision then keeps its energy (e = 1) and lasts Hertz's
// t_c = 2 (delta_max / v0) int_0^1 dx / sqrt(1 - x^(5/2)) = 2.9432 delta_max / v0, with
// delta_max = (5 m* v0^2 / (4 K))^(2/5) (Johnson 1985, sec. 11.4): a law the linear one is not.
constexpr double kHertzDeltaRef = 1e-5;  // m
struct UndampedHertz {
  using Params = law::LinearNormal;
  static constexpr int history = 0;
  static constexpr double reach = 0;
  static double force(const Params& m, double, double, double delta, const law::ContactOnset&,
                      const law::DashpotCap&) {
    return m.kn * delta * std::sqrt(delta / kHertzDeltaRef);
  }
};

TEST(BaseLaws, AHertzNormalLawComposedIntoTheStepperGivesHertzsContactTime) {
  const double r = 0.001, kn = 1000, density = 2600, v0 = 0.5;
  law::PairMaterial mat = law::make_material(kn, 2.0 / 7.0 * kn, 0.1, 0.5);
  System s = make_system(mat, 1.0, 0.2 * r);
  s.particles.add({-r - 1e-6, 0, 0}, r, density, 0, {0.5 * v0, 0, 0});
  s.particles.add({r + 1e-6, 0, 0}, r, density, 0, {-0.5 * v0, 0, 0});
  const double mstar = reduced_mass(s, 0, 1), K = kn / std::sqrt(kHertzDeltaRef);
  const double delta_max = std::pow(5 * mstar * v0 * v0 / (4 * K), 0.4);
  const double tc = 2.9432 * delta_max / v0;
  // The integral's 1.4716 by the midpoint rule, with x = 1 - u^2 (which removes the
  // singularity at x = 1).
  double integral = 0;
  const int m = 200000;
  for (int k = 0; k < m; ++k) {
    const double u = (k + 0.5) / m, x = 1 - u * u;
    integral += 2 * u / std::sqrt(1 - std::pow(x, 2.5)) / m;
  }
  EXPECT_NEAR(2 * integral, 2.9432, 1e-3);
  s.dt = tc / 400;
  Stepper<NoCohesion, NoRolling, law::BaseLaws<UndampedHertz, law::CoulombSpring>> st;
  auto gap = [&] { return norm(s.particles.x[0] - s.particles.x[1]) - 2 * r; };
  double g_prev = gap(), t_first = -1, t_last = -1, deepest = 0;
  st.prime(s);
  for (int it = 0; it < 100000 && t_last < 0; ++it) {
    st.step(s);
    const double g = gap();
    deepest = std::max(deepest, -g);
    if (g_prev >= 0 && g < 0) t_first = s.time - s.dt * g / (g - g_prev);
    if (g_prev < 0 && g >= 0) t_last = s.time - s.dt * g / (g - g_prev);
    g_prev = g;
  }
  ASSERT_GT(t_first, 0);
  ASSERT_GT(t_last, t_first);
  const double v_after = s.particles.v[1].x - s.particles.v[0].x;
  EXPECT_NEAR(v_after / v0, 1.0, 1e-3);               // undamped: the energy comes back
  EXPECT_NEAR(t_last - t_first, tc, 0.01 * tc);       // Hertz's duration, not the linear one
  EXPECT_NEAR(deepest, delta_max, 0.01 * delta_max);  // and its deepest overlap
  const double tc_linear = law::kPi * std::sqrt(mstar / kn);
  EXPECT_GT(std::fabs(tc - tc_linear), 0.1 * tc) << "the two laws must be told apart";
}

}  // namespace
}  // namespace pellet
