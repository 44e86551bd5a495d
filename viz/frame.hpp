// In-memory data the viz tools work on: one output frame of the simulator (particles and pan pose),
// the pan mesh, and a run's series of files. SI units (m, s, rad). No VTK here.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "geometry/vec3.hpp"

namespace pellet::viz {

inline constexpr double kParkedDepth = 50;  // m below the pan origin: a parked particle (100 m)

// One particles_NNNNNN.vtu. Positions are sphere centres in the world frame (m), gravity -z.
// Arrays that the file lacked are left empty and their flag false; the analysis functions
// check what they need and throw naming `source` and the array.
struct ParticleFrame {
  std::string source;         // file it came from ("" for synthetic frames): used in error messages
  double time = 0;            // s (field TIME, else the PVD timestep)
  double pan_tilt = 0;        // gradient angle beta (rad)
  double pan_phase = 0;       // spin phase (rad)
  Vec3 pan_origin{0, 0, 0};   // world position of the centre of the pan bottom (m)
  bool has_pan_pose = false;  // pan_tilt and pan_origin present

  std::vector<Vec3> position;  // m, world
  std::vector<double> radius;  // m
  std::vector<std::int64_t> id;
  std::vector<int> size_class;  // 0 = largest
  std::vector<Vec3> velocity;   // m/s, world
  std::vector<Vec3> angular_velocity, force;
  std::vector<int> coordination, bridges;
  // Bits: 1 touching the pan, 2 held by a wall bridge (absent in series written before the array).
  std::vector<int> wall;
  // Particles left out on reading: parked by the simulator (taken out of the run), more than
  // kParkedDepth below the pan's origin, as older series still hold them.
  std::size_t parked_left_out = 0;

  std::size_t size() const { return position.size(); }
};

// Triangle mesh (pan_NNNNNN.vtu, bridges are not meshes). Points in the world frame (m).
struct TriMesh {
  std::vector<Vec3> points;
  std::vector<std::array<int, 3>> triangles;
};

// Line cells of bridges_NNNNNN.vtu: pairs of world points (m).
struct LineSet {
  std::vector<Vec3> points;
  std::vector<std::array<int, 2>> lines;
};

// One <DataSet timestep=... file=.../> of a PVD collection; `file` is resolved to a full path.
struct SeriesEntry {
  double time = 0;
  std::string file;
};

// A run directory: particles.pvd (required), pan.pvd and bridges.pvd (optional, may be empty).
struct RunSeries {
  std::string dir;
  std::vector<SeriesEntry> particles, pan, bridges;
};

}  // namespace pellet::viz
