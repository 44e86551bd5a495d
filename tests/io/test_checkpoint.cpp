// Checkpoints: a run resumed from a checkpoint is bit-identical to the uninterrupted run (plane
// box and rotating mesh box, across neighbour-list rebuilds and particle reorderings on both
// sides of the checkpoint), and every kind of bad file gives a clear error.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <random>

#include "../core/helpers.hpp"
#include "core/rolling_resistance.hpp"
#include "core/stepper.hpp"
#include "geometry/mesh_generators.hpp"
#include "geometry/wall_mesh.hpp"
#include "io/atomic_file.hpp"
#include "io/checkpoint.hpp"

namespace pellet {
namespace {

namespace fs = std::filesystem;

// A private directory per test process (colleagues run the suite in parallel), removed at exit.
struct ScratchDir {
  fs::path path = fs::temp_directory_path() / ("pellet_ckpt_" + std::to_string(::getpid()));
  ScratchDir() { fs::create_directories(path); }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};
const fs::path& scratch_dir() {
  static const ScratchDir dir;
  return dir.path;
}

std::string bytes_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}
void write_bytes(const fs::path& p, const std::string& b) {
  std::ofstream(p, std::ios::binary | std::ios::trunc).write(b.data(), std::streamsize(b.size()));
}

// Polydisperse particles (radii 2.5, 1, 0.5 mm) on a jittered lattice with random velocities,
// settling under gravity in a box of analytic planes (as test_determinism, without overlaps).
System plane_box(int n) {
  System s;
  s.contacts = ContactTable(1, 1, law::make_material(1000, 2.0 / 7.0 * 1000, 0.3, 0.5));
  s.dt = 2e-5;
  s.gravity = {0, 0, -100};  // strong, so that the bed packs within a few hundred steps
  s.pairs.configure(2e-4, 0.0);
  s.walls.planes = testing::open_box_planes(0.03);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-5e-5, 5e-5), u(-0.3, 0.3);
  const double radii[] = {0.0025, 0.001, 0.0005};
  for (int k = 0; k < n; ++k) {
    const Vec3 x{0.004 + 0.0052 * (k % 5) + jitter(rng), 0.004 + 0.0052 * (k / 5 % 5) + jitter(rng),
                 0.003 + 0.0052 * (k / 25) + jitter(rng)};
    s.particles.add(x, radii[k % 3], 2600, 0, {u(rng), u(rng), u(rng)});
  }
  s.reorder_every = 2;
  return s;
}

// A closed 30 mm box mesh, tilted and spinning about its axis, holding a lattice of particles.
System mesh_box(double omega) {
  System s;
  s.contacts = ContactTable(1, 1, law::make_material(1000, 2.0 / 7.0 * 1000, 0.3, 0.5));
  s.dt = 2e-5;
  s.pairs.configure(2e-4, 0.0);
  s.walls.configure(4e-4, 0.0);
  static const auto box = std::make_shared<const WallMesh>(make_box(0.03, 0.03, 0.03, 2));
  MeshWall wall;
  wall.mesh = box;
  wall.motion.tilt = 0.4;
  wall.motion.omega = omega;
  wall.motion.phase0 = 0.1;
  wall.motion.origin = {0.001, -0.002, 0.0};
  s.walls.meshes.push_back(wall);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> jitter(-5e-5, 5e-5), u(-0.2, 0.2);
  int k = 0;
  for (int iz = 0; iz < 5; ++iz)
    for (int iy = 0; iy < 6; ++iy)
      for (int ix = 0; ix < 6; ++ix, ++k) {
        const Vec3 body{-0.0125 + 0.005 * ix + jitter(rng), -0.0125 + 0.005 * iy + jitter(rng),
                        0.0025 + 0.005 * iz + jitter(rng)};
        const PanPose pose = pan_pose_at(wall.motion, 0.0);
        s.particles.add(pose.to_world(body), k % 2 ? 0.002 : 0.0024, 2600, 0,
                        {u(rng), u(rng), u(rng)});
      }
  s.reorder_every = 2;
  return s;
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

void expect_bit_identical(const System& a, const System& b) {
  const ParticleStore &p = a.particles, &q = b.particles;
  EXPECT_EQ(a.step, b.step);
  EXPECT_EQ(0, std::memcmp(&a.time, &b.time, sizeof a.time));
  EXPECT_TRUE(same_bits(p.id, q.id));
  EXPECT_TRUE(same_bits(p.x, q.x)) << "positions";
  EXPECT_TRUE(same_bits(p.v, q.v)) << "velocities";
  EXPECT_TRUE(same_bits(p.w, q.w)) << "spins";
  EXPECT_TRUE(same_bits(p.f, q.f)) << "forces";
  EXPECT_TRUE(same_bits(p.t, q.t)) << "torques";
  EXPECT_TRUE(same_bits(a.pairs.partner, b.pairs.partner));
  EXPECT_TRUE(same_bits(a.pairs.spring, b.pairs.spring)) << "pair springs";
  EXPECT_TRUE(same_bits(a.pairs.state, b.pairs.state));
  EXPECT_TRUE(same_bits(a.pairs.history, b.pairs.history)) << "pair model history";
  EXPECT_TRUE(same_bits(a.wall_history.history, b.wall_history.history)) << "wall model history";
  ASSERT_EQ(a.wall_history.slots.size(), b.wall_history.slots.size());
  for (size_t k = 0; k < a.wall_history.slots.size(); ++k) {
    const WallSlot &s = a.wall_history.slots[k], &t = b.wall_history.slots[k];
    ASSERT_EQ(0, std::memcmp(&s.spring, &t.spring, sizeof(Vec3))) << "wall spring " << k;
    ASSERT_EQ(0, std::memcmp(&s.normal, &t.normal, sizeof(s.normal))) << "wall normal " << k;
    ASSERT_EQ(s.wall, t.wall);
    ASSERT_EQ(s.state, t.state);
  }
  EXPECT_EQ(a.pairs.builds(), b.pairs.builds());
  EXPECT_TRUE(same_bits(a.pairs.extra_skin(), b.pairs.extra_skin())) << "extra skins";
  EXPECT_EQ(a.walls.builds(), b.walls.builds());
}

// Runs `first` steps, checkpoints, runs `second` more (A); loads the checkpoint into `fresh`
// (the same scene, not run) and runs `second` steps (B); A and B must agree bit for bit. With
// `rolling`, its law's history (one Vec3 per contact) is in the checkpoint too.
template <class Rolling = NoRolling>
void check_resume(System a, System fresh, uint64_t first, uint64_t second, const char* name,
                  Rolling rolling = {}) {
  const fs::path file = scratch_dir() / name;
  using St = Stepper<NoCohesion, Rolling>;
  St({}, rolling).run(a, first);
  const size_t builds_at_ckpt = a.pairs.builds(), wall_builds_at_ckpt = a.walls.builds();
  ASSERT_GE(builds_at_ckpt, 3u) << "a reordering must happen before the checkpoint";
  // The checkpoint must carry live contact history, or the test would prove little.
  size_t touching = 0, wall_touching = 0;
  for (uint8_t st : a.pairs.state) touching += (st & kTouching) != 0;
  for (const WallSlot& sl : a.wall_history.slots) wall_touching += (sl.state & kTouching) != 0;
  ASSERT_GT(touching, 10u) << "particle contacts at the checkpoint";
  ASSERT_GT(wall_touching, 5u) << "wall contacts at the checkpoint";
  ASSERT_FALSE(a.pairs.extra_skin().empty()) << "the fastest particles' extra skins";
  if constexpr (Rolling::enabled) {
    size_t rolling_pairs = 0, rolling_walls = 0;
    for (const Vec3& m : a.pairs.history) rolling_pairs += norm2(m) > 0;
    for (const Vec3& m : a.wall_history.history) rolling_walls += norm2(m) > 0;
    ASSERT_GT(rolling_pairs, 10u) << "rolling springs at the checkpoint";
    ASSERT_GT(rolling_walls, 5u) << "rolling springs at the walls at the checkpoint";
  }
  io::CheckpointMeta meta;
  meta.scene_text = "[scene]\nname = \"test\"\n";
  meta.frames_written = 12;
  meta.next_frame_time = 0.125;
  meta.next_checkpoint_time = 0.5;
  io::save_checkpoint(file.string(), a, meta);
  St({}, rolling).run(a, second);
  ASSERT_GE(a.pairs.builds(), builds_at_ckpt + 2)
      << "a reordering must happen after the checkpoint";
  if (!a.walls.meshes.empty()) {
    ASSERT_GE(wall_builds_at_ckpt, 2u);
    ASSERT_GE(a.walls.builds(), wall_builds_at_ckpt + 2) << "wall candidates must be rebuilt";
  }
  std::printf(
      "[          ] %s: %zu touching pairs, %zu wall contacts; list builds %zu -> %zu, "
      "wall builds %zu -> %zu\n",
      name, touching, wall_touching, builds_at_ckpt, a.pairs.builds(), wall_builds_at_ckpt,
      a.walls.builds());

  io::CheckpointMeta got;
  io::load_checkpoint(file.string(), fresh, got);
  EXPECT_EQ(got.scene_text, meta.scene_text);
  EXPECT_EQ(got.frames_written, meta.frames_written);
  EXPECT_EQ(got.next_frame_time, meta.next_frame_time);
  EXPECT_EQ(got.next_checkpoint_time, meta.next_checkpoint_time);
  // Saving the loaded state again reproduces the file byte for byte: nothing is lost.
  const fs::path again = scratch_dir() / (std::string(name) + ".again");
  io::save_checkpoint(again.string(), fresh, got);
  EXPECT_TRUE(bytes_of(file) == bytes_of(again)) << "re-saved checkpoint differs";

  St({}, rolling).run(fresh, second);
  expect_bit_identical(a, fresh);
}

// The rolling resistance of the boxes' particles (one type; radius 2 mm for its parameters).
EpsdRolling box_rolling(const System& s) {
  const double r = 0.002, m = 2600 * 4.0 / 3.0 * 3.14159265358979323846 * r * r * r;
  return EpsdRolling(s.contacts, {r}, {m}, 0.1, 0.1, 0.3);
}

TEST(Checkpoint, ResumeInPlaneBoxIsBitIdentical) {
  check_resume(plane_box(200), plane_box(200), 800, 400, "plane.ckpt");
}

TEST(Checkpoint, ResumeWithRollingResistanceIsBitIdentical) {
  const System plane = plane_box(200);
  check_resume(plane, plane, 800, 400, "plane_rolling.ckpt", box_rolling(plane));
  const System mesh = mesh_box(3.0);
  check_resume(mesh, mesh, 400, 400, "mesh_rolling.ckpt", box_rolling(mesh));
}

TEST(Checkpoint, ResumeInSpinningMeshBoxIsBitIdentical) {
  System a = mesh_box(3.0);
  Stepper<NoCohesion>().run(a, 10);
  ASSERT_FALSE(a.walls.mesh_candidates().empty()) << "the particles must see the mesh";
  check_resume(mesh_box(3.0), mesh_box(3.0), 400, 400, "mesh.ckpt");
}

// ---------------------------------------------------------------------------------------------
// Errors

class CheckpointErrors : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    good_ = new std::string;
    System s = plane_box(60);
    Stepper<NoCohesion>().run(s, 50);
    const fs::path file = scratch_dir() / "good.ckpt";
    io::save_checkpoint(file.string(), s, io::CheckpointMeta{"scene", 1, 0.1, 0.2});
    *good_ = bytes_of(file);
  }
  static void TearDownTestSuite() { delete good_; }

  // Error message of loading `bytes` (written to a file) into `s`; "" when it loads.
  static std::string load_error(const std::string& bytes, System& s, fs::path* where = nullptr) {
    const fs::path file = scratch_dir() / "bad.ckpt";
    write_bytes(file, bytes);
    if (where) *where = file;
    return load_error_of(file, s);
  }
  static std::string load_error_of(const fs::path& file, System& s) {
    io::CheckpointMeta meta;
    try {
      io::load_checkpoint(file.string(), s, meta);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "";
  }
  static std::string patched(size_t offset, uint32_t value) {
    std::string b = *good_;
    std::memcpy(&b[offset], &value, sizeof value);
    return b;
  }
  static std::string* good_;
};
std::string* CheckpointErrors::good_ = nullptr;

#define EXPECT_MESSAGE(msg, part) \
  EXPECT_NE((msg).find(part), std::string::npos) << "message: " << (msg)

TEST_F(CheckpointErrors, GoodFileLoads) {
  System s = plane_box(60);
  EXPECT_EQ(load_error(*good_, s), "");
  EXPECT_EQ(s.step, 50u);
}

TEST_F(CheckpointErrors, MissingFile) {
  System s = plane_box(60);
  const fs::path file = scratch_dir() / "does_not_exist.ckpt";
  const std::string msg = load_error_of(file, s);
  EXPECT_MESSAGE(msg, file.string());
  EXPECT_MESSAGE(msg, "cannot open");
}

TEST_F(CheckpointErrors, WrongMagic) {
  System s = plane_box(60);
  fs::path file;
  std::string b = *good_;
  b[0] = 'X';
  const std::string msg = load_error(b, s, &file);
  EXPECT_MESSAGE(msg, file.string());
  EXPECT_MESSAGE(msg, "wrong magic");
  EXPECT_MESSAGE(load_error("# a text file, not a checkpoint\n", s), "wrong magic");
}

TEST_F(CheckpointErrors, UnsupportedVersion) {
  System s = plane_box(60);
  EXPECT_MESSAGE(load_error(patched(8, 99), s), "unsupported format version 99");
}

TEST_F(CheckpointErrors, ForeignByteOrderAndSizes) {
  System s = plane_box(60);
  EXPECT_MESSAGE(load_error(patched(12, 0x04030201), s), "byte order");
  EXPECT_MESSAGE(load_error(patched(20, 32), s), "size mismatch");
  EXPECT_MESSAGE(load_error(patched(24, 8), s), "size mismatch");
}

TEST_F(CheckpointErrors, Truncated) {
  System s = plane_box(60);
  EXPECT_MESSAGE(load_error(good_->substr(0, good_->size() - 1), s), "truncated");
  EXPECT_MESSAGE(load_error(good_->substr(0, good_->size() / 2), s), "truncated");
  EXPECT_MESSAGE(load_error(good_->substr(0, 20), s), "truncated");
  EXPECT_MESSAGE(load_error("", s), "truncated");
  EXPECT_MESSAGE(load_error(*good_ + "x", s), "unexpected bytes");
}

TEST_F(CheckpointErrors, CorruptedPayload) {
  System s = plane_box(60);
  for (size_t at : {size_t(48), good_->size() / 3, good_->size() - 1}) {
    std::string b = *good_;
    b[at] ^= 0x10;
    EXPECT_MESSAGE(load_error(b, s), "checksum") << " at byte " << at;
  }
}

// A rebuild carries over only pairs with contact state (core/neighbor_list.hpp), so a file
// with a spring on a pair without one is refused, naming the pair.
TEST_F(CheckpointErrors, SpringWithoutContactState) {
  System s = plane_box(60);
  Stepper<NoCohesion>().run(s, 800);  // the bed packs: pairs in contact and out of it
  size_t k = 0;
  while (k < s.pairs.num_pairs() && s.pairs.state[k] != 0) ++k;
  ASSERT_LT(k, s.pairs.num_pairs()) << "no pair out of contact to corrupt";
  s.pairs.spring[k] = {1e-6, 0, 0};
  const fs::path file = scratch_dir() / "spring_without_state.ckpt";
  io::save_checkpoint(file.string(), s, io::CheckpointMeta{"scene", 1, 0.1, 0.2});
  System fresh = plane_box(60);
  const std::string msg = load_error_of(file, fresh);
  EXPECT_MESSAGE(msg, "pair " + std::to_string(k) + " holds a spring but no contact state");
}

TEST_F(CheckpointErrors, SceneMismatch) {
  System fewer = plane_box(60);
  fewer.walls.planes.pop_back();
  EXPECT_MESSAGE(load_error(*good_, fewer), "wall count mismatch");

  System moved = plane_box(60);
  moved.walls.planes[2].point.x = 0.031;
  EXPECT_MESSAGE(load_error(*good_, moved), "plane wall 2 point differs");

  System types = plane_box(60);
  types.contacts = ContactTable(2, 1, law::make_material(1000, 300, 0.3, 0.5));
  EXPECT_MESSAGE(load_error(*good_, types), "contact table size mismatch");

  // Another skin is no error: the System keeps the scene's and rebuilds its list next step.
  System skin = plane_box(60);
  skin.pairs.configure(3e-4, 0.0);
  EXPECT_EQ(load_error(*good_, skin), "");
  EXPECT_EQ(skin.pairs.skin(), 3e-4);
  EXPECT_TRUE(skin.pairs.positions_at_build().empty());
  EXPECT_EQ(skin.particles.size(), 60u);

  System reach = plane_box(60);
  reach.pairs.configure(2e-4, {1e-4}, 1);
  EXPECT_MESSAGE(load_error(*good_, reach), "neighbor list reach differs");

  System wall_reach = plane_box(60);
  wall_reach.walls.configure(0.0, std::vector<double>{0.0});
  EXPECT_MESSAGE(load_error(*good_, wall_reach), "wall per-type reach table differs");

  System meshes = plane_box(60);
  meshes.walls.meshes.push_back(mesh_box(1.0).walls.meshes[0]);
  EXPECT_MESSAGE(load_error(*good_, meshes), "wall count mismatch");
}

// The bed alone (particles, clock, pans) loads into no scene: every array as saved, with the
// clock; the file's own checks still apply (particles.bed places one run's bed in another scene
// this way).
TEST_F(CheckpointErrors, ParticlesAloneIgnoreTheSceneButNotTheFile) {
  System s = plane_box(60);
  Stepper<NoCohesion>().run(s, 50);
  const fs::path file = scratch_dir() / "particles.ckpt";
  write_bytes(file, *good_);
  const io::CheckpointBed bed = io::load_checkpoint_bed(file.string());
  const ParticleStore& p = bed.particles;
  EXPECT_EQ(bed.time, s.time);
  ASSERT_EQ(p.size(), s.particles.size());
  for (size_t i = 0; i < p.size(); ++i) {
    EXPECT_EQ(p.x[i], s.particles.x[i]) << i;
    EXPECT_EQ(p.v[i], s.particles.v[i]) << i;
    EXPECT_EQ(p.w[i], s.particles.w[i]) << i;
    EXPECT_EQ(p.radius[i], s.particles.radius[i]) << i;
    EXPECT_EQ(p.id[i], s.particles.id[i]) << i;
  }
  std::string b = *good_;
  b[good_->size() / 3] ^= 0x10;
  write_bytes(file, b);
  try {
    io::load_checkpoint_bed(file.string());
    ADD_FAILURE() << "a corrupted file loaded";
  } catch (const std::runtime_error& e) {
    EXPECT_MESSAGE(std::string(e.what()), "checksum");
    EXPECT_MESSAGE(std::string(e.what()), file.string());
  }
}

TEST_F(CheckpointErrors, MeshMotionMismatch) {
  System s = mesh_box(3.0);
  const fs::path file = scratch_dir() / "motion.ckpt";
  io::save_checkpoint(file.string(), s, {});
  System omega = mesh_box(2.0);
  EXPECT_MESSAGE(load_error_of(file, omega), "mesh wall 0 motion omega differs");
  System tilt = mesh_box(3.0);
  tilt.walls.meshes[0].motion.tilt = 0.5;
  EXPECT_MESSAGE(load_error_of(file, tilt), "mesh wall 0 motion tilt differs");
  System origin = mesh_box(3.0);
  origin.walls.meshes[0].motion.origin.z = 0.01;
  EXPECT_MESSAGE(load_error_of(file, origin), "mesh wall 0 motion origin differs");
  System other = mesh_box(3.0);
  other.walls.meshes[0].mesh = std::make_shared<const WallMesh>(make_box(0.03, 0.03, 0.03, 3));
  EXPECT_MESSAGE(load_error_of(file, other), "mesh wall 0 triangle count differs");
  System same = mesh_box(3.0);
  EXPECT_EQ(load_error_of(file, same), "");
}

TEST_F(CheckpointErrors, FailedLoadLeavesSystemUnchanged) {
  System s = plane_box(60);
  s.time = 1.5;
  std::string b = *good_;
  b[b.size() / 2] ^= 1;
  ASSERT_NE(load_error(b, s), "");
  EXPECT_EQ(s.time, 1.5);
  EXPECT_EQ(s.step, 0u);
  EXPECT_FALSE(s.primed);
}

TEST_F(CheckpointErrors, SaveIntoMissingDirectoryThrowsAndKeepsOldFile) {
  System s = plane_box(10);
  const fs::path missing = scratch_dir() / "no_such_dir" / "x.ckpt";
  EXPECT_THROW(io::save_checkpoint(missing.string(), s, {}), std::runtime_error);
  // Overwriting an existing checkpoint replaces it completely, leaving no temporary.
  const fs::path file = scratch_dir() / "replace.ckpt";
  write_bytes(file, "old");
  io::save_checkpoint(file.string(), s, {});
  EXPECT_EQ(bytes_of(file).substr(0, 8), "PELLETCK");
  EXPECT_FALSE(fs::exists(io::temp_path_for(file)));
}

}  // namespace
}  // namespace pellet
