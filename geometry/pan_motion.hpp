// Pose of a spinning, tilted pan (model.md section 4).
// Body frame: pan axis = +z, bottom disk at z = 0, opening towards +z.
// World pose at time t: spin about the body axis by phase(t) = phase0 + omega t, then tilt the
// axis by the gradient angle beta about the world x axis, then translate by `origin`.
// So body->world is x_w = origin + Rx(beta) Rz(phase) x_b; gravity is -z in the world.
#pragma once
#include "geometry/vec3.hpp"

namespace pellet {

struct PanMotion {
  double tilt = 0;    // gradient angle beta (rad): angle of the pan bottom to the horizontal
  double omega = 0;   // spin rate about the pan axis (rad/s), positive = right-handed about +z_body
  double phase0 = 0;  // spin phase at t = 0 (rad)
  Vec3 origin{0, 0, 0};  // world position of the body-frame origin (centre of the pan bottom) (m)
};

struct PanPose {
  Mat3 body_to_world;  // rotation part
  Mat3 world_to_body;  // its transpose
  Vec3 origin;
  Vec3 omega_world;  // angular velocity vector of the pan in the world frame (rad/s)

  Vec3 to_body(const Vec3& x_world) const { return world_to_body * (x_world - origin); }
  Vec3 to_world(const Vec3& x_body) const { return origin + body_to_world * x_body; }
  Vec3 dir_to_world(const Vec3& d_body) const { return body_to_world * d_body; }
  Vec3 dir_to_body(const Vec3& d_world) const { return world_to_body * d_world; }
  // Velocity of the wall material at world point x (m/s): omega x (x - origin).
  Vec3 wall_velocity(const Vec3& x_world) const { return cross(omega_world, x_world - origin); }
};

// The tilt-only rotation Rx(beta): maps the pan's tilted, non-spinning frame to the world.
inline Mat3 tilt_rotation(double tilt) { return Mat3::rotation({1, 0, 0}, tilt); }

inline PanPose pan_pose_at(const PanMotion& m, double t) {
  PanPose p;
  const Mat3 tilt = tilt_rotation(m.tilt);
  p.body_to_world = tilt * Mat3::rotation({0, 0, 1}, m.phase0 + m.omega * t);
  p.world_to_body = p.body_to_world.transposed();
  p.origin = m.origin;
  p.omega_world = tilt * Vec3{0, 0, m.omega};
  return p;
}

}  // namespace pellet
