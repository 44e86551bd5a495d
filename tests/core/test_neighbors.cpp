// The hierarchical-grid neighbour list finds exactly the pairs a brute-force O(N^2) search
// finds, on random polydisperse packings with the paper's 16:1 size ratio, and contact
// history survives rebuilds and reorderings.
#include <gtest/gtest.h>
#include <omp.h>

#include <random>
#include <set>

#include "helpers.hpp"

namespace pellet {
namespace {

ParticleStore random_packing(size_t n, unsigned seed, double box) {
  ParticleStore p;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, box);
  const double radii[] = {0.008, 0.004, 0.002, 0.001, 0.0005};
  const int weights[] = {1, 5, 20, 80, 300};
  std::discrete_distribution<int> pick(std::begin(weights), std::end(weights));
  for (size_t k = 0; k < n; ++k) p.add({u(rng), u(rng), u(rng)}, radii[pick(rng)], 2600, 0);
  return p;
}

std::set<std::pair<uint32_t, uint32_t>> brute_force(const ParticleStore& p, double extra) {
  std::set<std::pair<uint32_t, uint32_t>> out;
  for (uint32_t i = 0; i < p.size(); ++i)
    for (uint32_t j = i + 1; j < p.size(); ++j) {
      const double cut = p.radius[i] + p.radius[j] + extra;
      if (norm2(p.x[i] - p.x[j]) < cut * cut) out.insert({i, j});
    }
  return out;
}

TEST(NeighborList, MatchesBruteForceOnPolydisperseRandomPackings) {
  for (unsigned seed : {1u, 2u, 3u}) {
    for (double reach : {0.0, 3e-4}) {
      const ParticleStore p = random_packing(2000, seed, 0.04);
      NeighborList nl;
      nl.configure(2.5e-4, reach);
      nl.build(p);
      std::set<std::pair<uint32_t, uint32_t>> listed;
      nl.for_each_pair([&](uint32_t i, uint32_t j, uint32_t) {
        const bool fresh = listed.insert({std::min(i, j), std::max(i, j)}).second;
        EXPECT_TRUE(fresh) << "pair listed twice: " << i << "," << j;
      });
      const auto expected = brute_force(p, 2.5e-4 + reach);
      EXPECT_EQ(listed, expected) << "seed " << seed << " reach " << reach;
      EXPECT_GT(expected.size(), 500u);
    }
  }
}

// Per type-pair reach (a wet scene's rupture gaps): the list holds exactly the pairs within
// r_i + r_j + skin + reach(type_i, type_j).
TEST(NeighborList, PerTypePairReachMatchesBruteForce) {
  ParticleStore p = random_packing(2000, 9, 0.04);
  const double radii[] = {0.008, 0.004, 0.002, 0.001, 0.0005};
  for (size_t i = 0; i < p.size(); ++i)
    for (uint16_t t = 0; t < 5; ++t)
      if (p.radius[i] == radii[t]) p.type[i] = t;
  std::vector<double> reach(25);
  for (int a = 0; a < 5; ++a)
    for (int b = 0; b < 5; ++b) reach[a * 5 + b] = 1e-4 * (1 + a + b) * (a == 0 || b == 0 ? 20 : 1);
  NeighborList nl;
  nl.configure(2e-4, reach, 5);
  nl.build(p);
  std::set<std::pair<uint32_t, uint32_t>> listed, expected;
  nl.for_each_pair([&](uint32_t i, uint32_t j, uint32_t) {
    listed.insert({std::min(i, j), std::max(i, j)});
  });
  for (uint32_t i = 0; i < p.size(); ++i)
    for (uint32_t j = i + 1; j < p.size(); ++j) {
      const double cut = p.radius[i] + p.radius[j] + 2e-4 + reach[p.type[i] * 5 + p.type[j]];
      if (norm2(p.x[i] - p.x[j]) < cut * cut) expected.insert({i, j});
    }
  EXPECT_EQ(listed, expected);
  EXPECT_GT(expected.size(), 500u);
}

TEST(NeighborList, FindsPairsWithCentreInsideTheOtherSphere) {
  ParticleStore p;
  p.add({0, 0, 0}, 0.008, 2600, 0);
  p.add({0.001, 0.002, 0}, 0.0005, 2600, 0);  // deep inside the large sphere
  p.add({0.0084, 0, 0}, 0.0005, 2600, 0);     // just touching from outside
  NeighborList nl;
  nl.configure(1e-4, 0);
  nl.build(p);
  EXPECT_GE(nl.find(0, 1), 0);
  EXPECT_GE(nl.find(0, 2), 0);
  EXPECT_EQ(nl.find(1, 2), -1);
}

TEST(NeighborList, HistorySurvivesRebuildAndReordering) {
  ParticleStore p = random_packing(800, 7, 0.03);
  NeighborList nl;
  nl.configure(2e-4, 0);
  nl.build(p);
  // Tag every pair's history with its particle ids.
  nl.for_each_pair([&](uint32_t i, uint32_t j, uint32_t k) {
    nl.spring[k] = {double(std::min(p.id[i], p.id[j])), double(std::max(p.id[i], p.id[j])), 1};
    nl.state[k] = kTouching;
  });
  std::set<std::pair<double, double>> before;
  nl.for_each_pair([&](uint32_t i, uint32_t j, uint32_t) {
    before.insert({double(std::min(p.id[i], p.id[j])), double(std::max(p.id[i], p.id[j]))});
  });
  // Rebuild in place after a small move (the merge path), then check the tags: every pair
  // listed before and after keeps its history, also where it changed owner (a same-level
  // pair belongs to the particle in the smaller cell, and the move takes particles across).
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> jitter(-5e-5, 5e-5);
  for (auto& x : p.x) x += Vec3{3e-5 + jitter(rng), -2e-5 + jitter(rng), 1e-5 + jitter(rng)};
  nl.build(p);
  size_t kept = 0, fresh = 0;
  nl.for_each_pair([&](uint32_t i, uint32_t j, uint32_t k) {
    const double a = double(std::min(p.id[i], p.id[j])), b = double(std::max(p.id[i], p.id[j]));
    if (!before.count({a, b})) {  // new to the list: starts empty
      EXPECT_EQ(nl.state[k], 0);
      ++fresh;
      return;
    }
    ASSERT_EQ(nl.state[k], kTouching) << "history lost for the pair of ids " << a << ", " << b;
    EXPECT_EQ(nl.spring[k].x, a);
    EXPECT_EQ(nl.spring[k].y, b);
    ++kept;
  });
  EXPECT_GT(kept, 100u);
  EXPECT_GT(fresh, 0u);
  nl.for_each_pair([&](uint32_t i, uint32_t j, uint32_t k) {
    nl.spring[k] = {double(std::min(p.id[i], p.id[j])), double(std::max(p.id[i], p.id[j])), 1};
    nl.state[k] = kTouching;
  });
  // Reverse the particle order and rebuild: the tags must follow the pairs.
  std::vector<uint32_t> order(p.size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = static_cast<uint32_t>(order.size() - 1 - k);
  p.permute(order);
  nl.build(p, order);
  size_t checked = 0;
  nl.for_each_pair([&](uint32_t i, uint32_t j, uint32_t k) {
    ASSERT_EQ(nl.state[k], kTouching);
    EXPECT_EQ(nl.spring[k].x, double(std::min(p.id[i], p.id[j])));
    EXPECT_EQ(nl.spring[k].y, double(std::max(p.id[i], p.id[j])));
    ++checked;
  });
  EXPECT_GT(checked, 100u);
}

// The transpose lists, for each particle j, the pairs in which j is the partner, in ascending
// pair order (the fixed summation order of the force gather), and tpos inverts it.
TEST(NeighborList, TransposeListsEveryPairOnceInAscendingOrder) {
  const ParticleStore p = random_packing(3000, 4, 0.04);
  for (int threads : {1, 2}) {
    omp_set_num_threads(threads);
    NeighborList nl;
    nl.configure(2.5e-4, 0);
    nl.build(p);
    const std::vector<uint32_t> tpair = nl.transposed_pairs();
    ASSERT_EQ(tpair.size(), nl.num_pairs());
    ASSERT_EQ(nl.tpos.size(), nl.num_pairs());
    std::vector<int> seen(nl.num_pairs(), 0);
    for (uint32_t j = 0; j < p.size(); ++j)
      for (uint32_t q = nl.tstart[j]; q < nl.tstart[j + 1]; ++q) {
        const uint32_t k = tpair[q];
        ASSERT_LT(k, nl.num_pairs());
        EXPECT_EQ(nl.partner[k], j);
        EXPECT_EQ(nl.tpos[k], q);
        if (q > nl.tstart[j]) {
          EXPECT_LT(tpair[q - 1], k);
        }
        ++seen[k];
      }
    for (int c : seen) ASSERT_EQ(c, 1);
    EXPECT_GT(nl.num_pairs(), 1000u);
  }
}

}  // namespace
}  // namespace pellet
