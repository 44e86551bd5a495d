// Rolling resistance (core/rolling_resistance.hpp, EPSD) against closed-form results: a sphere
// rolling on a plane decelerates at (5/7) mu_r g; on a slope it stops when tan a < mu_r and rolls
// on at (5/7) g (sin a - mu_r cos a) when tan a > mu_r; the torques of a pair are equal and
// opposite; a doublet that rolls for ever without rolling resistance comes to rest with it.
#include <gtest/gtest.h>

#include <cmath>

#include "core/rolling_resistance.hpp"
#include "core/stepper.hpp"
#include "helpers.hpp"

namespace pellet {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kR = 0.002, kDensity = 2600, kK = 1000, kG = 9.81;
constexpr double kMu = 0.5, kMuR = 0.1, kEtaR = 0.3;

double sphere_mass(double r) { return kDensity * 4.0 / 3.0 * kPi * r * r * r; }

// One type of spheres of radius kR on the plane z = 0, gravity g (0, -sin a, -cos a): a slope of
// a, down the slope along -y. dt = t_c / 50 of a wall contact.
System plane_scene(double slope) {
  const law::PairMaterial mat = law::make_material(kK, 2.0 / 7.0 * kK, 0.1, kMu);
  const double m = sphere_mass(kR);
  System s = testing::make_system(mat, 1.0, 0.2 * kR);
  s.dt = law::contact_duration(kK, m, mat.cn * std::sqrt(m * kK)) / 50;
  s.walls.planes.push_back({{0, 0, 0}, {0, 0, 1}, 0});
  s.gravity = {0, -kG * std::sin(slope), -kG * std::cos(slope)};
  return s;
}

EpsdRolling rolling_of(const System& s, double mu_r) {
  return EpsdRolling(s.contacts, {kR}, {sphere_mass(kR)}, mu_r, mu_r, kEtaR);
}

// Adds a sphere resting in its equilibrium overlap, rolling down the slope (-y) at v0.
void add_rolling_sphere(System& s, double x, double v0) {
  const double m = sphere_mass(kR);
  const double z = kR + s.gravity.z * m / kK;  // overlap m g cos a / k
  // Rolling without slip on the plane (normal +z): v = R w x n, so v = -v0 y takes w = v0 / R x.
  s.particles.add({x, 0, z}, kR, kDensity, 0, {0, -v0, 0}, {v0 / kR, 0, 0});
}

template <class St>
void run_for(System& s, St& st, double seconds) {
  st.run(s, uint64_t(std::llround(seconds / s.dt)));
}

// Velocity down the slope of particle 0 at t1 and t2, and the acceleration between them.
struct Rolled {
  double v1 = 0, v2 = 0, accel = 0;
};
template <class St>
Rolled roll(System& s, St& st, double t1, double t2) {
  Rolled r;
  st.prime(s);
  run_for(s, st, t1);
  const double time1 = s.time;
  r.v1 = -s.particles.v[0].y;
  run_for(s, st, t2 - t1);
  r.v2 = -s.particles.v[0].y;
  r.accel = (r.v2 - r.v1) / (s.time - time1);
  return r;
}

TEST(Rolling, StableDtIsTheSpringDashpotLimit) {
  System s = plane_scene(0);
  const EpsdRolling rolling = rolling_of(s, kMuR);
  // At the wall: k_r = 2.25 k mu_r^2 R^2 on I_r = 1.4 m R^2, 2 (sqrt(1 + eta^2) - eta) / w.
  const double w = std::sqrt(2.25 * kK * kMuR * kMuR / (1.4 * sphere_mass(kR)));
  std::string which;
  const double dt = rolling.stable_dt(&which);
  // A pair's I_r is half the wall's and its R_r half the radius: its w is 1/sqrt(2) of this.
  EXPECT_NEAR(dt, 2 * (std::sqrt(1 + kEtaR * kEtaR) - kEtaR) / w, 1e-12 * dt);
  EXPECT_EQ(which, "type 0 - wall");
  EXPECT_THROW(rolling_of(s, -0.1), std::invalid_argument);
}

// Once the spring torque is at its cap mu_r R F_n (within 1e-4 s here), the sphere is a rolling
// body under a constant torque: m a = -F, (7/5) m R^2 a / R = -mu_r R m g, a = -(5/7) mu_r g.
TEST(Rolling, SphereOnAPlaneDeceleratesAtFiveSeventhsMuRG) {
  System s = plane_scene(0);
  add_rolling_sphere(s, 0, 0.1);
  Stepper<NoCohesion, EpsdRolling> st({}, rolling_of(s, kMuR));
  const Rolled r = roll(s, st, 0.02, 0.1);
  const double expected = -5.0 / 7.0 * kMuR * kG;
  // At the cap the torque is mu_r R m g exactly and velocity Verlet integrates a constant
  // acceleration exactly: 1e-6 leaves room for round-off only (measured < 1e-12).
  EXPECT_NEAR(r.accel, expected, 1e-6 * std::fabs(expected));
  EXPECT_GT(r.v2, 0);  // still rolling at 0.1 s (it stops at 0.14 s)
  // Without rolling resistance it rolls on at its speed.
  System free = plane_scene(0);
  add_rolling_sphere(free, 0, 0.1);
  Stepper<NoCohesion> st_free;
  const Rolled f = roll(free, st_free, 0.02, 0.1);
  EXPECT_NEAR(f.accel, 0, 1e-6);
}

// On a slope the cap resists gravity's torque about the contact point, m g sin a R, with
// mu_r R m g cos a: below tan a = mu_r the sphere stops and stays; above it rolls on at
// (5/7) g (sin a - mu_r cos a).
TEST(Rolling, SphereOnASlopeStopsBelowTheRollingAngle) {
  const double below = std::atan(0.5 * kMuR), above = std::atan(2 * kMuR);
  System s = plane_scene(below);
  add_rolling_sphere(s, 0, 0.02);
  Stepper<NoCohesion, EpsdRolling> st({}, rolling_of(s, kMuR));
  st.prime(s);
  // Decelerating at (5/7) g (mu_r cos a - sin a) = 0.33 m/s^2 it stops within 0.07 s.
  run_for(s, st, 0.2);
  const Vec3 x_rest = s.particles.x[0];
  EXPECT_LT(norm(s.particles.v[0]), 1e-5);
  run_for(s, st, 0.3);
  EXPECT_LT(norm(s.particles.v[0]), 1e-5);
  EXPECT_LT(norm(s.particles.x[0] - x_rest), 1e-6) << "it creeps down the slope";

  System t = plane_scene(above);
  add_rolling_sphere(t, 0, 0.02);
  Stepper<NoCohesion, EpsdRolling> st2({}, rolling_of(t, kMuR));
  const Rolled r = roll(t, st2, 0.02, 0.1);
  const double expected = 5.0 / 7.0 * kG * (std::sin(above) - kMuR * std::cos(above));
  EXPECT_NEAR(r.accel, expected, 1e-6 * expected);
}

// Two spheres without friction collide head-on, one spinning about an axis across the line of
// centres: only the rolling torques act on the spins, equal and opposite, so w_1 + w_2 is kept
// (equal inertias) while the first spin loses a part of itself; without rolling resistance
// neither spin changes.
TEST(Rolling, PairTorquesAreEqualAndOpposite) {
  auto collide = [](bool with_rolling) {
    const law::PairMaterial mat = law::make_material(kK, 2.0 / 7.0 * kK, 0.5, 0.0);
    const double m = sphere_mass(kR);
    System s = testing::make_system(mat, 1.0, 0.2 * kR);
    s.dt = law::contact_duration(kK, 0.5 * m, mat.cn * std::sqrt(0.5 * m * kK)) / 50;
    s.particles.add({-kR - 1e-6, 0, 0}, kR, kDensity, 0, {0.05, 0, 0}, {0, 0, 30});
    s.particles.add({kR + 1e-6, 0, 0}, kR, kDensity, 0, {-0.05, 0, 0}, {0, 0, 0});
    const double w_before = s.particles.w[0].z + s.particles.w[1].z;
    auto go = [&](auto& st) {
      st.prime(s);
      run_for(s, st, 0.01);  // the contact lasts 1.2e-3 s
    };
    if (with_rolling) {
      Stepper<NoCohesion, EpsdRolling> st({},
                                          EpsdRolling(s.contacts, {kR}, {m}, kMuR, kMuR, kEtaR));
      go(st);
    } else {
      Stepper<NoCohesion> st;
      go(st);
    }
    EXPECT_GT(s.particles.x[1].x - s.particles.x[0].x, 2 * kR) << "they separated";
    EXPECT_NEAR(s.particles.w[0].z + s.particles.w[1].z, w_before, 1e-12 * w_before);
    return s.particles.w[0].z;
  };
  EXPECT_EQ(collide(false), 30.0);
  const double w_after = collide(true);
  EXPECT_LT(w_after, 0.99 * 30.0);
  EXPECT_GT(w_after, 0);
}

// A doublet (two touching spheres side by side) rolling across a plane at right angles to its
// axis: without rolling resistance nothing dissipates and it rolls on; with it, it decelerates
// at about (5/7) mu_r g and comes to rest.
TEST(Rolling, ADoubletThatRollsForEverComesToRest) {
  auto doublet = [](bool with_rolling) {
    System s = plane_scene(0);
    add_rolling_sphere(s, -kR, 0.05);
    add_rolling_sphere(s, kR, 0.05);
    auto go = [&](auto& st) {
      st.prime(s);
      run_for(s, st, 0.5);
    };
    if (with_rolling) {
      Stepper<NoCohesion, EpsdRolling> st({}, rolling_of(s, kMuR));
      go(st);
    } else {
      Stepper<NoCohesion> st;
      go(st);
    }
    return std::max(norm(s.particles.v[0]), norm(s.particles.v[1]));
  };
  EXPECT_GT(doublet(false), 0.049);
  EXPECT_LT(doublet(true), 1e-5);
}

}  // namespace
}  // namespace pellet
