// Same input, same output, bit for bit, with 1 and 2 threads: a polydisperse bed settling
// under gravity in a box of analytic planes, through several neighbour-list rebuilds and
// particle reorderings.
#include <gtest/gtest.h>
#include <omp.h>

#include <cstring>

#include "helpers.hpp"

namespace pellet {
namespace {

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
  System a = testing::settling_box(3), b = testing::settling_box(3);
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
  System a = testing::settling_box(5), b = testing::settling_box(5);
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
  System a = testing::settling_box(5), b = testing::settling_box(5);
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
  System a = testing::settling_box(5), b = testing::settling_box(5), c = testing::settling_box(5);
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
  System a = testing::settling_box(7, /*typed=*/true),
         b = testing::settling_box(7, /*typed=*/false);
  Stepper<NoCohesion>().run(a, 2000);
  Stepper<NoCohesion>().run(b, 2000);
  EXPECT_TRUE(a.types_uniform);
  EXPECT_FALSE(b.types_uniform) << "three radii in one type";
  expect_same_state(a, b);
}

}  // namespace
}  // namespace pellet
