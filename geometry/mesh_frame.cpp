#include "geometry/mesh_frame.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace pellet {

Vec3 parse_mesh_point(const std::string& text) {
  double c[3];
  std::istringstream in(text);
  char comma1 = 0, comma2 = 0;
  if (in >> c[0] >> comma1 >> c[1] >> comma2 >> c[2] && comma1 == ',' && comma2 == ',' &&
      (in >> std::ws).eof() && std::isfinite(c[0]) && std::isfinite(c[1]) && std::isfinite(c[2]))
    return {c[0], c[1], c[2]};
  throw std::invalid_argument("'" + text +
                              "' is not a point x,y,z of three finite numbers (or auto)");
}

Vec3 parse_mesh_axis(const std::string& text) {
  const std::string t = [&] {
    std::string s;
    for (char c : text)
      if (!std::isspace(static_cast<unsigned char>(c))) s += char(std::tolower(c));
    return s;
  }();
  const double sign = !t.empty() && t[0] == '-' ? -1 : 1;
  const std::string name = !t.empty() && (t[0] == '-' || t[0] == '+') ? t.substr(1) : t;
  if (name == "x") return {sign, 0, 0};
  if (name == "y") return {0, sign, 0};
  if (name == "z") return {0, 0, sign};
  try {
    const Vec3 a = parse_mesh_point(t);
    const double n = norm(a);
    if (std::isfinite(n) && n > 0) return a / n;
  } catch (const std::invalid_argument&) {
  }
  throw std::invalid_argument("'" + text +
                              "' is not an axis: x, y, z, -x, -y, -z or a non-zero vector a,b,c");
}

Vec3 surface_centroid(const TriangleMesh& mesh) {
  Vec3 centroid{0, 0, 0};
  double area = 0;
  for (const auto& t : mesh.triangles) {
    const Vec3 &a = mesh.vertices[t[0]], &b = mesh.vertices[t[1]], &c = mesh.vertices[t[2]];
    const double w = 0.5 * norm(cross(b - a, c - a));
    centroid += (w / 3) * (a + b + c);
    area += w;
  }
  if (!(area > 0)) throw std::invalid_argument(mesh.source + ": the mesh has no area");
  return centroid / area;
}

Vec3 auto_mesh_origin(const TriangleMesh& mesh, const Vec3& axis) {
  const Vec3 centroid = surface_centroid(mesh);
  double lowest = std::numeric_limits<double>::infinity();
  for (const Vec3& v : mesh.vertices) lowest = std::min(lowest, dot(v, axis));
  return centroid + (lowest - dot(centroid, axis)) * axis;
}

Mat3 rotation_to_z(const Vec3& axis) {
  const Vec3 z{0, 0, 1};
  const double c = dot(axis, z);
  const Vec3 k = cross(axis, z);
  const double s = norm(k);
  if (s < 1e-15) return c > 0 ? Mat3::identity() : Mat3::rotation({1, 0, 0}, std::acos(-1.0));
  return Mat3::rotation(k / s, std::atan2(s, c));
}

void move_to_body_frame(TriangleMesh& mesh, const Vec3& origin, const Vec3& axis) {
  const Mat3 r = rotation_to_z(axis);
  for (Vec3& v : mesh.vertices) v = r * (v - origin);
}

}  // namespace pellet
