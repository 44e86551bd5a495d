// Same input, same output, bit for bit, with 1 and 2 threads: a polydisperse bed settling
// under gravity in a box of analytic planes, through several neighbour-list rebuilds and
// particle reorderings.
#include <gtest/gtest.h>
#include <omp.h>

#include <cstring>
#include <random>

#include "helpers.hpp"

namespace pellet {
namespace {

// typed: each radius its own particle type (all with the same material), so every particle
// of a type has its type's radius and mass; else all of type 0.
System settling_box(unsigned seed, bool typed = false) {
  law::PairMaterial mat = law::make_material(1000, 2.0 / 7.0 * 1000, 0.3, 0.5);
  System s = testing::make_system(mat, 2e-5, 2e-4);
  if (typed) s.contacts = ContactTable(3, 1, mat);
  s.gravity = {0, 0, -9.81};
  const double L = 0.03;
  s.walls.planes = {{{0, 0, 0}, {0, 0, 1}, 0},
                    {{0, 0, 0}, {1, 0, 0}, 0},
                    {{L, 0, 0}, {-1, 0, 0}, 0},
                    {{0, 0, 0}, {0, 1, 0}, 0},
                    {{0, L, 0}, {0, -1, 0}, 0}};
  // A jittered lattice (pitch 5.2 mm, apart at the start), 25 per layer, falling onto the floor.
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-1e-4, 1e-4);
  const double radii[] = {0.0025, 0.001, 0.0005}, pitch = 0.0052;
  for (int k = 0; k < 600; ++k)
    s.particles.add(
        {0.003 + pitch * (k % 5) + jitter(rng), 0.003 + pitch * (k / 5 % 5) + jitter(rng),
         0.003 + pitch * (k / 25) + jitter(rng)},
        radii[k % 3], 2600, typed ? uint16_t(k % 3) : uint16_t(0));
  s.reorder_every = 2;
  return s;
}

void expect_same_state(const System& a, const System& b) {
  ASSERT_EQ(a.particles.size(), b.particles.size());
  for (size_t i = 0; i < a.particles.size(); ++i) {
    ASSERT_EQ(a.particles.id[i], b.particles.id[i]);
    ASSERT_EQ(0, std::memcmp(&a.particles.x[i], &b.particles.x[i], sizeof(Vec3))) << i;
    ASSERT_EQ(0, std::memcmp(&a.particles.v[i], &b.particles.v[i], sizeof(Vec3))) << i;
    ASSERT_EQ(0, std::memcmp(&a.particles.w[i], &b.particles.w[i], sizeof(Vec3))) << i;
  }
}

TEST(Determinism, OneAndTwoThreadsGiveBitIdenticalResults) {
  const int saved = omp_get_max_threads();
  System a = settling_box(3), b = settling_box(3);
  omp_set_num_threads(1);
  Stepper<NoCohesion>().run(a, 3000);
  omp_set_num_threads(2);
  Stepper<NoCohesion>().run(b, 3000);
  omp_set_num_threads(saved);
  ASSERT_GT(a.pairs.builds(), 3u) << "the run must rebuild (and reorder) the list";
  ASSERT_LT(a.pairs.builds(), 1000u) << "and reuse it between builds";
  expect_same_state(a, b);
}

// With the dashpot cap (System::dashpot_cap): its touching counts (kept by both threads' force
// stages and the gather) as well; and split into runs, whose first predictor reads the counts
// the last gather kept, as one run.
TEST(Determinism, DashpotCapGivesBitIdenticalResultsOnOneAndTwoThreads) {
  const int saved = omp_get_max_threads();
  System a = settling_box(5), b = settling_box(5);
  a.dashpot_cap = b.dashpot_cap = true;
  omp_set_num_threads(1);
  Stepper<NoCohesion>().run(a, 3000);
  omp_set_num_threads(2);
  Stepper<NoCohesion> st;
  for (int k = 0; k < 6; ++k) st.run(b, 500);
  omp_set_num_threads(saved);
  ASSERT_GT(a.pairs.builds(), 3u);
  expect_same_state(a, b);
}

// With rolling resistance (its torques, and its history carried over the rebuilds) as well.
TEST(Determinism, RollingResistanceGivesBitIdenticalResultsOnOneAndTwoThreads) {
  const int saved = omp_get_max_threads();
  System a = settling_box(5), b = settling_box(5);
  const double r = 0.001, m = 2600 * 4.0 / 3.0 * 3.14159265358979323846 * r * r * r;
  const EpsdRolling rolling(a.contacts, {r}, {m}, 0.2, 0.2, 0.3);
  omp_set_num_threads(1);
  Stepper<NoCohesion, EpsdRolling>({}, rolling).run(a, 3000);
  omp_set_num_threads(2);
  Stepper<NoCohesion, EpsdRolling>({}, rolling).run(b, 3000);
  omp_set_num_threads(saved);
  ASSERT_GT(a.pairs.builds(), 3u);
  size_t wound = 0;
  for (const Vec3& mk : a.pairs.history) wound += norm2(mk) > 0;
  ASSERT_GT(wound, 20u) << "rolling springs in the landing bed";
  expect_same_state(a, b);
}

// The stages hand the threads dynamic chunks of particles (Stepper::chunk_of): with 3 threads,
// and with the thread count changed between steps, every particle is still computed once, so
// the result is the one thread's.
TEST(Determinism, ThreeThreadsAndAChangedThreadCountGiveBitIdenticalResults) {
  const int saved = omp_get_max_threads();
  System a = settling_box(5), b = settling_box(5), c = settling_box(5);
  omp_set_num_threads(1);
  Stepper<NoCohesion>().run(a, 1500);
  omp_set_num_threads(3);
  Stepper<NoCohesion>().run(b, 1500);
  Stepper<NoCohesion> st;
  for (int k = 0; k < 15; ++k) {
    omp_set_num_threads(1 + k % 3);
    st.run(c, 100);
  }
  omp_set_num_threads(saved);
  ASSERT_GT(a.pairs.builds(), 2u);
  expect_same_state(a, b);
  expect_same_state(a, c);
}

// The pair loop takes a touching pair's lever arms and reduced mass from a per-type table when
// every particle of a type has one radius and mass (System::types_uniform), else computes them
// per contact: the same bed with the same materials, typed by radius or all of one type, must
// come out the same bit for bit.
TEST(Determinism, TypeTableAndPerContactPathsGiveBitIdenticalResults) {
  System a = settling_box(7, /*typed=*/true), b = settling_box(7, /*typed=*/false);
  Stepper<NoCohesion>().run(a, 2000);
  Stepper<NoCohesion>().run(b, 2000);
  EXPECT_TRUE(a.types_uniform);
  EXPECT_FALSE(b.types_uniform) << "three radii in one type";
  expect_same_state(a, b);
}

}  // namespace
}  // namespace pellet
