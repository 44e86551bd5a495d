// contact.damping = exact_clamped (core/clamped_damping.hpp): the clamped law's closed-form
// restitution e(z) and contact duration against an independent RK4 integration of the two-body
// impact, the inverse z(e), a head-on collision through the Stepper, and the stability limits
// of timestep.hpp against the Stepper itself (one contact, a spin mode of four contacts, and
// normal modes that 2 and 4 contacts share: walls, and a fine caged by coarse spheres).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/clamped_damping.hpp"
#include "core/timestep.hpp"
#include "helpers.hpp"

namespace pellet {
namespace {

using testing::make_system;

struct Impact {
  double restitution, duration;  // -(relative velocity after) / before; time to zero force (s)
};

// Two bodies (masses m1, m2, positions along x) meet at relative speed v0 with the clamped
// force max(k d + eta d', 0), d = overlap; RK4 on the four states with a fine fixed step until
// the bodies part. The end of the force (its zero crossing) is located by linear interpolation
// between steps. Nothing of clamped_damping is used.
Impact rk4_two_body(double m1, double m2, double k, double eta, double v0) {
  double x1 = 0, x2 = 0, v1 = 0.5 * v0, v2 = -0.5 * v0;           // overlap d = x1 - x2 >= 0
  auto force = [&](double a1, double a2, double u1, double u2) {  // on body 2, along +x
    return std::max(k * (a1 - a2) + eta * (u1 - u2), 0.0);
  };
  const double w0 = std::sqrt(k * (m1 + m2) / (m1 * m2));
  const double h = 1e-5 / w0;
  double t = 0, t_end = -1, f_prev = force(x1, x2, v1, v2);
  for (int it = 0; it < 100000000; ++it) {
    auto rhs = [&](const double* y, double* dy) {
      const double f = force(y[0], y[1], y[2], y[3]);
      dy[0] = y[2], dy[1] = y[3], dy[2] = -f / m1, dy[3] = f / m2;
    };
    double y[4] = {x1, x2, v1, v2}, k1[4], k2[4], k3[4], k4[4], tmp[4];
    rhs(y, k1);
    for (int q = 0; q < 4; ++q) tmp[q] = y[q] + 0.5 * h * k1[q];
    rhs(tmp, k2);
    for (int q = 0; q < 4; ++q) tmp[q] = y[q] + 0.5 * h * k2[q];
    rhs(tmp, k3);
    for (int q = 0; q < 4; ++q) tmp[q] = y[q] + h * k3[q];
    rhs(tmp, k4);
    x1 += h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0]);
    x2 += h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1]);
    v1 += h / 6 * (k1[2] + 2 * k2[2] + 2 * k3[2] + k4[2]);
    v2 += h / 6 * (k1[3] + 2 * k2[3] + 2 * k3[3] + k4[3]);
    t += h;
    // Unclamped value of the force: its sign change marks the end of the contact.
    const double f = k * (x1 - x2) + eta * (v1 - v2);
    if (t_end < 0 && f <= 0) t_end = t - h * f / (f - f_prev);
    f_prev = f;
    if (x1 - x2 < 0) break;
  }
  return {(v2 - v1) / v0, t_end};
}

// The closed form e(z) = exp(-2 z G(z)) and t* = 2 G(z) / w0 against the RK4 impact, under-,
// critically and overdamped, for unequal masses (only m* = m1 m2 / (m1 + m2) may matter).
TEST(ClampedDamping, ClosedFormMatchesIndependentRK4) {
  const double k = 1000, m1 = 3e-5, m2 = 1e-5, mstar = m1 * m2 / (m1 + m2), v0 = 0.5;
  for (double z : {0.0, 0.05, 0.2553, 0.5912, 0.9, 0.999, 1.0, 1.001, 1.2432, 2.0, 4.807}) {
    const double eta = 2 * z * std::sqrt(k * mstar);
    const Impact ref = rk4_two_body(m1, m2, k, eta, v0);
    const double e = law::clamped_restitution_of_ratio(z);
    EXPECT_NEAR(e, ref.restitution, 1e-6 * ref.restitution) << "z=" << z;
    EXPECT_NEAR(law::clamped_contact_duration(k, mstar, eta), ref.duration, 1e-5 * ref.duration)
        << "z=" << z;
  }
  EXPECT_DOUBLE_EQ(law::clamped_contact_time(0), law::kPi);
  EXPECT_DOUBLE_EQ(law::clamped_contact_time(1), 2.0);
  EXPECT_NEAR(law::clamped_restitution_of_ratio(1), std::exp(-2.0), 1e-15);
  // model.md's factor for e = 0.1, clamped: the start-up note's 0.253 (clamped_restitution is
  // this closed form; HeadOnClamped in test_collision.cpp checks it against the engine).
  const double z_model = 0.5 * law::damping_factor(0.1);
  EXPECT_NEAR(law::clamped_restitution_of_ratio(z_model), 0.2527, 1e-4);
}

// Smooth through z = 1 (acos and acosh branches meet) and monotone: the inverse is well posed.
TEST(ClampedDamping, ContinuousAndMonotone) {
  for (double d : {1e-3, 1e-6, 1e-9, 1e-12}) {
    // G = 1 -+ d / 3 + 2 d^2 / 15 + O(d^3) on either side (series of a / sin a, u / sinh u).
    EXPECT_NEAR(law::clamped_time_factor(1 - d), 1 + d / 3 + 2 * d * d / 15, d * d * d + 4e-16);
    EXPECT_NEAR(law::clamped_time_factor(1 + d), 1 - d / 3 + 2 * d * d / 15, d * d * d + 4e-16);
  }
  double prev = 1.0;
  for (double z = 1e-3; z < 100; z *= 1.01) {
    const double e = law::clamped_restitution_of_ratio(z);
    EXPECT_LT(e, prev) << "z=" << z;
    prev = e;
  }
  EXPECT_NEAR(law::clamped_restitution_of_ratio(1e4) * 4e8, 1.0, 0.01);  // ~ 1 / (4 z^2)
}

TEST(ClampedDamping, InverseRoundTrip) {
  for (double e : {0.01, 0.1, 0.5, 0.9, 1.0}) {
    const double z = law::clamped_damping_ratio(e);
    EXPECT_NEAR(law::clamped_restitution_of_ratio(z), e, 1e-12 * e) << "e=" << e;
    EXPECT_DOUBLE_EQ(law::clamped_damping_factor(e), 2 * z);
    // Always more damping than model.md's factor, which is exact only without the clamp.
    if (e < 1) {
      EXPECT_GT(z, 0.5 * law::damping_factor(e)) << "e=" << e;
    }
  }
  EXPECT_EQ(law::clamped_damping_ratio(1.0), 0.0);
  EXPECT_NEAR(law::clamped_damping_ratio(0.1), 1.24319, 1e-5);  // overdamped
  EXPECT_NEAR(law::clamped_damping_ratio(0.5), 0.255276, 1e-6);
  EXPECT_NEAR(law::clamped_damping_ratio(0.01), 4.80694, 1e-5);
  EXPECT_THROW(law::clamped_damping_ratio(0.0), std::invalid_argument);
  EXPECT_THROW(law::clamped_damping_ratio(1.5), std::invalid_argument);
  EXPECT_THROW(law::make_material(1000, 300, 0.1, 0.5, false, law::Damping::exact_clamped),
               std::invalid_argument);
}

// The time-step analysis of an exact_clamped table: the clamped contact's duration (finite
// although overdamped) and the stability limit of the larger damping.
TEST(ClampedDamping, TimestepAnalysisUsesClampedDuration) {
  const double k = 1000, m = 1e-5;
  for (double e : {0.1, 0.5}) {
    const law::PairMaterial mat =
        law::make_material(k, 2.0 / 7.0 * k, e, 0.5, true, law::Damping::exact_clamped);
    const TimestepReport ts =
        analyse_timestep(ContactTable(1, 1, mat), {m}, false, law::Damping::exact_clamped);
    const double mstar = m / 2, w0 = std::sqrt(k / mstar), z = law::clamped_damping_ratio(e);
    EXPECT_NEAR(ts.tc_min, law::clamped_contact_time(z) / w0, 1e-12 * ts.tc_min) << e;
    // Half-step dashpot: the root of h^2 + 4 h z = 4; the packed-bed limit the root of
    // n (h^2 + 4 h z) = 4 in h = w0 dt, n = 4 contacts. Predicted: 8 h z for 4 h z.
    for (auto [velocity, b] : {std::pair{law::DashpotVelocity::half_step, 4.0},
                               std::pair{law::DashpotVelocity::predicted, 8.0}}) {
      const TimestepReport tv = analyse_timestep(ContactTable(1, 1, mat), {m}, false,
                                                 law::Damping::exact_clamped, velocity);
      const double st_n = (-b * z + std::sqrt(b * b * z * z + 16)) / 2 / w0;
      EXPECT_NEAR(tv.dt_stable, st_n, 1e-12 * st_n) << e << " " << b;
      const double n = kPackedModeContacts, h = (-b * z + std::sqrt(b * b * z * z + 16 / n)) / 2;
      EXPECT_NEAR(tv.dt_packed, h / w0, 1e-12 * tv.dt_packed) << e << " " << b;
      EXPECT_LT(tv.dt_packed, 0.6 * tv.dt_stable) << e << " " << b;
    }
    // Model damping: model.md's t_c, unchanged.
    const law::PairMaterial mm = law::make_material(k, 2.0 / 7.0 * k, e, 0.5, true);
    const TimestepReport tm = analyse_timestep(ContactTable(1, 1, mm), {m}, false);
    EXPECT_NEAR(tm.tc_min, law::contact_duration(k, mstar, mm.cn * std::sqrt(mstar * k)),
                1e-12 * tm.tc_min);
  }
}

// A head-on collision through the engine with exact_clamped at t_c / 50 (t_c from the analysis),
// the damping derived for the discrete scheme as scenes do: the measured restitution is the
// requested e within 1 %.
TEST(ClampedDamping, EngineHeadOnGivesRequestedRestitution) {
  const double k = 1000, density = 2600, v0 = 0.5;
  for (double e : {0.01, 0.1, 0.5, 0.9}) {
    for (auto [ra, rb] : {std::pair{0.001, 0.001}, std::pair{0.008, 0.0005}}) {
      const law::PairMaterial mat =
          law::make_material(k, 2.0 / 7.0 * k, e, 0.5, true, law::Damping::exact_clamped);
      System s = make_system(mat, 1.0, 0.2 * std::min(ra, rb));
      // Touching now; moved apart below so that they meet 0.63 of the way into a step.
      s.particles.add({-ra, 0, 0}, ra, density, 0, {0.5 * v0, 0, 0});
      s.particles.add({rb, 0, 0}, rb, density, 0, {-0.5 * v0, 0, 0});
      const double mstar = testing::reduced_mass(s, 0, 1);
      // One type of mass 2 m*: the analysis' pair has this pair's reduced mass.
      const TimestepReport ts =
          analyse_timestep(s.contacts, {mstar * 2}, false, law::Damping::exact_clamped);
      s.dt = ts.tc_min / 50;
      ASSERT_LT(s.dt, ts.dt_stable);
      testing::derive_damping(s, {mstar * 2}, false);  // as scenes do
      s.particles.x[0].x -= 0.5 * 0.63 * v0 * s.dt;
      s.particles.x[1].x += 0.5 * 0.63 * v0 * s.dt;
      Stepper<NoCohesion> st;
      st.prime(s);
      bool touched = false;
      for (int it = 0; it < 100000; ++it) {
        st.step(s);
        const bool touching = norm(s.particles.x[0] - s.particles.x[1]) < ra + rb;
        touched = touched || touching;
        if (touched && !touching) break;
      }
      const double measured = (s.particles.v[1].x - s.particles.v[0].x) / v0;
      std::printf("exact_clamped e = %g, radii %g / %g m, t_c / 50: measured %.5f\n", e, ra, rb,
                  measured);
      EXPECT_NEAR(measured, e, 0.01 * e) << "e=" << e << " ra=" << ra << " rb=" << rb;
    }
  }
}

// ---- stability limits against the Stepper ----

// A sphere resting on a plane under gravity (unclamped law, so the contact stays linear),
// perturbed normally (tangential = false: by 1e-5 of the static overlap) or tangentially
// (contact point velocity 1e-6 m/s, no slip); returns the largest deviation over 400 steps at
// dt = factor * limit, relative to the perturbation, and the deviation at the end.
// The tangential check keeps k_t = (2/7) 1000 N/m but holds the sphere with a normal spring ten
// times softer: the sticking spring's limit (w0 dt < 0.770 for e = 0.1) is now above the normal
// contact's (0.732, or 0.387 with exact_clamped, at w0 = sqrt(k_n / m) = sqrt(k_t / m_t)), whose
// round-off would otherwise grow first; k_n / 10 puts the normal mode at w0 dt <= 0.26.
struct Growth {
  double max_rel, end_rel;
};
// Primes s, runs 400 steps and tracks deviation() (relative to the perturbation).
template <class Deviation>
Growth track_growth(System& s, Deviation deviation) {
  Stepper<NoCohesion> st;
  st.prime(s);
  Growth gr{0, 0};
  for (int it = 0; it < 400; ++it) {
    st.step(s);
    gr.max_rel = std::max(gr.max_rel, deviation());
  }
  gr.end_rel = deviation();
  return gr;
}
Growth resting_sphere(double e, law::Damping damping, bool tangential, double factor,
                      law::DashpotVelocity velocity = law::DashpotVelocity::half_step) {
  const double r = 0.001, kt = 2000.0 / 7.0, k = tangential ? 100 : 1000, density = 2600, g = 9.81;
  law::PairMaterial mat = law::make_material(k, kt, e, 1e6, true, damping);
  mat.clamp_attractive = false;  // the same eta, linear law
  System s = make_system(mat, 1.0, 0.2 * r);
  s.dashpot = velocity;
  s.gravity = {0, 0, -g};
  s.walls.planes.push_back({{0, 0, 0}, {0, 0, 1}, 0});
  s.particles.add({0, 0, r}, r, density, 0);
  const double m = s.particles.mass[0], d_eq = m * g / k;
  s.particles.x[0].z = r - d_eq;
  const double eta_n = mat.cn * std::sqrt(m * k), eta_t = mat.ct * std::sqrt(m * mat.kt);
  const double limit = tangential ? stable_dt_spring(mat.kt, 2.0 / 7.0 * m, eta_t)
                                  : stable_dt(k, m, eta_n, velocity);
  s.dt = factor * limit;
  const double p0 = tangential ? 1e-6 : 1e-5 * d_eq;
  if (tangential)
    s.particles.v[0].x = p0;
  else
    s.particles.x[0].z += p0;
  return track_growth(s, [&] {
    return tangential ? std::fabs(s.particles.v[0].x - r * s.particles.w[0].y) / p0
                      : std::fabs(s.particles.x[0].z - (r - d_eq)) / p0;
  });
}

// Just below stable_dt / stable_dt_spring a perturbation decays, just above it grows: the limits
// are those of the Stepper's schemes (half-step or predicted velocity in the normal dashpot,
// half-step velocity in the tangential spring and dashpot), for model.md's damping and the
// exact_clamped one. The
// tangential runs at 0.95 of the limit are at 1.77 times (e = 0.1) and 1.56 times (e = 0.5) the
// predicted-velocity scheme's limit (sqrt(2 + 4 z^2) - 2 z) / w0, where that scheme diverged.
TEST(StabilityLimit, MatchesStepperNormalAndTangential) {
  for (auto velocity : {law::DashpotVelocity::half_step, law::DashpotVelocity::predicted})
    for (auto [e, damping] : {std::pair{0.1, law::Damping::model},
                              {0.5, law::Damping::model},
                              {0.1, law::Damping::exact_clamped}}) {
      for (bool tangential : {false, true}) {
        if (tangential && velocity == law::DashpotVelocity::predicted) continue;  // the same
        const Growth below = resting_sphere(e, damping, tangential, 0.95, velocity);
        const Growth above = resting_sphere(e, damping, tangential, 1.05, velocity);
        const char* what = tangential                                    ? "tangential"
                           : velocity == law::DashpotVelocity::half_step ? "normal, half-step"
                                                                         : "normal, predicted";
        std::printf("%s, e = %g, %s: 0.95 limit -> %.3g at the end, 1.05 limit -> max %.3g\n", what,
                    e, damping == law::Damping::model ? "model" : "exact_clamped", below.end_rel,
                    above.max_rel);
        EXPECT_LT(below.end_rel, 1e-3) << what << " e=" << e;
        EXPECT_GT(above.max_rel, 1e3) << what << " e=" << e;
      }
    }
}

// The same limit for a mode that several contacts share: a sphere pressed between four planes
// (+-x, +-y, overlap 1e-5 m, no gravity, no slip) spinning about z. The four tangential springs
// and dashpots act on the spin together (stiffness 4 k_t r^2, damping 4 eta_t r^2, inertia
// I = 0.4 m r^2), so its limit is stable_dt_spring(4 k_t r^2, I, 4 eta_t r^2): w0 = sqrt(10 k_t /
// m), z = c_t / sqrt(0.4) (2.61 for e = 0.01), i.e. 2 and 1.58 times a single wall contact's. Its
// other modes (normal, translations, spins about x and y) are slower and stay stable at these dt.
TEST(StabilityLimit, FourContactSpinMatchesTangentialLimit) {
  for (double e : {0.01, 0.1, 0.5}) {
    double end_below = 0, max_above = 0;
    for (double factor : {0.95, 1.05}) {
      const double r = 0.005, k = 1000, overlap = 1e-5, spin0 = 1e-3;
      const law::PairMaterial mat = law::make_material(k, 2.0 / 7.0 * k, e, 1e6, true);
      System s = make_system(mat, 1.0, 0.2 * r);
      for (const Vec3& n : {Vec3{1, 0, 0}, Vec3{-1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, -1, 0}})
        s.walls.planes.push_back({-(r - overlap) * n, n, 0});
      s.particles.add({0, 0, 0}, r, 2600, 0, {}, {0, 0, spin0});
      const double m = s.particles.mass[0], eta_t = mat.ct * std::sqrt(m * mat.kt);
      s.dt = factor * stable_dt_spring(4 * mat.kt * r * r, 0.4 * m * r * r, 4 * eta_t * r * r);
      const Growth gr = track_growth(s, [&] { return std::fabs(s.particles.w[0].z) / spin0; });
      if (factor < 1)
        end_below = gr.end_rel;
      else
        max_above = gr.max_rel;
    }
    std::printf(
        "four-contact spin, e = %g: 0.95 limit -> %.3g at the end, 1.05 limit -> max %.3g\n", e,
        end_below, max_above);
    EXPECT_LT(end_below, 1e-3) << "e=" << e;
    EXPECT_GT(max_above, 1e3) << "e=" << e;
  }
}

// The normal limit for a mode that n contacts share. A sphere pressed along x by n walls (n / 2
// planes on each side, overlap 1e-5 m, no gravity, unclamped law so the contacts stay linear):
// its x translation has stiffness n k and damping n eta on the mass m, so its limit is
// stable_dt(n k, m, n eta), w0 sqrt(n) and z sqrt(n) times one contact's; the scheme's
// condition h^2 + 4 h z < 4 (predicted: 8 h z) becomes n (h^2 + 4 h z) < 4 in the single
// contact's h and z. model.md's e = 0.1 (z = 0.59), predicted dashpot, at n = 2 and 4: 0.51 and
// 0.36 times the single contact's limit.
TEST(StabilityLimit, SharedNormalModeMatchesScaledLimit) {
  for (auto velocity : {law::DashpotVelocity::half_step, law::DashpotVelocity::predicted})
    for (int n : {2, 4}) {
      double end_below = 0, max_above = 0;
      for (double factor : {0.95, 1.05}) {
        const double r = 0.0005, k = 1000, overlap = 1e-5;
        law::PairMaterial mat = law::make_material(k, 2.0 / 7.0 * k, 0.1, 1e6, false);
        System s = make_system(mat, 1.0, 0.2 * r);
        s.dashpot = velocity;
        for (int w = 0; w < n / 2; ++w)
          for (const Vec3& nrm : {Vec3{1, 0, 0}, Vec3{-1, 0, 0}})
            s.walls.planes.push_back({-(r - overlap) * nrm, nrm, 0});
        s.particles.add({0, 0, 0}, r, 2600, 0);
        const double m = s.particles.mass[0], eta = mat.cn * std::sqrt(m * k), p0 = 1e-9;
        s.dt = factor * stable_dt(n * k, m, n * eta, velocity);
        s.particles.x[0].x = p0;
        const Growth gr = track_growth(s, [&] { return std::fabs(s.particles.x[0].x) / p0; });
        if (factor < 1)
          end_below = gr.end_rel;
        else
          max_above = gr.max_rel;
      }
      std::printf("%d walls along x, %s: 0.95 limit -> %.3g at the end, 1.05 limit -> max %.3g\n",
                  n, velocity == law::DashpotVelocity::half_step ? "half-step" : "predicted",
                  end_below, max_above);
      EXPECT_LT(end_below, 1e-3) << "n=" << n;
      EXPECT_GT(max_above, 1e3) << "n=" << n;
    }
}

// The same shared mode through pair contacts, the case of a fine caged by coarse spheres: a
// 1 mm sphere pressed between two 16 mm spheres along x (overlap 1e-5 m each, no gravity,
// unclamped law), the coarse ones a million times heavier so that they stay put. Each contact's
// damping is c_n sqrt(k m*) with its own reduced mass (~ the fine's), so the fine's mode has
// the limit stable_dt(2 k, m, 2 eta). The perturbation is the fine's offset from the coarse
// spheres' midpoint (their slow symmetric drift apart does not move it).
TEST(StabilityLimit, FineCagedByCoarseSpheresMatchesScaledLimit) {
  double end_below = 0, max_above = 0;
  for (double factor : {0.95, 1.05}) {
    const double rf = 0.0005, rc = 0.008, k = 1000, overlap = 1e-5, p0 = 1e-9;
    const law::PairMaterial mat = law::make_material(k, 2.0 / 7.0 * k, 0.1, 1e6, false);
    System s;
    s.contacts = ContactTable(2, 1, mat);
    s.gravity = {0, 0, 0};
    s.pairs.configure(0.2 * rf, 0.0);
    s.particles.add({p0, 0, 0}, rf, 2600, 0);
    s.particles.add({-(rf + rc - overlap), 0, 0}, rc, 2.6e9, 1);
    s.particles.add({rf + rc - overlap, 0, 0}, rc, 2.6e9, 1);
    const double m = s.particles.mass[0], mstar = testing::reduced_mass(s, 0, 1);
    s.dt = factor * stable_dt(2 * k, m, 2 * mat.cn * std::sqrt(mstar * k));
    const Growth gr = track_growth(s, [&] {
      const auto& x = s.particles.x;
      return std::fabs(x[0].x - 0.5 * (x[1].x + x[2].x)) / p0;
    });
    if (factor < 1)
      end_below = gr.end_rel;
    else
      max_above = gr.max_rel;
  }
  std::printf(
      "fine between two coarse spheres: 0.95 limit -> %.3g at the end, 1.05 limit -> max "
      "%.3g\n",
      end_below, max_above);
  EXPECT_LT(end_below, 1e-3);
  EXPECT_GT(max_above, 1e3);
}

}  // namespace
}  // namespace pellet
