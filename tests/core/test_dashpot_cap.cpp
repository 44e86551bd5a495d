// The dashpot cap (System::dashpot_cap, law::DashpotCap; core/timestep.hpp, stable_dt_capped):
// the bound it keeps, (dt^2 / 4) K + (dt / 2) D <= F M, is a stability condition of the
// half-step scheme for any stiffness and damping matrices (random ones, against the scheme's own
// map); shared modes that the uncapped dashpots make unstable stay stable with it well beyond
// those limits; a loose contact is left as the law gives it, bit for bit; and the touching counts
// the cap is made of follow the contacts through list rebuilds and reorderings.
#include <gtest/gtest.h>

// Unvectorised: Eigen's AVX-512 reductions trip GCC 12's -Wmaybe-uninitialized inside its own
// intrinsics header (a false positive), and these matrices are at most 12 x 12.
#define EIGEN_DONT_VECTORIZE
#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>

#include "core/timestep.hpp"
#include "helpers.hpp"

namespace pellet {
namespace {

using testing::make_system;

// Spectral radius of the scheme's step map for masses M (diagonal), stiffness K, damping D at
// dt = 1: x' = x + u, u' = u - M^-1 (K x' + D u) (u the half-step velocity, the dashpot seeing
// it, the spring the new position), on the state (x, u).
double step_map_radius(const Eigen::VectorXd& m, const Eigen::MatrixXd& K,
                       const Eigen::MatrixXd& D) {
  const Eigen::Index n = m.size();
  const Eigen::MatrixXd Minv = m.cwiseInverse().asDiagonal();
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd T(2 * n, 2 * n);
  T << I, I, -Minv * K, I - Minv * (K + D);
  return Eigen::EigenSolver<Eigen::MatrixXd>(T, false).eigenvalues().cwiseAbs().maxCoeff();
}

// Largest eigenvalue of M^-1/2 A M^-1/2.
double scaled_max_eig(const Eigen::VectorXd& m, const Eigen::MatrixXd& A) {
  const Eigen::MatrixXd S = m.cwiseSqrt().cwiseInverse().asDiagonal();
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(S * A * S).eigenvalues().maxCoeff();
}

// 3000 random systems of 1-6 bodies: K and D symmetric positive semi-definite and not commuting
// (or D diagonal), unequal masses, scaled so that (1/4) K + (1/2) D reaches F M exactly. At
// F = 0.999 no step map grows (spectral radius <= 1 + 1e-9); at F = 1.05 the one-body ones all
// grow (there it is the exact limit h^2 + 2 d < 4), so the check can fail.
TEST(DashpotCap, BoundIsAStabilityConditionForAnyDamping) {
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> unit(0.05, 1.0);
  int grew_inside = 0, single_beyond = 0, single_beyond_grew = 0;
  double worst_inside = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const int n = 1 + trial % 6;
    const bool beyond = (trial / 6) % 2 == 1;
    const double fill = beyond ? 1.05 : 0.999;
    Eigen::VectorXd m(n);
    Eigen::MatrixXd A(n, n), B(n, n);
    for (int i = 0; i < n; ++i) m(i) = unit(rng) * 10;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) A(i, j) = normal(rng), B(i, j) = normal(rng);
    Eigen::MatrixXd K = A * A.transpose(), D = B * B.transpose();
    if (trial % 5 == 0) D = Eigen::MatrixXd(B.diagonal().cwiseAbs().asDiagonal());
    // The spring takes a random share of the bound, the damping the rest (bisection on its scale).
    K *= 4 * fill * unit(rng) / scaled_max_eig(m, K);
    double lo = 0, hi = 1e6;
    for (int it = 0; it < 200; ++it) {
      const double mid = 0.5 * (lo + hi);
      (scaled_max_eig(m, 0.25 * K + 0.5 * mid * D) < fill ? lo : hi) = mid;
    }
    D *= lo;
    const double rho = step_map_radius(m, K, D);
    if (!beyond) {
      worst_inside = std::max(worst_inside, rho);
      if (rho > 1 + 1e-9) ++grew_inside;
    } else if (n == 1) {
      ++single_beyond;
      if (rho > 1 + 1e-9) ++single_beyond_grew;
    }
  }
  std::printf(
      "inside the bound: largest spectral radius %.12f; one body beyond it: %d of %d grew\n",
      worst_inside, single_beyond_grew, single_beyond);
  EXPECT_EQ(grew_inside, 0);
  EXPECT_GT(single_beyond, 200);
  EXPECT_EQ(single_beyond_grew, single_beyond);
}

// Primes s (capped or not) and runs `steps`; the largest and the last deviation() relative to 1.
struct Growth {
  double max_rel = 0, end_rel = 0;
};
template <class Deviation>
Growth run_and_track(System& s, int steps, Deviation deviation) {
  Stepper<NoCohesion> st;
  st.prime(s);
  Growth gr;
  for (int it = 0; it < steps; ++it) {
    st.step(s);
    gr.max_rel = std::max(gr.max_rel, deviation());
  }
  gr.end_rel = deviation();
  return gr;
}

// The two modes that bind the uncapped scheme (test_clamped_damping.cpp checks their limits): a
// sphere pressed between four planes spinning about z (stiffness 4 k_t r^2, damping 4 eta_t r^2;
// its explicit limit is stable_dt_spring of those), and a sphere pressed along x by four planes
// (stable_dt(4 k, m, 4 eta)). At twice those limits (e = 0.1: w0 dt = 1.0 for the spin mode, 1.05
// for the normal one, both under the cap's 1.6 and 1.9) the uncapped run grows by more than 1e3
// and the capped one decays below 1e-3 of its start within 400 steps.
TEST(DashpotCap, SharedModesStayStableBeyondTheUncappedLimits) {
  const double r = 0.005, k = 1000, overlap = 1e-5;
  const law::PairMaterial mat = law::make_material(k, 2.0 / 7.0 * k, 0.1, 1e6, false);
  for (bool spin : {true, false}) {
    Growth gr[2];
    for (int cap = 0; cap < 2; ++cap) {
      System s = make_system(mat, 1.0, 0.2 * r);
      s.dashpot_cap = cap == 1;
      const std::vector<Vec3> normals =
          spin ? std::vector<Vec3>{{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}}
               : std::vector<Vec3>{{1, 0, 0}, {-1, 0, 0}, {1, 0, 0}, {-1, 0, 0}};
      for (const Vec3& n : normals) s.walls.planes.push_back({-(r - overlap) * n, n, 0});
      const double p0 = spin ? 1e-3 : 1e-9;  // rad/s, m
      s.particles.add({spin ? 0 : p0, 0, 0}, r, 2600, 0, {}, {0, 0, spin ? p0 : 0});
      const double m = s.particles.mass[0];
      const double eta_t = mat.ct * std::sqrt(m * mat.kt), eta_n = mat.cn * std::sqrt(m * k);
      s.dt = 2 * (spin ? stable_dt_spring(4 * mat.kt * r * r, 0.4 * m * r * r, 4 * eta_t * r * r)
                       : stable_dt(4 * k, m, 4 * eta_n));
      gr[cap] = run_and_track(s, 400, [&] {
        return spin ? std::fabs(s.particles.w[0].z) / p0 : std::fabs(s.particles.x[0].x) / p0;
      });
    }
    std::printf("%s at twice the uncapped limit: uncapped max %.3g, capped %.3g at the end\n",
                spin ? "four-contact spin" : "four-wall normal mode", gr[0].max_rel, gr[1].end_rel);
    EXPECT_GT(gr[0].max_rel, 1e3) << (spin ? "spin" : "normal");
    EXPECT_LT(gr[1].end_rel, 1e-3) << (spin ? "spin" : "normal");
  }
}

// Where a contact alone is stable within the bound, the cap does not bind: an oblique, frictional
// collision of two unequal spheres, then one of them sliding and rolling on a plane, at
// dt = t_c / 10 (w0 dt = 0.39), gives the same trajectory bit for bit with and without it.
TEST(DashpotCap, LeavesALooseContactAlone) {
  const law::PairMaterial mat = law::make_material(1000, 2.0 / 7.0 * 1000, 0.1, 0.5);
  Vec3 x[2][2], v[2][2], w[2][2];
  for (int cap = 0; cap < 2; ++cap) {
    System s = make_system(mat, 1.0, 2e-4);
    s.dashpot_cap = cap == 1;
    s.gravity = {0, 0, -9.81};
    s.walls.planes.push_back({{0, 0, 0}, {0, 0, 1}, 0});
    s.particles.add({0, 0, 0.0011}, 0.001, 2600, 0, {0.2, 0, 0}, {0, 5, 0});
    s.particles.add({0.01, 0.0012, 0.0031}, 0.002, 2600, 0, {-0.4, 0, -0.1}, {0, 0, 0});
    const double m0 = s.particles.mass[0], m1 = s.particles.mass[1];
    const double mstar = m0 * m1 / (m0 + m1);
    s.dt = law::contact_duration(1000, mstar, mat.cn * std::sqrt(mstar * 1000)) / 10;
    Stepper<NoCohesion> st;
    st.run(s, static_cast<uint64_t>(0.05 / s.dt));
    for (int i = 0; i < 2; ++i)
      x[cap][i] = s.particles.x[i], v[cap][i] = s.particles.v[i], w[cap][i] = s.particles.w[i];
  }
  // The spheres met and the small one is on the plane (else the check says nothing).
  EXPECT_LT(v[0][0].x, 0.2);
  EXPECT_LT(x[0][0].z, 0.0011);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(0, std::memcmp(&x[0][i], &x[1][i], sizeof(Vec3))) << i;
    EXPECT_EQ(0, std::memcmp(&v[0][i], &v[1][i], sizeof(Vec3))) << i;
    EXPECT_EQ(0, std::memcmp(&w[0][i], &w[1][i], sizeof(Vec3))) << i;
  }
}

// System::touching (what the next step's cap is made of) is, after every run, each particle's
// count of touching pairs (either side) and touching wall slots in the contact states: a bed of
// 600 spheres falling into a box of planes and settling there (0.4 s), through list rebuilds
// and reorderings.
TEST(DashpotCap, TouchingCountsFollowTheContacts) {
  System s = testing::settling_box(11);
  s.dashpot_cap = true;
  Stepper<NoCohesion> st;
  size_t touching_seen = 0;
  for (int chunk = 0; chunk < 8; ++chunk) {
    st.run(s, 2500);
    const size_t n = s.particles.size();
    std::vector<int> count(n, 0);
    const NeighborList& nl = s.pairs;
    for (size_t i = 0; i < n; ++i)
      for (uint32_t k = nl.start[i]; k < nl.start[i + 1]; ++k)
        if (nl.state[k] & kTouching) ++count[i], ++count[nl.partner[k]];
    for (size_t i = 0; i < n; ++i) {
      const WallSlot* sl = s.wall_history.of(i);
      for (int k = 0; k < kWallSlots; ++k)
        if (sl[k].state & kTouching) ++count[i];
    }
    ASSERT_EQ(s.touching.size(), n);
    for (size_t i = 0; i < n; ++i) {
      ASSERT_EQ(int(s.touching[i]), count[i]) << "chunk " << chunk << ", particle " << i;
      touching_seen += size_t(count[i]);
    }
  }
  EXPECT_GT(s.pairs.builds(), 3u);
  EXPECT_GT(touching_seen, 8u * 600u);  // most spheres touch something once the bed has formed
}

}  // namespace
}  // namespace pellet
