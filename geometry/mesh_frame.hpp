// Moving a user's mesh into the pan's body frame once at load: the mesh's own rotation axis onto
// +z and the point of that axis at the container's bottom onto the origin (scene keys
// pan.mesh_axis, pan.mesh_origin). Lengths in metres (after the STL's scale).
#pragma once
#include <string>

#include "geometry/stl.hpp"

namespace pellet {

// "x", "y", "z", "-x", "-y", "-z" or "a,b,c" (any non-zero vector): the unit axis. Throws
// std::invalid_argument naming the text otherwise.
Vec3 parse_mesh_axis(const std::string& text);

// "x,y,z": three finite numbers. Throws std::invalid_argument naming the text otherwise.
Vec3 parse_mesh_point(const std::string& text);

// The area-weighted centroid of the mesh's surface (m). Throws std::invalid_argument for no area.
Vec3 surface_centroid(const TriangleMesh& mesh);

// The point on the axis at the mesh's bottom: the area-weighted centroid of its surface (on the
// axis of a body of revolution, whatever its tessellation), moved along the axis to the lowest
// vertex's axial coordinate. `axis` is a unit vector.
Vec3 auto_mesh_origin(const TriangleMesh& mesh, const Vec3& axis);

// The rotation that takes the unit `axis` to +z (the shortest one; a half turn about x for -z).
Mat3 rotation_to_z(const Vec3& axis);

// Every vertex v -> R (v - origin), R = rotation_to_z(axis). A pure rotation keeps the winding.
void move_to_body_frame(TriangleMesh& mesh, const Vec3& origin, const Vec3& axis);

}  // namespace pellet
