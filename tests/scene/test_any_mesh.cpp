// A user's container in any place and orientation: a capped drum in mm, a pan off the axis, a pan
// whose axis is y, a closed box. Each, with pan.mesh_axis / pan.mesh_origin, is filled and
// settles with every particle inside; a wrong axis, or a charge too large for the drum, is
// refused before any step with the keys to change. pellet-mesh info suggests the keys.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "core/stepper.hpp"
#include "geometry/mesh_frame.hpp"
#include "geometry/mesh_generators.hpp"
#include "geometry/mesh_tool.hpp"
#include "geometry/stl.hpp"
#include "scene/diagnostics.hpp"
#include "scene/scene_build.hpp"
#include "scene/scene_config.hpp"

namespace pellet {
namespace {
namespace fs = std::filesystem;

const fs::path kDir = fs::temp_directory_path() / ("pellet_any_mesh_" + std::to_string(::getpid()));

std::string write_mesh(const TriangleMesh& m, const std::string& name) {
  fs::create_directories(kDir);
  const std::string path = (kDir / name).string();
  write_stl_binary(m, path);
  return path;
}

// A pan closed by a lid: the mouth's ring fanned to a centre vertex at the top, facing in.
TriangleMesh capped_drum(double diameter, double height, int segments) {
  TriangleMesh m = make_pan(diameter, height, segments, 3);
  const uint32_t centre = uint32_t(m.vertices.size());
  m.vertices.push_back({0, 0, height});
  std::vector<uint32_t> ring;
  for (uint32_t v = 0; v < centre; ++v)
    if (std::fabs(m.vertices[v].z - height) < 1e-12 * height) ring.push_back(v);
  std::sort(ring.begin(), ring.end(), [&](uint32_t a, uint32_t b) {
    return std::atan2(m.vertices[a].y, m.vertices[a].x) <
           std::atan2(m.vertices[b].y, m.vertices[b].x);
  });
  for (size_t k = 0; k < ring.size(); ++k)
    m.triangles.push_back({centre, ring[k], ring[(k + 1) % ring.size()]});
  validate_and_orient(m, true);
  return m;
}

// A matrix from its rows.
Mat3 with_rows(const double (&rows)[3][3]) {
  Mat3 r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.m[i][j] = rows[i][j];
  return r;
}

// The SceneError that loading the scene of these keys (and with `build`, building it) throws;
// empty when none does.
std::string scene_error(const std::vector<std::string>& keys, bool build) {
  try {
    const Scene sc = load_scene("", keys);
    if (build) build_scene(sc, true);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

TriangleMesh transformed(TriangleMesh m, const Mat3& r, const Vec3& shift) {
  for (Vec3& v : m.vertices) v = r * v + shift;
  return m;
}

struct Settled {
  size_t particles = 0, outside = 0;
  double fill_reach = 0;  // largest distance of a placed centre from the axis (m)
  std::string guard;
  std::vector<std::string> spilled;
};

// Fills the scene, settles it (dry, the pan at rest) and counts the particles outside the
// container in its body frame: `inside(x_body, r)` says what inside means for it.
Settled fill_and_settle(std::vector<std::string> keys,
                        const std::function<bool(const Vec3&, double, const WallMesh&)>& inside) {
  keys.insert(keys.end(), {"--particles.diameters=0.008,0.004", "--particles.counts=30,120",
                           "--particles.settle_time=0.25", "--run.duration=0", "--pan.rpm=0",
                           "--liquid.water_content=0", "--run.threads=1"});
  const Scene sc = load_scene("", keys);
  BuiltScene b = build_scene(sc, true);
  System& s = b.system;
  const GuardLimits limits = guard_limits(sc, b);
  Settled out;
  const PanPose pose0 = pan_pose_at(s.walls.meshes[0].motion, 0);
  for (const Vec3& x : s.particles.x) {
    const Vec3 xb = pose0.to_body(x);
    out.fill_reach = std::max(out.fill_reach, std::hypot(xb.x, xb.y));
  }
  Stepper<NoCohesion> st;
  st.prime(s);
  const int64_t end = std::llround(b.settle_end / s.dt);
  while (int64_t(s.step) < end) {
    st.run(s, uint64_t(std::min<int64_t>(200, end - int64_t(s.step))));
    for (std::string& r : park_spilled(s, limits)) out.spilled.push_back(r);
    out.guard = check_guards(s, limits);
    if (!out.guard.empty()) break;
  }
  const PanPose pose = pan_pose_at(s.walls.meshes[0].motion, s.time);
  for (size_t i = 0; i < s.particles.size(); ++i) {
    ++out.particles;
    if (!inside(pose.to_body(s.particles.x[i]), s.particles.radius[i], *b.mesh)) ++out.outside;
  }
  return out;
}

// Inside a drum or pan of radius R about the body axis, above its bottom (a soft contact may
// press a sphere in by a fraction of its radius).
auto in_cylinder(double radius, double top) {
  return [=](const Vec3& x, double r, const WallMesh&) {
    return std::hypot(x.x, x.y) < radius - 0.5 * r && x.z > 0.5 * r && x.z < top;
  };
}

TEST(AnyMesh, CappedDrumInMillimetres) {
  const std::string stl = write_mesh(capped_drum(150, 100, 48), "drum_mm.stl");
  const Settled r = fill_and_settle({"--pan.mesh=" + stl, "--pan.mesh_scale=0.001"},
                                    [](const Vec3& x, double rad, const WallMesh& m) {
                                      return in_cylinder(0.075, 0.1)(x, rad, m) && m.encloses(x);
                                    });
  EXPECT_EQ(r.guard, "");
  EXPECT_TRUE(r.spilled.empty());
  EXPECT_EQ(r.particles, 150u);
  EXPECT_EQ(r.outside, 0u);
}

// A bucket that widens upwards and a closed sphere are filled out to their walls, not in the
// cylinder under their narrowest part (the bucket's 30 mm bottom, the sphere's poles).
TEST(AnyMesh, BucketAndSphereAreFilledToTheirWalls) {
  const double r0 = 0.03, r1 = 0.12, h = 0.12;
  const std::string bucket = write_mesh(make_bucket(2 * r0, 2 * r1, h, 48, 3), "bucket.stl");
  Settled r =
      fill_and_settle({"--pan.mesh=" + bucket}, [=](const Vec3& x, double rad, const WallMesh&) {
        return std::hypot(x.x, x.y) < r0 + (r1 - r0) * x.z / h - 0.5 * rad && x.z > 0.5 * rad &&
               x.z < h;
      });
  EXPECT_EQ(r.guard, "");
  EXPECT_EQ(r.particles, 150u);
  EXPECT_EQ(r.outside, 0u);
  EXPECT_GT(r.fill_reach, 0.04) << "the fill stayed within the bottom's radius (0.03 m)";
  const std::string sphere = write_mesh(make_sphere(150, 48), "sphere_mm.stl");
  r = fill_and_settle({"--pan.mesh=" + sphere, "--pan.mesh_scale=0.001"},
                      [](const Vec3& x, double rad, const WallMesh& m) {
                        return norm(x - Vec3{0, 0, 0.075}) < 0.075 - 0.5 * rad && m.encloses(x);
                      });
  EXPECT_EQ(r.guard, "");
  EXPECT_TRUE(r.spilled.empty());
  EXPECT_EQ(r.particles, 150u);
  EXPECT_EQ(r.outside, 0u);
  EXPECT_GT(r.fill_reach, 0.04) << "the fill stayed near the axis";
}

TEST(AnyMesh, PanOffTheAxisAndPanAlongY) {
  const TriangleMesh pan = make_pan(0.28, 0.07, 64, 4);
  // Moved to (0.6, 0.4, 0.2): pan.mesh_origin = auto finds its bottom's centre.
  const std::string off =
      write_mesh(transformed(pan, Mat3::identity(), {0.6, 0.4, 0.2}), "off.stl");
  Settled r = fill_and_settle({"--pan.mesh=" + off}, in_cylinder(0.14, 0.2));
  EXPECT_EQ(r.guard, "");
  EXPECT_EQ(r.particles, 150u);
  EXPECT_EQ(r.outside, 0u);
  // Turned so that its axis is +y ((x, y, z) -> (x, z, -y)), its bottom at the origin.
  const Mat3 to_y = with_rows({{1, 0, 0}, {0, 0, 1}, {0, -1, 0}});
  const std::string y = write_mesh(transformed(pan, to_y, {0, 0, 0}), "along_y.stl");
  r = fill_and_settle({"--pan.mesh=" + y, "--pan.mesh_axis=y", "--pan.mesh_origin=0,0,0"},
                      in_cylinder(0.14, 0.2));
  EXPECT_EQ(r.guard, "");
  EXPECT_EQ(r.outside, 0u);
  // An origin off to the side puts the axis outside the pan: refused, naming the keys.
  const std::string m =
      scene_error({"--pan.mesh=" + y, "--pan.mesh_axis=y", "--pan.mesh_origin=0.5,0,0",
                   "--particles.diameters=0.008", "--particles.counts=30"},
                  true);
  ASSERT_FALSE(m.empty()) << "a pan filled about an axis outside it";
  EXPECT_NE(m.find("pan.mesh_axis"), std::string::npos) << m;
  EXPECT_NE(m.find("pan.mesh_origin"), std::string::npos) << m;
}

TEST(AnyMesh, ClosedBoxHoldsItsCharge) {
  const std::string box = write_mesh(
      transformed(make_box(0.2, 0.16, 0.12, 4), Mat3::identity(), {1.1, 0.8, 0.6}), "box.stl");
  const Settled r =
      fill_and_settle({"--pan.mesh=" + box}, [](const Vec3& x, double rad, const WallMesh& m) {
        return std::fabs(x.x) < 0.1 - 0.5 * rad && std::fabs(x.y) < 0.08 - 0.5 * rad &&
               x.z > 0.5 * rad && m.encloses(x);
      });
  EXPECT_EQ(r.guard, "");
  EXPECT_TRUE(r.spilled.empty());
  EXPECT_EQ(r.particles, 150u);
  EXPECT_EQ(r.outside, 0u);
}

TEST(AnyMesh, AChargeTooLargeForTheDrumSaysWhatFitted) {
  const std::string stl = write_mesh(capped_drum(60, 30, 32), "small_drum_mm.stl");
  const std::string m =
      scene_error({"--pan.mesh=" + stl, "--pan.mesh_scale=0.001",
                   "--particles.diameters=0.008,0.004", "--particles.counts=20,5000"},
                  true);
  ASSERT_FALSE(m.empty()) << "5,000 spheres of 4 mm fitted in a 60 mm x 30 mm drum";
  EXPECT_NE(m.find("does not fit"), std::string::npos) << m;
  EXPECT_NE(m.find("20 of 20 of 8"), std::string::npos) << m;  // the coarse ones all fitted
  EXPECT_NE(m.find("of 5000 of 4"), std::string::npos) << m;
}

TEST(AnyMesh, MeshAxisAndOriginKeysAreChecked) {
  EXPECT_EQ(parse_mesh_axis("-Y"), (Vec3{0, -1, 0}));
  const Vec3 a = parse_mesh_axis("0, 3, 4");
  EXPECT_NEAR(a.y, 0.6, 1e-15);
  EXPECT_NEAR(a.z, 0.8, 1e-15);
  EXPECT_THROW(parse_mesh_axis("0,0,0"), std::invalid_argument);
  EXPECT_THROW(parse_mesh_axis("w"), std::invalid_argument);
  for (const char* bad :
       {"--pan.mesh_axis=up", "--pan.mesh_origin=1,2", "--pan.mesh_origin=1,2,nan"}) {
    const std::string m = scene_error({bad}, false);
    ASSERT_FALSE(m.empty()) << bad << " taken";
    const std::string key = std::string(bad).substr(2, std::string(bad).find('=') - 2);
    EXPECT_NE(m.find(key), std::string::npos) << m;
  }
  // rotation_to_z takes each axis to +z.
  for (const Vec3& v : {Vec3{1, 0, 0}, Vec3{0, -1, 0}, Vec3{0, 0, -1}, Vec3{0.6, 0, 0.8}}) {
    const Vec3 z = rotation_to_z(v) * v;
    EXPECT_NEAR(z.z, 1, 1e-15);
  }
}

// Found by fuzz_scene: a path the system cannot look up (a name longer than the file system's
// 255 bytes) is refused naming the key, not by an exception from std::filesystem.
TEST(AnyMesh, AnUnreadablePathNamesItsKey) {
  for (const char* key : {"--pan.mesh=", "--particles.bed="}) {
    const std::string m = scene_error({key + std::string(300, 'q')}, false);
    ASSERT_FALSE(m.empty()) << key << " with a 300-byte name taken";
    EXPECT_NE(m.find(std::string(key).substr(2, std::string(key).size() - 3)), std::string::npos)
        << m;
    EXPECT_NE(m.find("too long"), std::string::npos) << m;
  }
}

TEST(AnyMesh, MeshInfoSuggestsTheKeys) {
  const TriangleMesh pan = make_pan(280, 70, 64, 4);  // in mm, its axis along -x, off the origin
  const Mat3 to_minus_x = with_rows({{0, 0, -1}, {0, 1, 0}, {1, 0, 0}});
  const std::string stl = write_mesh(transformed(pan, to_minus_x, {500, 20, 30}), "info_mm.stl");
  std::ostringstream out, err;
  ASSERT_EQ(pellet_mesh_main({"info", stl}, out, err), 0) << err.str();
  const std::string s = out.str();
  EXPECT_NE(s.find("closed: no"), std::string::npos) << s;
  EXPECT_NE(s.find("pan.mesh_scale = 0.001"), std::string::npos) << s;
  EXPECT_NE(s.find("pan.mesh_axis = -x"), std::string::npos) << s;
  EXPECT_NE(s.find("pan.mesh_origin = 500,20,30"), std::string::npos) << s;
  // Those keys fill it.
  const Settled r =
      fill_and_settle({"--pan.mesh=" + stl, "--pan.mesh_scale=0.001", "--pan.mesh_axis=-x"},
                      in_cylinder(0.14, 0.2));
  EXPECT_EQ(r.outside, 0u);
  fs::remove_all(kDir);
}

}  // namespace
}  // namespace pellet
