// Engine-level tests of the triangulated (mesh) walls against analytic mechanics (model.md
// sections 2 and 4): one contact whatever the triangulation, restitution equal to the analytic
// plane's, sliding / rolling / sticking on an incline, the wall velocity of the spinning pan,
// and a bed that stays inside the rotating tilted pan.
//
// Common scene: one sphere type (2600 kg/m^3), k_n = 1000 N/m, k_t = 2/7 k_n, gravity -z.
// With a wall m* = m; a 2 mm radius sphere has m = 8.71e-5 kg, w0 = sqrt(k/m) = 3388 rad/s
// and, for e = 0.1 (damping ratio zeta = |ln e| / sqrt(pi^2 + ln^2 e) = 0.591), transients
// decay as exp(-zeta w0 t) = exp(-2000 t/s): after 0.05 s they are below round-off.
//
// Non-rotating bodies: a few tests set inv_inertia = 0, which the integrator treats as infinite
// moment of inertia (w stays 0). That gives a sliding "block" with one contact point, the body
// Coulomb's law of a block on an incline, or co-rotation on a turntable, applies to; a free
// sphere without rolling resistance rolls instead (see the comments at each test).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "geometry/mesh_generators.hpp"
#include "geometry/wall_mesh.hpp"
#include "helpers.hpp"

namespace pellet {
namespace {

constexpr double kG = 9.81;
constexpr double kPi = law::kPi;
constexpr double kK = 1000;  // N/m
constexpr double kDensity = 2600;
constexpr double kR = 0.002;  // sphere radius (m)

double sphere_mass(double r) { return kDensity * 4.0 / 3.0 * kPi * r * r * r; }

// Wall contact duration of a sphere of radius r (m* = m) for restitution e.
double wall_tc(double r, double e) {
  const double m = sphere_mass(r);
  return law::contact_duration(kK, m, law::damping_factor(e) * std::sqrt(m * kK));
}

System make_scene(double e, double mu, double dt, bool clamp = true) {
  System s;
  s.contacts = ContactTable(1, 1, law::make_material(kK, 2.0 / 7.0 * kK, e, mu, clamp));
  s.gravity = {0, 0, -kG};
  s.dt = dt;
  s.pairs.configure(2e-4, 0.0);
  s.walls.configure(4e-4, 0.0);
  return s;
}

// 0.4 m square plate in z = 0; divisions = 1: 2 triangles, 20: 800 triangles (cells of 2 cm,
// vertex (0, 0) shared by 6 triangles), 40: 3200 triangles.
std::shared_ptr<const WallMesh> plate(int divisions) {
  return std::make_shared<const WallMesh>(make_plate(0.4, divisions));
}

void add_mesh(System& s, std::shared_ptr<const WallMesh> mesh, const PanMotion& motion = {}) {
  MeshWall w;
  w.mesh = std::move(mesh);
  w.motion = motion;
  s.walls.meshes.push_back(w);
}

// Runs until s.time reaches t_end, calling each() after every step.
template <class F>
void run_until(System& s, Stepper<NoCohesion>& st, double t_end, F&& each) {
  if (!s.primed) st.prime(s);
  while (s.time < t_end - 0.5 * s.dt) {
    st.step(s);
    each();
  }
}

// Wall force on particle i of a scene without particle pairs: total force minus gravity.
Vec3 wall_force(const System& s, size_t i) {
  return s.particles.f[i] - s.particles.mass[i] * s.gravity;
}

// Touching wall contacts of particle i at the current (prepared) time.
int touching_contacts(const System& s, size_t i) {
  WallHit hits[kMaxWallHits];
  const int n = s.walls.hits(s.particles.x[i], s.particles.radius[i], s.particles.type[i],
                             s.walls.near_slot(i), hits, kMaxWallHits);
  int touching = 0;
  for (int h = 0; h < n; ++h) touching += hits[h].overlap > 0;
  return touching;
}

// ---------------------------------------------------------------------------------------------
// 0. The back-side push-back acts on a particle that came through the wall, not on one that is
// behind it without having been in front (it went over an open rim and falls down outside).

TEST(MeshWallBackSide, ParticleBehindWithoutHistoryFeelsNoForce) {
  System s = make_scene(0.1, 0.5, wall_tc(kR, 0.1) / 50);
  s.gravity = {0, 0, 0};
  add_mesh(s, plate(20));
  // Centre 1 mm behind the plate (z = 0, particle side z > 0): inside the back-side reach.
  s.particles.add({0.013, -0.021, -0.001}, kR, kDensity, 0);
  Stepper<NoCohesion> st;
  double fmax = 0;
  run_until(s, st, 200 * s.dt, [&] { fmax = std::max(fmax, norm(wall_force(s, 0))); });
  EXPECT_EQ(fmax, 0.0);
  EXPECT_EQ(s.particles.x[0].z, -0.001);
}

TEST(MeshWallBackSide, ParticlePushedThroughFromTheFrontIsPushedBack) {
  System s = make_scene(0.1, 0.5, wall_tc(kR, 0.1) / 50);
  s.gravity = {0, 0, 0};
  add_mesh(s, plate(20));
  // Starts touching the front and is driven through at 20 m/s: the spring must stop it and send
  // it back to the particle side (z > 0), having crossed behind the plate on the way (the
  // damped peak overlap at 20 m/s is ~3 mm > R; 1.5 mm was measured at 10 m/s).
  s.particles.add({0.013, -0.021, 0.99 * kR}, kR, kDensity, 0, {0, 0, -20.0});
  Stepper<NoCohesion> st;
  double zmin = 1;
  run_until(s, st, 2 * wall_tc(kR, 0.1), [&] { zmin = std::min(zmin, s.particles.x[0].z); });
  EXPECT_LT(zmin, 0.0) << "the test should drive the centre behind the plate";
  EXPECT_GT(s.particles.x[0].z, kR * 0.5);
  EXPECT_GT(s.particles.v[0].z, 0.0);
}

// ---------------------------------------------------------------------------------------------
// 1. One contact, the same force, whatever the triangulation.

struct RestRun {
  std::vector<double> fz;  // wall normal force history (N)
  Vec3 f_end;              // final wall force (N)
  int contacts;            // touching contacts at the end
};

// A sphere released at rest touching z = 0 at (x, y) settles on a plane (mesh == nullptr) or a
// mesh plate. e = 0.1, dt = t_c / 50, 0.05 s: the residual motion is ~exp(-100).
RestRun rest_on(std::shared_ptr<const WallMesh> mesh, double x, double y) {
  System s = make_scene(0.1, 0.5, wall_tc(kR, 0.1) / 50);
  if (mesh)
    add_mesh(s, std::move(mesh));
  else
    s.walls.planes.push_back({{0, 0, 0}, {0, 0, 1}, 0});
  s.particles.add({x, y, kR}, kR, kDensity, 0);
  Stepper<NoCohesion> st;
  RestRun r;
  run_until(s, st, 0.05, [&] { r.fz.push_back(wall_force(s, 0).z); });
  r.f_end = wall_force(s, 0);
  r.contacts = touching_contacts(s, 0);
  return r;
}

TEST(MeshWallRest, OneContactSameForceWhateverTheTriangulation) {
  const double mg = sphere_mass(kR) * kG;
  struct Where {
    const char* name;
    double x, y;
  };
  // On the 2-triangle plate every point is a face interior or on its diagonal edge; on the
  // 800-triangle plate: (0.013, 0.004) is inside a face, (0, 0) is a vertex shared by 6
  // triangles, (0.0071, 0.0071) is on a diagonal edge, (0.013, 0) on an axis-parallel edge.
  const Where where[] = {{"face", 0.013, 0.004},
                         {"vertex", 0, 0},
                         {"diagonal edge", 0.0071, 0.0071},
                         {"axis edge", 0.013, 0}};
  const auto coarse = plate(1), fine = plate(20);
  ASSERT_EQ(coarse->triangle_count(), 2u);
  ASSERT_EQ(fine->triangle_count(), 800u);
  for (const Where& w : where) {
    const RestRun ref = rest_on(nullptr, w.x, w.y);
    for (const auto& mesh : {coarse, fine}) {
      const RestRun r = rest_on(mesh, w.x, w.y);
      SCOPED_TRACE(std::string(w.name) + ", " + std::to_string(mesh->triangle_count()) +
                   " triangles");
      EXPECT_EQ(r.contacts, 1);
      // The whole settling history, not only the end state: a double-counted contact or a
      // contact that blinks at an edge would show at once. The normal is exactly +z on a face
      // and +z to ~1e-14 at an edge or vertex, so the histories agree to round-off.
      ASSERT_EQ(r.fz.size(), ref.fz.size());
      double diff = 0;
      for (size_t k = 0; k < r.fz.size(); ++k)
        diff = std::max(diff, std::fabs(r.fz[k] - ref.fz[k]));
      EXPECT_LE(diff, 1e-12 * mg);
      // Settled: the residual oscillation is exp(-2000 * 0.05) ~ 1e-44, so the wall carries the
      // weight to round-off.
      EXPECT_NEAR(r.f_end.z, mg, 1e-12 * mg);
      EXPECT_LE(std::hypot(r.f_end.x, r.f_end.y), 1e-12 * mg);
    }
    EXPECT_NEAR(ref.f_end.z, mg, 1e-12 * mg);
  }
}

// A sphere slides and then rolls across the 800-triangle plate, crossing edges and vertices (one
// path runs exactly along the diagonal edges through the vertices): its trajectory equals the
// one on the analytic plane, so the tangential spring is handed over intact from triangle to
// triangle (the wall-history slot follows the contact) and no edge adds a force.
TEST(MeshWallRest, SlidingAcrossEdgesAndVerticesMatchesPlane) {
  struct Path {
    Vec3 x0, v0;
  };
  const double m = sphere_mass(kR), delta = m * kG / kK;
  const Path paths[] = {{{-0.1, -0.1, kR - delta}, {0.3, 0.3, 0}},
                        {{-0.1, -0.031, kR - delta}, {0.31, 0.12, 0}}};
  for (const Path& path : paths) {
    auto simulate = [&](bool mesh) {
      System s = make_scene(0.1, 0.3, wall_tc(kR, 0.1) / 50);
      if (mesh)
        add_mesh(s, plate(20));
      else
        s.walls.planes.push_back({{0, 0, 0}, {0, 0, 1}, 0});
      s.particles.add(path.x0, kR, kDensity, 0, path.v0);
      Stepper<NoCohesion> st;
      double fz_min = 1e9, fz_max = -1e9;
      int max_contacts = 0;
      run_until(s, st, 0.3, [&] {
        const double fz = wall_force(s, 0).z;
        fz_min = std::min(fz_min, fz);
        fz_max = std::max(fz_max, fz);
        if (mesh) max_contacts = std::max(max_contacts, touching_contacts(s, 0));
      });
      return std::tuple{s.particles.x[0], s.particles.v[0], s.particles.w[0],
                        fz_min,           fz_max,           max_contacts};
    };
    const auto [xp, vp, wp, fminp, fmaxp, cp] = simulate(false);
    const auto [xm, vm, wm, fminm, fmaxm, cm] = simulate(true);
    (void)cp;
    EXPECT_EQ(cm, 1);
    EXPECT_LE(norm(xm - xp), 1e-12) << "positions (m)";
    EXPECT_LE(norm(vm - vp), 1e-10 * norm(vp)) << "velocities";
    EXPECT_LE(norm(wm - wp), 1e-10 * norm(wp)) << "spins";
    // It really travelled: slip first, then rolling at v = 5/7 v0 (the sliding phase conserves
    // the angular momentum about the contact point, m v0 R = (m R^2 + I) v).
    EXPECT_NEAR(norm(vm), 5.0 / 7.0 * norm(path.v0), 1e-3 * norm(path.v0));
    EXPECT_NEAR(fminm, fminp, 1e-12 * m * kG);
    EXPECT_NEAR(fmaxm, fmaxp, 1e-12 * m * kG);
  }
}

// ---------------------------------------------------------------------------------------------
// 2. Restitution off a mesh plate equals the analytic plane's.

// Head-on drop without gravity at v0 = 0.5 m/s, dt = t_c / 400, unclamped dashpot (so the
// analytic restitution is exactly e; 400 steps for the reason given in test_collision);
// returns v_after / v0.
double drop(std::shared_ptr<const WallMesh> mesh, double x, double y, double e) {
  const double v0 = 0.5;
  System s = make_scene(e, 0.5, wall_tc(kR, e) / 400, /*clamp=*/false);
  s.gravity = {0, 0, 0};
  // The damping derived for the discrete scheme at dt, as scenes do.
  derive_discrete_damping(s.contacts, {kDensity * 4.0 / 3.0 * law::kPi * kR * kR * kR}, true, s.dt,
                          s.dashpot);
  if (mesh)
    add_mesh(s, std::move(mesh));
  else
    s.walls.planes.push_back({{0, 0, 0}, {0, 0, 1}, 0});
  s.particles.add({x, y, kR + 1e-5}, kR, kDensity, 0, {0, 0, -v0});
  Stepper<NoCohesion> st;
  st.prime(s);
  bool touched = false;
  for (int it = 0; it < 100000; ++it) {
    st.step(s);
    const bool touching = s.particles.x[0].z < kR;
    touched = touched || touching;
    if (touched && !touching) break;
  }
  EXPECT_TRUE(touched);
  return s.particles.v[0].z / v0;
}

class MeshWallRestitution : public ::testing::TestWithParam<double> {};

TEST_P(MeshWallRestitution, EqualsPlaneWall) {
  const double e = GetParam();
  const double ref = drop(nullptr, 0.013, 0.004, e);
  // The engine's own accuracy against the analytic value (test_collision: 1 % at 400 steps).
  EXPECT_NEAR(ref, e, 0.01 * e);
  const auto coarse = plate(1), fine = plate(20);
  const struct {
    std::shared_ptr<const WallMesh> mesh;
    double x, y;
    const char* what;
  } cases[] = {{coarse, 0.013, 0.004, "2 triangles, face"},
               {coarse, 0.0071, 0.0071, "2 triangles, edge"},
               {fine, 0.013, 0.004, "800 triangles, face"},
               {fine, 0.0071, 0.0071, "800 triangles, edge"},
               {fine, 0, 0, "800 triangles, 6-triangle vertex"}};
  for (const auto& c : cases) {
    const double r = drop(c.mesh, c.x, c.y, e);
    // Required: within 0.5 % of the plane. The mesh normal is +z to round-off, so in fact the
    // two agree to ~1e-12.
    EXPECT_NEAR(r, ref, 0.005 * ref) << c.what;
    EXPECT_NEAR(r, ref, 1e-10 * ref) << c.what;
  }
}

INSTANTIATE_TEST_SUITE_P(Restitution, MeshWallRestitution, ::testing::Values(0.1, 0.5, 0.9));

// ---------------------------------------------------------------------------------------------
// 3. Inclined mesh plate (3200 triangles, tilted by PanMotion::tilt = a about world x, omega = 0).
//
// Physics (Coulomb friction, no rolling resistance), sphere released at rest:
//  - mu >= (2/7) tan a: rolls without slipping, a_c = (5/7) g sin a, static friction
//    (2/7) m g sin a <= mu m g cos a;
//  - mu <  (2/7) tan a: slides, a_c = g (sin a - mu cos a), spin-up dw/dt = mu m g cos a R / I
//    = (5/2) mu g cos a / R; the slip grows, so it slides for good.
// A free sphere never sticks on an incline. A non-rotating body (inv_inertia = 0, a "block")
// sticks when tan a <= mu (its speed stays 0, its creep is bounded by the static spring
// deflection m g sin a / k_t) and slides with g (sin a - mu cos a) when tan a > mu.

struct InclineRun {
  double accel;    // centre acceleration down the slope, from v(0.2 s) - v(0.05 s) (m/s^2)
  double spin_up;  // d|w|/dt over the same interval (rad/s^2)
  double slip;     // |contact point velocity| at the end (m/s)
  double lateral;  // largest velocity component across the slope (m/s)
  double creep;    // displacement between 0.05 s and 0.2 s (m)
  double v_end;    // speed at the end (m/s)
  int max_contacts;
};

InclineRun incline(double angle, double mu, bool rotating) {
  const double t1 = 0.05, t2 = 0.2;
  System s = make_scene(0.1, mu, wall_tc(kR, 0.1) / 50);
  PanMotion tilt;
  tilt.tilt = angle;
  add_mesh(s, plate(40), tilt);
  const PanPose pose = pan_pose_at(tilt, 0);
  const Vec3 n = pose.dir_to_world({0, 0, 1});
  const Vec3 down = pose.dir_to_world({0, -1, 0});  // body -y points down the slope
  const Vec3 across = pose.dir_to_world({1, 0, 0});
  const double m = sphere_mass(kR);
  // At rest in its equilibrium overlap, at a generic spot of a cell, 15 cm up the slope.
  s.particles.add(pose.to_world({0.0037, 0.15, kR - m * kG * std::cos(angle) / kK}), kR, kDensity,
                  0);
  if (!rotating) s.particles.inv_inertia[0] = 0;
  Stepper<NoCohesion> st;
  InclineRun r{};
  Vec3 x1, v1, w1;
  run_until(s, st, t1, [] {});
  const double time1 = s.time;  // within dt/2 of t1
  x1 = s.particles.x[0];
  v1 = s.particles.v[0];
  w1 = s.particles.w[0];
  run_until(s, st, t2, [&] {
    r.lateral = std::max(r.lateral, std::fabs(dot(s.particles.v[0], across)));
    r.max_contacts = std::max(r.max_contacts, touching_contacts(s, 0));
  });
  const Vec3 v2 = s.particles.v[0], w2 = s.particles.w[0];
  const double span = s.time - time1;
  r.accel = dot(v2 - v1, down) / span;
  r.spin_up = (norm(w2) - norm(w1)) / span;
  r.slip = norm(v2 - kR * cross(w2, n));
  r.creep = norm(s.particles.x[0] - x1);
  r.v_end = norm(v2);
  return r;
}

TEST(MeshWallIncline, SphereRollsWithFiveSeventhsGSinA) {
  const double a = 30 * kPi / 180, mu = 0.5;  // (2/7) tan a = 0.165 < mu: rolls
  const InclineRun r = incline(a, mu, true);
  const double expected = 5.0 / 7.0 * kG * std::sin(a);
  // After t1 = 0.05 s the start transient is exp(-100); uniform acceleration is integrated
  // exactly by velocity Verlet, so 1e-6 leaves room only for round-off (measured < 1e-9) and
  // catches a spring lost at an edge (the sphere would slip: a -> g (sin a - mu cos a)).
  EXPECT_NEAR(r.accel, expected, 1e-6 * expected);
  EXPECT_NEAR(r.spin_up, expected / kR, 1e-6 * expected / kR);  // rolling: w = v / R
  EXPECT_LE(r.slip, 1e-6 * r.v_end);
  EXPECT_LE(r.lateral, 1e-9);
  EXPECT_EQ(r.max_contacts, 1);
}

TEST(MeshWallIncline, SphereSlidesWithCoulombFriction) {
  const double a = 30 * kPi / 180, mu = 0.1;  // (2/7) tan a = 0.165 > mu: slides
  const InclineRun r = incline(a, mu, true);
  const double expected = kG * (std::sin(a) - mu * std::cos(a));
  // While sliding the friction is exactly mu F_n and F_n = m g cos a: exact after the transient.
  EXPECT_NEAR(r.accel, expected, 1e-6 * expected);
  const double spin_up = 2.5 * mu * kG * std::cos(a) / kR;
  EXPECT_NEAR(r.spin_up, spin_up, 1e-6 * spin_up);
  EXPECT_GT(r.slip, 0.1);  // the slip grows: it is still sliding
  EXPECT_LE(r.lateral, 1e-9);
}

TEST(MeshWallIncline, BlockSlidesWhenTanAExceedsMu) {
  const double a = 30 * kPi / 180, mu = 0.3;  // tan a = 0.577 > mu
  const InclineRun r = incline(a, mu, false);
  const double expected = kG * (std::sin(a) - mu * std::cos(a));
  EXPECT_NEAR(r.accel, expected, 1e-6 * expected);
  EXPECT_LE(r.lateral, 1e-9);
}

TEST(MeshWallIncline, BlockSticksWhenTanABelowMu) {
  const double a = 30 * kPi / 180, mu = 0.7;  // tan a = 0.577 < mu
  const InclineRun r = incline(a, mu, false);
  const double m = sphere_mass(kR);
  // The static spring deflection m g sin a / k_t = 1.5 um is reached in the first
  // milliseconds; afterwards the body does not creep at all (the spring holds a constant force).
  EXPECT_LE(r.v_end, 1e-9);
  EXPECT_LE(r.creep, 1e-3 * m * kG * std::sin(a) / (2.0 / 7.0 * kK));
}

// The wall history (one row per mesh candidate, core/wall_history.hpp) follows its particle
// through candidate rebuilds and reorderings: the sticking block of the test above, with fast
// particles flying far above the plate so that both lists are rebuilt every few steps and the
// particles are reordered along the space-filling curve at every pair-list build. A spring
// lost once would let the block slip by ~ m g sin a / k_t = 1.5 um; it must not move at all.
TEST(MeshWallHistory, BlockSticksThroughCandidateRebuildsAndReorders) {
  const double a = 30 * kPi / 180, mu = 0.7, t1 = 0.05, t2 = 0.12;
  System s = make_scene(0.1, mu, wall_tc(kR, 0.1) / 50);
  s.reorder_every = 1;
  PanMotion tilt;
  tilt.tilt = a;
  add_mesh(s, plate(40), tilt);
  const PanPose pose = pan_pose_at(tilt, 0);
  const double m = sphere_mass(kR);
  s.particles.add(pose.to_world({0.0037, 0.15, kR - m * kG * std::cos(a) / kK}), kR, kDensity, 0);
  s.particles.inv_inertia[0] = 0;
  const auto block = s.particles.id[0];
  // Flyers 5 cm above the plate, 1 cm apart across the slope, crossing at +-3 m/s: out of the
  // walls' and each other's reach, they move 0.06 mm a step.
  for (int k = 0; k < 6; ++k) {
    const double dir = k % 2 ? -1 : 1;
    s.particles.add(pose.to_world({-0.15 * dir, 0.01 * k + 0.12, 0.05}), kR, kDensity, 0,
                    pose.dir_to_world({3 * dir, 0, 0.6}));
  }
  auto index_of_block = [&] {
    for (size_t i = 0; i < s.particles.size(); ++i)
      if (s.particles.id[i] == block) return i;
    return size_t(-1);
  };
  Stepper<NoCohesion> st;
  run_until(s, st, t1, [] {});
  const Vec3 x1 = s.particles.x[index_of_block()];
  const size_t wall_builds = s.walls.builds(), pair_builds = s.pairs.builds();
  size_t moves = 0, last = index_of_block();
  double v_max = 0;
  run_until(s, st, t2, [&] {
    const size_t i = index_of_block();
    moves += i != last;
    last = i;
    v_max = std::max(v_max, norm(s.particles.v[i]));
  });
  const size_t i = index_of_block();
  EXPECT_GE(s.walls.builds() - wall_builds, 100u);
  EXPECT_GE(s.pairs.builds() - pair_builds, 100u);
  EXPECT_GE(moves, 3u) << "the block's index must change (reordering) during the run";
  EXPECT_LE(v_max, 1e-9);
  EXPECT_LE(norm(s.particles.x[i] - x1), 1e-3 * m * kG * std::sin(a) / (2.0 / 7.0 * kK));
  ASSERT_GE(wall_history_row(s, i), 0);
  const WallSlot* sl = s.wall_history.of(size_t(wall_history_row(s, i)));
  double spring = 0;
  for (int k = 0; k < kWallSlots; ++k) spring = std::max(spring, norm(sl[k].spring));
  const double static_spring = m * kG * std::sin(a) / (2.0 / 7.0 * kK);
  EXPECT_NEAR(spring, static_spring, 1e-6 * static_spring);
}

// ---------------------------------------------------------------------------------------------
// 4 and 6. The spinning pan: wall velocity omega x r, co-rotation, carry-up in the tilted pan.

constexpr double kPanD = 0.28, kPanH = 0.07;
constexpr int kPanSegments = 64;
const double kOmega = 39 * 2 * kPi / 60;  // 39 rpm (rad/s)

std::shared_ptr<const WallMesh> pan_mesh() {
  static const auto mesh =
      std::make_shared<const WallMesh>(make_pan(kPanD, kPanH, kPanSegments, 8));
  return mesh;
}

// A body that cannot rotate (inv_inertia = 0) placed at rest on the bottom of the untilted pan
// spinning at 39 rpm, 8 cm from the axis: kinetic friction mu g drags it up to the wall velocity
// within ~ omega r / (mu g) = 0.07 s; then static friction supplies the centripetal force
// m omega^2 r (1.3 m/s^2 < mu g = 4.9 m/s^2) and it co-rotates: its angle about the axis
// advances as omega t and v = omega x r.
TEST(MeshWallPan, NonRotatingBodyCoRotatesWithSpinningPan) {
  System s = make_scene(0.1, 0.5, wall_tc(kR, 0.1) / 50);
  PanMotion spin;
  spin.omega = kOmega;
  add_mesh(s, pan_mesh(), spin);
  const double m = sphere_mass(kR), r0 = 0.08;
  s.particles.add({r0, 0, kR - m * kG / kK}, kR, kDensity, 0);
  s.particles.inv_inertia[0] = 0;
  Stepper<NoCohesion> st;
  const Vec3 axis{0, 0, kOmega};
  run_until(s, st, 0.3, [] {});
  const auto angle = [&] { return std::atan2(s.particles.x[0].y, s.particles.x[0].x); };
  const double lag0 = angle() - kOmega * s.time;
  const double rho0 = std::hypot(s.particles.x[0].x, s.particles.x[0].y);
  double max_dv = 0, max_lag = 0, max_drho = 0;
  run_until(s, st, 1.5, [&] {
    const Vec3 vw = cross(axis, s.particles.x[0]);
    max_dv = std::max(max_dv, norm(s.particles.v[0] - vw));
    const double lag = std::remainder(angle() - kOmega * s.time - lag0, 2 * kPi);
    max_lag = std::max(max_lag, std::fabs(lag));
    max_drho =
        std::max(max_drho, std::fabs(std::hypot(s.particles.x[0].x, s.particles.x[0].y) - rho0));
  });
  // Held by the tangential spring, whose history is kept in the (non-rotating) world frame:
  // to keep the centripetal spring force turning with the body, the contact must slip at
  // omega |xi| = omega m omega^2 r / k_t ~ 2e-6 m/s, i.e. 5e-6 of the wall speed (plus the
  // tangential dashpot's share). Tolerances: 1e-4 of omega r in velocity, 1e-4 rad in angle
  // and 10 um in radius over 1.2 s (a full revolution).
  const double vwall = kOmega * rho0;
  EXPECT_GT(rho0, 0.05);
  EXPECT_LT(rho0, 0.13);
  EXPECT_LE(max_dv, 1e-4 * vwall);
  EXPECT_LE(max_lag, 1e-4);
  EXPECT_LE(max_drho, 1e-5);
}

// A free sphere on a spinning flat turntable does NOT co-rotate: without rolling resistance,
// rolling without slip gives I dw/dt = -R n x F, m dv/dt = F, and differentiating the no-slip
// condition v - R w x n = Omega x r yields dv/dt = (2/7) Omega x v: its centre moves on a
// circle at angular rate (2/7) Omega in the lab frame, at constant speed (a classic result,
// e.g. Weltner, Am. J. Phys. 47 (1979) 984). The wall velocity (item 6) shows in the no-slip
// condition: the sphere's contact point moves with the wall material, omega x r_contact.
TEST(MeshWallPan, FreeSphereOnSpinningPanRollsAtTwoSeventhsOmega) {
  System s = make_scene(0.1, 0.5, wall_tc(kR, 0.1) / 50);
  PanMotion spin;
  spin.omega = kOmega;
  add_mesh(s, pan_mesh(), spin);
  const double m = sphere_mass(kR);
  s.particles.add({0.06, 0, kR - m * kG / kK}, kR, kDensity, 0);
  Stepper<NoCohesion> st;
  const Vec3 axis{0, 0, kOmega}, n{0, 0, 1};
  // Slip phase: the slip decays at (7/2) mu g = 17 m/s^2 from omega r = 0.25 m/s: 0.015 s.
  run_until(s, st, 0.1, [] {});
  const Vec3 v1 = s.particles.v[0];
  const double t1 = s.time;
  double max_slip = 0, max_dspeed = 0, max_rho = 0;
  run_until(s, st, 2.0, [&] {
    const ParticleStore& p = s.particles;
    const Vec3 contact{p.x[0].x, p.x[0].y, 0};
    const Vec3 slip = p.v[0] - kR * cross(p.w[0], n) - cross(axis, contact);
    max_slip = std::max(max_slip, norm(slip));
    max_dspeed = std::max(max_dspeed, std::fabs(norm(p.v[0]) - norm(v1)));
    max_rho = std::max(max_rho, std::hypot(p.x[0].x, p.x[0].y));
  });
  const Vec3 v2 = s.particles.v[0];
  // Turning angle of the velocity, unwrapped with the expected rate.
  const double expected = 2.0 / 7.0 * kOmega;
  const double turned = std::atan2(cross(v1, v2).z, dot(v1, v2));
  const double dt = s.time - t1;
  const double rate = (turned + 2 * kPi * std::round((expected * dt - turned) / (2 * kPi))) / dt;
  // The turning spring force needs the same tiny contact slip as above (~1e-7 m/s here, the
  // friction is only (2/7) m omega |v|); its effect on the rate is far below 1e-5 (measured
  // 1.2e-7).
  EXPECT_NEAR(rate, expected, 1e-5 * expected);
  EXPECT_LE(max_slip, 1e-4 * kOmega * 0.06);
  EXPECT_LE(max_dspeed, 1e-3 * norm(v1));
  EXPECT_LT(max_rho, kPanD / 2 - kR);  // it stayed on the bottom, clear of the rim
}

// Pan tilted by 50 deg spinning at 39 rpm (mu = 0.484, Table 1); a particle released at rest at
// the lowest point of the bottom, in the corner with the rim. Tilted (non-spinning) frame: axis z,
// in-plane gravity (0, -g sin b), position angle phi, the lowest point at phi = -90 deg; the pan
// carries the particle towards phi = 0 (up the rising side).
//
// Non-rotating body (inv_inertia = 0): it cannot match both walls (their speeds at the two
// contact points differ by omega r), so the rim contact slides (kinetic friction mu N_r,
// forwards) while the bottom contact sticks and carries it round on the circle of its centre
// radius rho. Per unit mass, N_b = g cos b, N_r = omega^2 rho - g sin b sin phi + F_rho, and the
// bottom must hold the tangential load c - mu F_rho with c = g sin b cos phi - mu (omega^2 rho -
// g sin b sin phi), within |(F_rho, c - mu F_rho)| <= mu g cos b. F_rho (the radial part of the
// bottom's static friction) is statically indeterminate: with F_rho = 0 it slips where
// c = mu g cos b (phi_0 = -34.2 deg), and no F_rho can hold it beyond c = mu g cos b
// sqrt(1 + mu^2) (phi_1 = -31.5 deg). So slip must start in [phi_0, phi_1] (plus the detection
// lag, ~0.45 deg for the 1e-4 threshold, and the facets' tilt of the rim force, ~0.16 deg with
// 1024 facets); the engine gives -31.2 deg (the creeping contact finds the most favourable F_rho).
// Then the body overshoots (it still moves at ~omega rho) and falls back.
//
// Free sphere: rolling without slip at both contacts leaves its speed along the corner free (two
// no-slip conditions, six unknowns), so the walls do not lock it: only the initial slip lifts it
// a little (~6 mm), then it rolls back. Checked: it rises above its start and descends again.
double slip_angle(double limit_per_g, double rho) {
  const double b = 50 * kPi / 180, mu = 0.484;
  auto f = [&](double phi) {
    return std::sin(b) * std::cos(phi) -
           mu * (kOmega * kOmega * rho / kG - std::sin(b) * std::sin(phi)) - limit_per_g;
  };
  double lo = -kPi / 2, hi = 0;  // f(lo) < 0 < f(hi)
  for (int it = 0; it < 100; ++it) (f(0.5 * (lo + hi)) < 0 ? lo : hi) = 0.5 * (lo + hi);
  return lo;
}

TEST(MeshWallPan, TiltedPanCarriesParticleUpAndItFallsBack) {
  const int segments = 1024;  // fine rim facets: their tilt shifts the slip angle by < 0.2 deg
  const auto fine_pan = std::make_shared<const WallMesh>(make_pan(kPanD, kPanH, segments, 8, 4));
  const double rim = kPanD / 2 * std::cos(kPi / segments);  // facet midpoint radius
  const double mu = 0.484, beta = 50 * kPi / 180;
  for (bool rotating : {true, false}) {
    SCOPED_TRACE(rotating ? "free sphere" : "non-rotating body");
    System s = make_scene(0.1, mu, wall_tc(kR, 0.1) / 50);
    PanMotion pan;
    pan.tilt = beta;
    pan.omega = kOmega;
    add_mesh(s, fine_pan, pan);
    // Body -y is downhill at t = 0 (phase0 = 0): the lowest point of the rim.
    const PanPose pose0 = pan_pose_at(pan, 0);
    s.particles.add(pose0.to_world({0, -(rim - kR - 1e-5), kR + 1e-5}), kR, kDensity, 0);
    if (!rotating) s.particles.inv_inertia[0] = 0;
    Stepper<NoCohesion> st;
    const Mat3 tilted_to_world = tilt_rotation(beta);
    const double z0 = s.particles.x[0].z;
    double z_max = z0, z_after = z0, rho_max = 0, zb_min = 1e9;
    double stuck_since = -1, phi_slip = 0, stuck_rho = 0;
    bool slipped = false;
    run_until(s, st, 1.2, [&] {
      const double z = s.particles.x[0].z;
      if (z > z_max) z_max = z_after = z;
      z_after = std::min(z_after, z);
      const PanPose pose = pan_pose_at(pan, s.time);
      const Vec3 xb = pose.to_body(s.particles.x[0]);
      rho_max = std::max(rho_max, std::hypot(xb.x, xb.y));
      zb_min = std::min(zb_min, xb.z);
      // Stuck to the bottom: moving with the wall material under it.
      const Vec3 vw = pose.wall_velocity(pose.to_world({xb.x, xb.y, 0}));
      if (slipped) return;
      if (norm(s.particles.v[0] - vw) < 1e-4 * norm(vw)) {
        if (stuck_since < 0) stuck_since = s.time;
        stuck_rho = std::hypot(xb.x, xb.y);
      } else if (stuck_since >= 0 && s.time - stuck_since > 0.05) {
        slipped = true;
        const Vec3 xt = tilted_to_world.transposed() * s.particles.x[0];
        phi_slip = std::atan2(xt.y, xt.x);
      } else {
        stuck_since = -1;
      }
    });
    std::printf("[ mesh ] %s: z0 %.4f m, highest %.4f m, lowest after it %.4f m\n",
                rotating ? "sphere" : "block", z0, z_max, z_after);
    EXPECT_LT(rho_max, kPanD / 2);
    EXPECT_GT(zb_min, 0);
    if (rotating) {
      EXPECT_GT(z_max - z0, kR);  // measured 5.8 mm
      EXPECT_LT(z_after, z_max - kR);
      continue;
    }
    EXPECT_GT(z_max - z0, 0.05);  // measured 10.1 cm
    EXPECT_LT(z_after, z_max - 0.05);
    ASSERT_TRUE(slipped) << "never stuck for 0.05 s and then slipped";
    const double phi0 = slip_angle(mu * std::cos(beta), stuck_rho);
    const double phi1 = slip_angle(mu * std::cos(beta) * std::sqrt(1 + mu * mu), stuck_rho);
    const double deg = kPi / 180;
    std::printf("[ mesh ] block slips at phi = %.2f deg (bounds %.2f, %.2f deg)\n", phi_slip / deg,
                phi0 / deg, phi1 / deg);
    EXPECT_GE(phi_slip, phi0 - 0.2 * deg);
    EXPECT_LE(phi_slip, phi1 + 1.0 * deg);
  }
}

// ---------------------------------------------------------------------------------------------
// 5. A bed in the rotating tilted pan loses no particle through the mesh.

// Triangles of mesh 0 within particle i's radius of its body-frame centre xb (a fresh tree
// query), and how many of them are missing from its wall candidates.
std::pair<size_t, size_t> touched_but_not_candidates(const System& s, size_t i, const Vec3& xb) {
  std::vector<uint32_t> touched;
  s.walls.meshes[0].mesh->triangles_near(xb, s.particles.radius[i], touched);
  const int64_t slot = s.walls.near_slot(i);
  if (slot < 0) return {touched.size(), touched.size()};
  const auto [first, last] = s.walls.candidates(slot, 0);
  size_t missed = 0;
  for (uint32_t t : touched) missed += std::find(first, last, t) == last;
  return {touched.size(), missed};
}

struct BedRun {
  size_t particles = 0;
  size_t outside = 0;   // centre crossed the rim or the bottom, or above the rim top
  double min_zb = 1e9;  // lowest body-frame centre height minus its radius (m)
  double max_rho = 0;   // largest body-frame centre radius plus its radius (m)
  double max_zb = 0;    // highest body-frame centre (m)
  double seconds = 0;   // wall-clock time of the run
  uint64_t steps = 0;
  size_t checked_triangles = 0, missed_triangles = 0;  // with check_candidates
  size_t wall_builds = 0;
};

// n spheres of 2-4 mm diameter (radius uniform in [1, 2] mm), Table 1 contact parameters
// (k = 1000 N/m, e = 0.1, mu = 0.484), dt = t_c / 20 of the smallest pair (1.4e-5 s), placed on a
// loose lattice in the lower half of the 280 x 70 mm pan tilted by 50 deg and spinning at 39 rpm
// from the start: the layer avalanches into the low corner, forms a bed and is carried round.
// check_candidates: after every step, each particle's candidate triangles must hold every
// triangle within its radius (a fresh tree query); misses are counted in BedRun.
BedRun bed_in_pan(int n, double t_end, bool check_candidates = false) {
  const double r_min = 0.001, r_max = 0.002, mu = 0.484, e = 0.1;
  const double m_min = sphere_mass(r_min), mstar = m_min / 2;
  const double tc =
      law::contact_duration(kK, mstar, law::damping_factor(e) * std::sqrt(mstar * kK));
  System s = make_scene(e, mu, tc / 20);
  s.pairs.configure(0.4 * r_min, 0.0);
  s.walls.configure(0.4 * r_min, 0.0);
  PanMotion pan;
  pan.tilt = 50 * kPi / 180;
  pan.omega = kOmega;
  add_mesh(s, pan_mesh(), pan);
  const PanPose pose0 = pan_pose_at(pan, 0);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> radius(r_min, r_max), jitter(-1e-4, 1e-4);
  const double pitch = 2 * r_max + 2e-4, inner = kPanD / 2 * std::cos(kPi / kPanSegments);
  for (int layer = 0; static_cast<int>(s.particles.size()) < n; ++layer) {
    const double z = r_max + 1e-4 + pitch * layer;
    for (double y = -inner + pitch; y < 0.03 && static_cast<int>(s.particles.size()) < n;
         y += pitch)
      for (double x = -inner + pitch; x < inner && static_cast<int>(s.particles.size()) < n;
           x += pitch) {
        if (std::hypot(x, y) > inner - r_max - 2e-4) continue;
        s.particles.add(pose0.to_world({x + jitter(rng), y + jitter(rng), z}), radius(rng),
                        kDensity, 0);
      }
  }
  Stepper<NoCohesion> st;
  BedRun b;
  b.particles = s.particles.size();
  const auto start = std::chrono::steady_clock::now();
  std::vector<uint8_t> out(s.particles.size(), 0);
  run_until(s, st, t_end, [&] {
    const PanPose pose = pan_pose_at(pan, s.time);
    const ParticleStore& p = s.particles;
    for (size_t i = 0; i < p.size(); ++i) {
      const Vec3 xb = pose.to_body(p.x[i]);
      const double rho = std::hypot(xb.x, xb.y);
      b.min_zb = std::min(b.min_zb, xb.z - p.radius[i]);
      b.max_rho = std::max(b.max_rho, rho + p.radius[i]);
      b.max_zb = std::max(b.max_zb, xb.z);
      // The centre crossed the rim circle (which circumscribes the facets) or the bottom, or
      // the particle is above the rim top (thrown out of the open pan).
      if (rho >= kPanD / 2 || xb.z <= 0 || xb.z >= kPanH) out[p.id[i]] = 1;
      if (!check_candidates) continue;
      const auto [touched, missed] = touched_but_not_candidates(s, i, xb);
      b.checked_triangles += touched;
      b.missed_triangles += missed;
    }
    b.wall_builds = s.walls.builds();
  });
  b.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  b.steps = s.step;
  for (uint8_t o : out) b.outside += o;
  return b;
}

void expect_bed_inside(const BedRun& b) {
  std::printf(
      "[ mesh ] bed of %zu: %llu steps in %.1f s; lowest bottom gap %.3g m, largest "
      "rho + r %.6f m (rim %.4f), highest centre %.4f m\n",
      b.particles, static_cast<unsigned long long>(b.steps), b.seconds, b.min_zb, b.max_rho,
      kPanD / 2, b.max_zb);
  EXPECT_EQ(b.outside, 0u);
  // No centre crossed the wall (stronger than "body-frame radius <= R + r and z >= -r"). The
  // wall overlaps stay far below the smallest radius (measured: 65 um at the bottom, rho + r
  // exceeds the rim circle by 41 um, i.e. ~0.2 mm into a facet; 90 um and 52 um over two
  // revolutions); allow at most r_min = 1 mm.
  EXPECT_LE(b.max_rho, kPanD / 2 + 0.001);
  EXPECT_GE(b.min_zb, -0.001);
}

// Short variant: 2000 particles, 0.25 s, ~9 s on one core: the layer avalanches into the low
// corner at up to ~1 m/s (the hardest moment for the rim corner) and the bed forms.
TEST(MeshWallPanBed, BedStaysInsideShort) { expect_bed_inside(bed_in_pan(2000, 0.25)); }

// A small sphere flies straight at a plate from just beyond its candidate range (2 r + skin):
// the candidates are rebuilt once it has moved one skin, before it can touch (it needs r + skin).
// Skin > r here, so a rule that waited for two skins would let it reach the plate unseen.
TEST(MeshWallCandidates, SphereFlyingAtThePlateFindsItBeforeTouching) {
  const double r = 3e-4, skin = 5e-4, v = 0.5;
  System s = make_scene(0.5, 0.3, 2e-6);
  s.gravity = {};
  s.walls.configure(skin, 0.0);
  add_mesh(s, plate(4));
  s.particles.add({0.01, 0.02, 2 * r + 1.05 * skin}, r, kDensity, 0, {0, 0, -v});
  Stepper<NoCohesion> st;
  int touching_steps = 0, unseen = 0;
  run_until(s, st, 0.004, [&] {
    const auto [touched, missed] = touched_but_not_candidates(s, 0, s.particles.x[0]);
    touching_steps += touched > 0;
    unseen += static_cast<int>(missed);
  });
  EXPECT_GT(touching_steps, 10);
  EXPECT_EQ(unseen, 0);
  EXPECT_GT(s.particles.v[0].z, 0.1) << "it bounced";
}

// A sphere of radius kR moved along body-frame positions path(k), k = 0..steps, over the
// spinning (4.08 rad/s), tilted (40 deg) pan of 48 segments, one step of 1e-5 s per k. At each
// step its hits with the record (use_record: the stepper's) must equal those of a query without
// it, bit for bit; observe(quiet, hits, count) sees each step. skin: deep enough to keep the
// candidates for the whole way.
template <class Path, class Observe>
void expect_recorded_hits_equal_queries(double skin, int steps, Path path, Observe observe) {
  System s = make_scene(0.5, 0.3, 1e-5);
  PanMotion motion;
  motion.omega = 4.08;
  motion.tilt = 40 * kPi / 180;
  add_mesh(s, std::make_shared<const WallMesh>(make_pan(0.28, 0.07, 48, 6)), motion);
  s.walls.configure(skin, 0.0);
  s.particles.add(pan_pose_at(motion, 0).to_world(path(0)), kR, kDensity, 0);
  s.walls.build_candidates(s.particles, 0);
  ASSERT_GE(s.walls.near_slot(0), 0);
  for (int k = 0; k <= steps; ++k) {
    s.walls.prepare(k * 1e-5);
    const Vec3 x = s.walls.pose(0).to_world(path(k));
    WallHit a[kMaxWallHits], b[kMaxWallHits];
    const bool quiet = s.walls.quiet(x, s.walls.near_slot(0));
    const int na =
        s.walls.hits(x, kR, 0, s.walls.near_slot(0), a, kMaxWallHits, /*use_record=*/true);
    const int nb = s.walls.hits(x, kR, 0, s.walls.near_slot(0), b, kMaxWallHits);
    ASSERT_EQ(na, nb) << k;
    for (int h = 0; h < na; ++h) {
      ASSERT_EQ(a[h].overlap, b[h].overlap) << k;
      ASSERT_EQ(a[h].normal, b[h].normal) << k;
      ASSERT_EQ(a[h].point, b[h].point) << k;
      ASSERT_EQ(a[h].wall_velocity, b[h].wall_velocity) << k;
      ASSERT_EQ(a[h].behind, b[h].behind) << k;
    }
    EXPECT_TRUE(!quiet || na == 0) << k;
    observe(quiet, b, nb);
  }
}

// The stepper's hits skip a particle whose last query found no contact until it has moved its
// clearance: a sphere descending onto the pan in small steps gets the same hits as a query
// without the record, and is skipped while far (WallSet::quiet).
TEST(MeshWallCandidates, QuietParticlesGetTheSameHitsAsAQuery) {
  const Vec3 body0{0.05, 0.03, 0.012};  // 12 mm above the pan bottom (body frame)
  int quiet_steps = 0, touching_steps = 0;
  // Down to 1 mm into the bottom, turning with the pan.
  expect_recorded_hits_equal_queries(
      0.02, 4000,
      [&](int k) {
        return body0 - Vec3{0, 0, 0.013 * k / 4000.0};
      },
      [&](bool quiet, const WallHit* h, int n) {
        quiet_steps += quiet;
        touching_steps += n > 0 && h[0].overlap > 0;
      });
  EXPECT_GT(quiet_steps, 2000);    // skipped for most of the 10 mm approach
  EXPECT_GT(touching_steps, 200);  // and queried again once within reach
}

// A particle whose last query gave one front face contact gets that contact from the face
// alone until it has moved the query's margin (SingleFaceBound): a sphere pressed 0.1 mm into
// the bottom of the pan, dragged across it (over many triangles) into the rim corner and then
// along the rim (two contacts, over several rim facets), gets the same hits bit for bit as
// queries without the record.
TEST(MeshWallCandidates, FaceRecordsGetTheSameHitsAsAQuery) {
  // Body frame (m): across the bottom to 1.5 mm inside the rim's facets, then 0.5 rad along it.
  const double z = kR - 1e-4, rho = 0.1385, a0 = 0.3;
  const Vec3 from{0.02, 0.01, z}, corner{rho * std::cos(a0), rho * std::sin(a0), z};
  const int steps = 8000;
  auto path = [&](int k) {
    const double u = double(k) / steps;
    if (u < 0.75) return from + (u / 0.75) * (corner - from);
    const double a = a0 + 0.5 * (u - 0.75) / 0.25;
    return Vec3{rho * std::cos(a), rho * std::sin(a), z};
  };
  int one_contact = 0, two_contacts = 0;
  expect_recorded_hits_equal_queries(0.3, steps, path, [&](bool, const WallHit*, int n) {
    one_contact += n == 1;
    two_contacts += n == 2;
  });
  std::printf("face record: %d steps with one contact, %d with two\n", one_contact, two_contacts);
  EXPECT_GT(one_contact, 5500);   // across the bottom
  EXPECT_GT(two_contacts, 1500);  // and along the rim
}

// The candidate triangles are reused until a particle may have moved one wall skin relative to
// the pan (WallSet::needs_rebuild_given); at every step of a bed falling into the spinning pan
// they hold every triangle the particle touches.
TEST(MeshWallPanBed, CandidatesHoldEveryTouchedTriangle) {
  const BedRun b = bed_in_pan(300, 0.12, /*check_candidates=*/true);
  std::printf("[ mesh ] %llu steps, %zu candidate builds, %zu touched triangles checked\n",
              static_cast<unsigned long long>(b.steps), b.wall_builds, b.checked_triangles);
  EXPECT_EQ(b.missed_triangles, 0u);
  EXPECT_GT(b.checked_triangles, 10000u);
  EXPECT_LT(b.wall_builds, b.steps / 10);  // the candidates are reused
}

// Two revolutions (3.1 s simulated, 214k steps): ~90 s CPU on one core, over 3 min wall time on
// a loaded machine; exclude with ctest -E Slow.
TEST(SlowMeshWallPanBed, BedStaysInsideTwoRevolutions) {
  expect_bed_inside(bed_in_pan(2000, 2 * 2 * kPi / kOmega));
}

}  // namespace
}  // namespace pellet
