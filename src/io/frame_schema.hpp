// The arrays of the particle frames (particles_NNNNNN.vtu) and the bridge frames: their names,
// components, value types and units, in one place for the writers (scene/run.cpp, viz's
// synthetic series) and the readers (viz/series_io.cpp); it has no dependency. README.md's
// "Output" table lists the same arrays, and a test checks that a run writes exactly these.
#pragma once
#include <cstddef>

namespace pellet::frame {

struct ArraySpec {
  const char* name;
  int components;
  const char* type;  // VTK type: Int64, Int32, Float64
  const char* unit;  // SI; "-" for a count, an index or bits
  const char* meaning;
};

// Point data of a particle frame, one value per particle shown (parked ones are left out).
inline constexpr char kId[] = "id";
inline constexpr char kRadius[] = "radius";
inline constexpr char kSizeClass[] = "size_class";
inline constexpr char kVelocity[] = "velocity";
inline constexpr char kAngularVelocity[] = "angular_velocity";
inline constexpr char kForce[] = "force";
inline constexpr char kCoordination[] = "coordination";
inline constexpr char kBridges[] = "bridges";
inline constexpr char kWall[] = "wall";
inline constexpr ArraySpec kParticleArrays[] = {
    {kId, 1, "Int64", "-", "the particle's id, kept for the whole run (0 .. N-1)"},
    {kRadius, 1, "Float64", "m", "radius"},
    {kSizeClass, 1, "Int32", "-", "index into particles.diameters"},
    {kVelocity, 3, "Float64", "m/s", "velocity, world frame"},
    {kAngularVelocity, 3, "Float64", "rad/s", "angular velocity, world frame"},
    {kForce, 3, "Float64", "N", "total force of the last step, gravity included"},
    {kCoordination, 1, "Int32", "-", "touching contacts, particles and pan"},
    {kBridges, 1, "Int32", "-", "liquid bridges held, to particles and to the pan"},
    {kWall, 1, "Int32", "-", "bits: 1 touching the pan, 2 held to the pan by a liquid bridge"},
};

// Field data of a particle frame (and of the pan frame): one tuple per frame.
inline constexpr char kTime[] = "TIME";
inline constexpr char kPanTilt[] = "pan_tilt";
inline constexpr char kPanPhase[] = "pan_phase";
inline constexpr char kPanOrigin[] = "pan_origin";
inline constexpr char kParked[] = "parked";
inline constexpr ArraySpec kFieldData[] = {
    {kTime, 1, "Float64", "s", "simulated time"},
    {kPanTilt, 1, "Float64", "rad", "the gradient angle: pan axis from the vertical"},
    {kPanPhase, 1, "Float64", "rad", "the pan's angle of spin about its axis"},
    {kPanOrigin, 3, "Float64", "m", "the pan's bottom centre, world frame"},
    {kParked, 1, "Float64", "-",
     "particles taken out of the run (over the rim) so far; absent while none is"},
};

// Cell data of a bridge frame (bridges_NNNNNN.vtu, wet runs): one line cell per bridge between
// the centres of the two particles (the particle frame's points).
inline constexpr char kGap[] = "gap";
inline constexpr ArraySpec kBridgeArrays[] = {
    {kGap, 1, "Float64", "m", "surface gap of the bridged pair (< 0 while they touch)"},
};

}  // namespace pellet::frame
