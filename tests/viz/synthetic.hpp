// Synthetic frames for the viz tests: particles placed in the pan's tilted frame and mapped to the
// world with p = origin + Rx(beta) p_tilt, a pan mesh (bottom disk + wall) in its world pose.
#pragma once
#include <cmath>
#include <filesystem>
#include <string>

#include "geometry/pan_motion.hpp"
#include "viz/frame.hpp"

namespace pellet::viz::test {

constexpr double kPi = 3.14159265358979323846;
constexpr double kBeta = 50 * kPi / 180;  // gradient angle of the paper
inline const Vec3 kOrigin{0.01, -0.02, 0.3};

inline ParticleFrame empty_frame(double t, double beta = kBeta, Vec3 origin = kOrigin) {
  ParticleFrame f;
  f.time = t;
  f.pan_tilt = beta;
  f.pan_origin = origin;
  f.has_pan_pose = true;
  return f;
}

// Adds a particle given in the tilted frame (position and velocity).
inline void add_tilt(ParticleFrame& f, std::int64_t id, int cls, double r, Vec3 p_tilt,
                     Vec3 v_tilt = {0, 0, 0}) {
  const Mat3 rx = tilt_rotation(f.pan_tilt);
  f.id.push_back(id);
  f.size_class.push_back(cls);
  f.radius.push_back(r);
  f.position.push_back(f.pan_origin + rx * p_tilt);
  f.velocity.push_back(rx * v_tilt);
  f.coordination.push_back(0);
  f.bridges.push_back(0);
}

// Pan of radius R and rim height H in its body frame, posed at tilt beta, spin phase, origin.
inline TriMesh pan_mesh(double beta, double phase, Vec3 origin, double R = 0.14, double H = 0.07,
                        int n = 48) {
  TriMesh m;
  const Mat3 rot = tilt_rotation(beta) * Mat3::rotation({0, 0, 1}, phase);
  auto put = [&](Vec3 b) {
    m.points.push_back(origin + rot * b);
    return static_cast<int>(m.points.size() - 1);
  };
  const int centre = put({0, 0, 0});
  std::vector<int> bottom, top;
  for (int k = 0; k < n; ++k) {
    const double a = 2 * kPi * k / n;
    bottom.push_back(put({R * std::cos(a), R * std::sin(a), 0}));
    top.push_back(put({R * std::cos(a), R * std::sin(a), H}));
  }
  for (int k = 0; k < n; ++k) {
    const int k1 = (k + 1) % n;
    m.triangles.push_back({centre, bottom[k], bottom[k1]});
    m.triangles.push_back({bottom[k], top[k], bottom[k1]});
    m.triangles.push_back({bottom[k1], top[k], top[k1]});
  }
  return m;
}

inline std::string scratch_dir(const std::string& name) {
  const auto d = std::filesystem::path(PELLET_BINARY_DIR) / "test_viz_scratch" / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d.string();
}

}  // namespace pellet::viz::test
