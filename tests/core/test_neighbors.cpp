// The hierarchical-grid neighbour list finds exactly the pairs a brute-force O(N^2) search
// finds, on random polydisperse packings with the paper's 16:1 size ratio, and contact
// history survives rebuilds and reorderings.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <set>

#include "core/reorder.hpp"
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

// Extra skins per particle (speed_extra_skin): the list holds exactly the pairs within
// r_i + r_j + skin + reach + e_i + e_j, with a tenth of the particles given up to 5 mm.
TEST(NeighborList, ExtraSkinsMatchBruteForce) {
  for (double reach : {0.0, 3e-4}) {
    const ParticleStore p = random_packing(2000, 5, 0.04);
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(0, 5e-3f);
    std::vector<float> extra(p.size(), 0.0f);
    for (size_t i = 0; i < p.size(); i += 10) extra[i] = u(rng);
    NeighborList nl;
    nl.configure(2.5e-4, reach);
    nl.build(p, {}, {}, extra);
    EXPECT_EQ(nl.extra_skin(), extra);
    std::set<std::pair<uint32_t, uint32_t>> listed, expected;
    nl.for_each_pair([&](uint32_t i, uint32_t j, uint32_t) {
      EXPECT_TRUE(listed.insert({std::min(i, j), std::max(i, j)}).second) << i << "," << j;
    });
    for (uint32_t i = 0; i < p.size(); ++i)
      for (uint32_t j = i + 1; j < p.size(); ++j) {
        const double cut = p.radius[i] + p.radius[j] + 2.5e-4 + reach + extra[i] + extra[j];
        if (norm2(p.x[i] - p.x[j]) < cut * cut) expected.insert({i, j});
      }
    EXPECT_EQ(listed, expected) << "reach " << reach;
    EXPECT_GT(expected.size(), brute_force(p, 2.5e-4 + reach).size() + 100) << "extra pairs";
    // All zero is none: the rebuild test then reads no extra skins.
    nl.build(p, {}, {}, std::vector<float>(p.size(), 0.0f));
    EXPECT_TRUE(nl.extra_skin().empty());
    EXPECT_EQ(nl.num_pairs(), brute_force(p, 2.5e-4 + reach).size());
    EXPECT_THROW(nl.build(p, {}, {}, std::vector<float>(3, 0.0f)), std::invalid_argument);
  }
}

// Hand-computed: speeds 0, 0.01, .., 0.99 m/s, quantile 0.9 -> v_q = sorted[floor(0.9 x 99)] =
// 0.89 m/s; skin 2e-4 m: e(v) = 1e-4 (v / 0.89 - 1), capped.
TEST(SpeedExtraSkin, GrowsWithSpeedAboveTheQuantile) {
  std::vector<float> speed(100);
  for (int k = 0; k < 100; ++k) speed[k] = 0.01f * float(99 - k);  // any order
  const std::vector<float> e = speed_extra_skin(speed, 2e-4, 0.9, 1e-4);
  ASSERT_EQ(e.size(), 100u);
  for (int k = 10; k < 100; ++k) EXPECT_EQ(e[k], 0.0f) << "at or below v_q: speed " << speed[k];
  EXPECT_NEAR(e[0], 1.12360e-5, 1e-9);  // 0.99 m/s: 1e-4 x 0.10/0.89
  EXPECT_NEAR(e[9], 1.1236e-6, 1e-9);   // 0.90 m/s: 1e-4 x 0.01/0.89
  // Capped: 10 m/s would get 1e-4 (10 / 0.89 - 1) = 1.02e-3.
  speed[0] = 10;
  EXPECT_NEAR(speed_extra_skin(speed, 2e-4, 0.9, 1e-4)[0], 1e-4, 1e-9);
  // At rest but for one: v_q = 0, the mover gets the cap; quantile 0 or an empty set: none.
  std::vector<float> lone(50, 0.0f);
  lone[7] = 1.0f;
  const std::vector<float> el = speed_extra_skin(lone, 2e-4, 0.99, 3e-4);
  EXPECT_NEAR(el[7], 3e-4, 1e-10);
  EXPECT_EQ(std::count(el.begin(), el.end(), 0.0f), 49);
  EXPECT_TRUE(speed_extra_skin(speed, 2e-4, 0.0, 1e-4).empty());
  EXPECT_TRUE(speed_extra_skin({}, 2e-4, 0.9, 1e-4).empty());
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

// The build carries over the pairs with a state bit, exactly (a -0.0 spring component
// included), and gives the others none, as they held: a list where some pairs touch, some
// hold a bridge only and the rest nothing, rebuilt after a move and after a reordering.
TEST(NeighborList, OnlyThePairsWithHistoryAreCarriedAndExactly) {
  ParticleStore p = random_packing(800, 11, 0.03);
  NeighborList nl;
  nl.configure(2e-4, 0);
  nl.build(p);
  auto ids = [&](uint32_t i, uint32_t j) {
    return std::make_pair(std::min(p.id[i], p.id[j]), std::max(p.id[i], p.id[j]));
  };
  // kind 0: touching, spring tagged; 1: bridge only, no spring; 2: touching and bridged,
  // spring (-0, tag, 0); 3 and more: nothing.
  auto kind_of = [](std::pair<int64_t, int64_t> id) { return (id.first * 7 + id.second) % 9; };
  auto tag = [&] {
    nl.for_each_pair([&](uint32_t i, uint32_t j, uint32_t k) {
      const auto id = ids(i, j);
      const int64_t kind = kind_of(id);
      nl.state[k] = kind == 0   ? kTouching
                    : kind == 1 ? kBridgeAlive
                    : kind == 2 ? uint8_t(kTouching | kBridgeAlive)
                                : 0;
      nl.spring[k] = kind == 0   ? Vec3{double(id.first), double(id.second), 1}
                     : kind == 2 ? Vec3{-0.0, double(id.second), 0}
                                 : Vec3{};
    });
  };
  std::set<std::pair<int64_t, int64_t>> before;
  auto check = [&] {
    size_t counted[4] = {0, 0, 0, 0};
    nl.for_each_pair([&](uint32_t i, uint32_t j, uint32_t k) {
      const auto id = ids(i, j);
      const int64_t kind = before.count(id) ? std::min<int64_t>(kind_of(id), 3) : 3;
      const Vec3 sp = nl.spring[k];
      ++counted[kind];
      if (kind == 0) {
        ASSERT_EQ(nl.state[k], kTouching) << "ids " << id.first << ", " << id.second;
        EXPECT_EQ(sp.x, double(id.first));
        EXPECT_EQ(sp.y, double(id.second));
        return;
      }
      if (kind == 1) {
        ASSERT_EQ(nl.state[k], kBridgeAlive) << "ids " << id.first << ", " << id.second;
        EXPECT_TRUE(sp.x == 0 && sp.y == 0 && sp.z == 0);
      } else if (kind == 2) {
        ASSERT_EQ(nl.state[k], kTouching | kBridgeAlive);
        EXPECT_TRUE(sp.x == 0 && std::signbit(sp.x)) << "the -0.0 spring was not carried";
        EXPECT_EQ(sp.y, double(id.second));
      } else {
        EXPECT_EQ(nl.state[k], 0) << "ids " << id.first << ", " << id.second;
        EXPECT_TRUE(sp.x == 0 && sp.y == 0 && sp.z == 0 && !std::signbit(sp.x));
      }
    });
    for (size_t c = 0; c < 4; ++c) EXPECT_GT(counted[c], 10u) << "kind " << c;
  };
  tag();
  nl.for_each_pair([&](uint32_t i, uint32_t j, uint32_t) { before.insert(ids(i, j)); });
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> jitter(-5e-5, 5e-5);
  for (auto& x : p.x) x += Vec3{3e-5 + jitter(rng), -2e-5 + jitter(rng), 1e-5 + jitter(rng)};
  nl.build(p);  // the merge path
  check();
  tag();
  before.clear();
  nl.for_each_pair([&](uint32_t i, uint32_t j, uint32_t) { before.insert(ids(i, j)); });
  std::vector<uint32_t> order(p.size());
  for (size_t k = 0; k < order.size(); ++k)
    order[k] = static_cast<uint32_t>((k * 389) % order.size());
  p.permute(order);
  nl.build(p, order);  // the remapped path
  check();
}

// A lent scratch buffer full of garbage gives the list that the build's own memory gives,
// whatever its size: too small for any part, large enough for some parts but not for all the
// search output (which then moves to memory of the build's own mid-search), or ample. With a
// carried history too (the second build of each list keeps and carries it through the lent
// memory).
TEST(NeighborList, LentScratchOfAnySizeGivesTheSameList) {
  ParticleStore p = random_packing(8000, 9, 0.045);
  NeighborList own;
  own.configure(4e-4, 1e-4);
  own.build(p);
  own.for_each_pair([&](uint32_t i, uint32_t j, uint32_t k) {
    own.state[k] = (i + j) % 3 == 0 ? kTouching : 0;
    own.spring[k] = own.state[k] ? Vec3{double(p.id[i]), double(p.id[j]), 1} : Vec3{};
  });
  const NeighborList first = own;
  for (auto& x : p.x) x += Vec3{2e-5, -1e-5, 3e-5};
  own.build(p);
  ASSERT_GT(own.num_pairs(), 20000u);
  size_t used_lent = 0;
  for (size_t bytes = 256; bytes < (size_t(1) << 24); bytes = bytes * 4 / 3) {
    NeighborList lent = first;
    std::vector<unsigned char> garbage(bytes, 0xAB);
    lent.build(p, {}, {garbage.data(), garbage.size()});
    ASSERT_EQ(lent.start, own.start) << bytes << " bytes lent";
    ASSERT_EQ(lent.partner, own.partner) << bytes << " bytes lent";
    ASSERT_EQ(lent.tpos, own.tpos) << bytes << " bytes lent";
    ASSERT_EQ(lent.state, own.state) << bytes << " bytes lent";
    for (size_t k = 0; k < own.num_pairs(); ++k)
      ASSERT_EQ(std::memcmp(&lent.spring[k], &own.spring[k], sizeof(Vec3)), 0) << k;
    used_lent += garbage[bytes / 2] != 0xAB;
    if (bytes < 1024) {
      EXPECT_GT(lent.own_scratch_bytes(), 0u);
    }
    if (bytes > (size_t(1) << 23)) {
      EXPECT_EQ(lent.own_scratch_bytes(), 0u) << bytes << " bytes lent";
    }
  }
  EXPECT_GT(own.own_scratch_bytes(), 0u) << "nothing lent: all its own";
  EXPECT_GT(used_lent, 5u) << "the lent memory was hardly used";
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

// ---------------------------------------------------------------------------------------------
// The rebuild rule: the list is reused until the two largest displacements since its build sum
// to more than the skin (NeighborList::needs_rebuild_given), the bound on how far any pair's gap
// can have closed.

// A gas of polydisperse spheres on a jittered lattice, random velocities up to 1 m/s, no walls
// and no gravity: colliding and separating pairs at every step.
System colliding_gas(double skin) {
  const double k = 1000, r_min = 0.0005;
  // Contact time of the smallest pair: pi sqrt(m*/k) = 8.2e-5 s; dt = t_c / 20.
  const double m_min = 2600 * 4.0 / 3.0 * law::kPi * r_min * r_min * r_min;
  System s = testing::make_system(law::make_material(k, 2.0 / 7.0 * k, 0.5, 0.3),
                                  law::kPi * std::sqrt(0.5 * m_min / k) / 20, skin);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> speed(-1, 1), jitter(-2e-4, 2e-4);
  const double radii[] = {0.002, 0.001, 0.0005};
  const double pitch = 0.0042;
  for (int a = 0; a < 8; ++a)
    for (int b = 0; b < 8; ++b)
      for (int c = 0; c < 6; ++c)
        s.particles.add({a * pitch + jitter(rng), b * pitch + jitter(rng), c * pitch + jitter(rng)},
                        radii[(a + 2 * b + 3 * c) % 3], 2600, 0,
                        {speed(rng), speed(rng), speed(rng)});
  return s;
}

size_t list_holds_every_touching_pair(double quantile) {
  System s = colliding_gas(2e-4);
  s.skin_speed_quantile = quantile;
  Stepper<NoCohesion> st;
  st.prime(s);
  size_t touching = 0, missed = 0;
  const uint64_t steps = 3000;
  for (uint64_t n = 0; n < steps; ++n) {
    st.step(s);
    for (const auto& [i, j] : brute_force(s.particles, 0.0)) {
      ++touching;
      missed += s.pairs.find(i, j) < 0;
    }
  }
  std::printf("[ list ] %llu steps, %zu list builds, %zu touching pairs checked\n",
              static_cast<unsigned long long>(steps), s.pairs.builds(), touching);
  EXPECT_EQ(missed, 0u);
  EXPECT_GT(touching, 5000u);  // the gas collides
  EXPECT_GT(s.pairs.builds(), 5u);
  EXPECT_LT(s.pairs.builds(), steps / 5);  // and the list is reused
  if (quantile > 0) {
    EXPECT_FALSE(s.pairs.extra_skin().empty()) << "the fastest have extra skin";
  }
  return s.pairs.builds();
}

// With extra skins for the fastest 1 % (the default) or the faster half of the particles, and
// without (quantile 0). The extra skins make the list last longer.
TEST(NeighborListRebuild, ListHoldsEveryTouchingPairAtEveryStep) {
  size_t builds[3];
  const double quantiles[3] = {0.0, 0.99, 0.5};
  for (int k = 0; k < 3; ++k) {
    SCOPED_TRACE(quantiles[k]);
    builds[k] = list_holds_every_touching_pair(quantiles[k]);
  }
  EXPECT_LT(builds[1], builds[0]);
  EXPECT_LT(builds[2], builds[1]);
}

// Two spheres on a head-on course, their gap just over the skin at the first build (so not
// listed): both displacements count (d_1 + d_2 = 2 v t), and the list takes them in before they
// touch. A rule that waited for d_1 + d_2 > 2 skin would let them meet unlisted.
TEST(NeighborListRebuild, HeadOnPairIsListedBeforeItTouches) {
  const double skin = 2e-4, v = 0.5, r = 0.001;
  System s = testing::make_system(law::make_material(1000, 2000.0 / 7.0, 0.5, 0.3), 1e-6, skin);
  s.particles.add({0, 0, 0}, r, 2600, 0, {v, 0, 0});
  s.particles.add({2 * r + 1.1 * skin, 0, 0}, r, 2600, 0, {-v, 0, 0});
  Stepper<NoCohesion> st;
  st.prime(s);
  EXPECT_LT(s.pairs.find(0, 1), 0);  // not listed at first
  int touching_steps = 0, unlisted = 0;
  for (int n = 0; n < 1000; ++n) {
    st.step(s);
    if (norm2(s.particles.x[0] - s.particles.x[1]) < 4 * r * r) {
      ++touching_steps;
      unlisted += s.pairs.find(0, 1) < 0;
    }
  }
  EXPECT_GT(touching_steps, 50);
  EXPECT_EQ(unlisted, 0);
  EXPECT_LT(dot(s.particles.v[0] - s.particles.v[1], s.particles.x[1] - s.particles.x[0]), 0)
      << "they bounced";
}

// One sphere flies past others at rest: the largest displacement alone bounds every gap's
// change, so the list lasts until it has moved one skin (the common 2 d_max > skin rule would
// rebuild twice as often). With extra skins (the default) it is faster than the quantile
// (v_q = 0) and gets the most, one skin: a list build per two skins. It still collides with
// what it meets.
// A sphere on course for one at rest 1.5 skins away, among others at rest: it is the only one
// faster than the quantile (v_q = 0) and gets the most extra skin, one skin, so the pair is
// listed from the first build, which lasts until it has moved two skins; it touches after 1.5
// without a rebuild, listed all the while. A list built without the extra skin would miss it.
TEST(NeighborListRebuild, ExtraSkinListsWhatAFastSphereReaches) {
  const double skin = 2e-4, v = 0.5, r = 0.001;
  System s = testing::make_system(law::make_material(1000, 2000.0 / 7.0, 0.5, 0.3), 1e-6, skin);
  s.particles.add({0, 0, 0}, r, 2600, 0, {v, 0, 0});
  s.particles.add({2 * r + 1.5 * skin, 0, 0}, r, 2600, 0);
  for (int k = 0; k < 10; ++k) s.particles.add({k * 0.003, 0.005, 0}, r, 2600, 0);
  Stepper<NoCohesion> st;
  st.prime(s);
  ASSERT_EQ(s.pairs.extra_skin().size(), s.particles.size());
  EXPECT_FLOAT_EQ(s.pairs.extra_skin()[0], float(skin));
  EXPECT_GE(s.pairs.find(0, 1), 0) << "listed through the extra skin";
  int touching_steps = 0, unlisted = 0;
  size_t builds_at_touch = 0;
  for (int n = 0; n < 1500; ++n) {
    st.step(s);
    const auto at = [&](int64_t id) {
      return static_cast<uint32_t>(std::find(s.particles.id.begin(), s.particles.id.end(), id) -
                                   s.particles.id.begin());
    };
    const uint32_t a = at(0), b = at(1);
    if (norm2(s.particles.x[a] - s.particles.x[b]) < 4 * r * r) {
      if (touching_steps++ == 0) builds_at_touch = s.pairs.builds();
      unlisted += s.pairs.find(a, b) < 0;
    }
  }
  EXPECT_GT(touching_steps, 20);
  EXPECT_EQ(unlisted, 0);
  EXPECT_EQ(builds_at_touch, 1u) << "no rebuild before the touch";
}

void lone_mover_rebuilds(double quantile, double skins_per_build);
TEST(NeighborListRebuild, LoneMoverRebuildsOncePerSkin) {
  for (double quantile : {0.0, 0.99}) {
    SCOPED_TRACE(quantile);
    lone_mover_rebuilds(quantile, quantile > 0 ? 2.0 : 1.0);
  }
}

void lone_mover_rebuilds(double quantile, double skins_per_build) {
  const double skin = 2e-4, v = 1.0, r = 0.001;
  System s = testing::make_system(law::make_material(1000, 2000.0 / 7.0, 0.5, 0.3), 2e-6, skin);
  s.skin_speed_quantile = quantile;
  s.particles.add({0, 0, 0}, r, 2600, 0, {v, 0, 0});
  for (int k = 1; k <= 10; ++k) s.particles.add({k * 0.003, 0.0025, 0}, r, 2600, 0);  // beside
  s.particles.add({0.0325, 0, 0}, r, 2600, 0);  // ahead: hit after 3 cm
  Stepper<NoCohesion> st;
  st.prime(s);
  const uint64_t steps = 14000;  // 2.8 cm
  st.run(s, steps);
  const double travelled = v * s.dt * steps;
  // prime's build + one per skin or two
  EXPECT_NEAR(double(s.pairs.builds()), travelled / (skins_per_build * skin), 2.0);
  auto ahead = [&] {  // the list builds reorder the particles: find it by its id
    return static_cast<size_t>(std::find(s.particles.id.begin(), s.particles.id.end(), 11) -
                               s.particles.id.begin());
  };
  EXPECT_EQ(s.particles.v[ahead()], Vec3{});  // not reached yet (2.5 mm to go)
  st.run(s, 3000);                            // 6 mm further: it was hit
  EXPECT_GT(s.particles.v[ahead()].x, 0.5);   // (1 + e) / 2 v = 0.75 m/s
}

}  // namespace
}  // namespace pellet

// The in-place cycle walk gives what a copy would (new row k = old row order[k]), for single
// elements and rows of three, on a random permutation with fixed points and long cycles.
TEST(Reorder, InPlacePermutationMatchesACopy) {
  std::mt19937 rng(17);
  for (size_t n : {size_t(1), size_t(2), size_t(997)}) {
    std::vector<uint32_t> order(n);
    for (size_t k = 0; k < n; ++k) order[k] = static_cast<uint32_t>(k);
    std::shuffle(order.begin(), order.begin() + n / 2, rng);  // the upper half stays put
    if (n > 2) std::swap(order[n - 1], order[n - 2]);
    for (size_t per : {size_t(1), size_t(3)}) {
      std::vector<double> a(n * per);
      for (size_t q = 0; q < a.size(); ++q) a[q] = 0.5 * double(q) - 7;
      std::vector<double> expected(a.size());
      for (size_t k = 0; k < n; ++k)
        for (size_t m = 0; m < per; ++m) expected[k * per + m] = a[order[k] * per + m];
      std::vector<bool> done;
      pellet::permute_rows_in_place(a, per, order, done);
      EXPECT_EQ(a, expected) << "n " << n << ", rows of " << per;
    }
  }
  std::vector<int> other_size{1, 2, 3};  // left alone
  pellet::permute_vectors(std::vector<uint32_t>{1, 0}, other_size);
  EXPECT_EQ(other_size, (std::vector<int>{1, 2, 3}));
}
