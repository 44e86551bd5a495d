#include "geometry/mesh_generators.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace pellet {
namespace {

constexpr double kPi = 3.14159265358979323846;
using Soup = std::vector<std::array<Vec3, 3>>;

// Vertex i of an n-gon of radius r at height z. Every caller uses this one formula, so equal
// (r, i, n, z) give bit-identical points and the welder joins them.
Vec3 circle_point(double r, int i, int n, double z) {
  if (r == 0) return {0, 0, z};
  const double a = 2 * kPi * (i % n) / n;
  return {r * std::cos(a), r * std::sin(a), z};
}

void check(bool ok, const std::string& what) {
  if (!ok) throw MeshError("mesh generator: " + what);
}

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

// Triangles between two coaxial circles (n_a vertices of radius r_a at z_a, n_b of radius r_b at
// z_b), zipped by angle: the next corner is taken from the ring whose next vertex comes first.
void zip_rings(Soup& soup, double ra, int na, double za, double rb, int nb, double zb) {
  int i = 0, j = 0;
  while (i < na || j < nb) {
    const Vec3 a0 = circle_point(ra, i, na, za), b0 = circle_point(rb, j, nb, zb);
    // Compare the angles of the next vertices, i+1 of na and j+1 of nb, exactly in integers.
    const bool advance_a = j == nb || (i < na && int64_t(i + 1) * nb <= int64_t(j + 1) * na);
    if (advance_a) {
      soup.push_back({a0, circle_point(ra, i + 1, na, za), b0});
      ++i;
    } else {
      soup.push_back({a0, circle_point(rb, j + 1, nb, zb), b0});
      ++j;
    }
  }
}

void add_bottom(Soup& soup, double radius, int segments, int rings) {
  auto ring_count = [&](int k) {
    return std::max(6, static_cast<int>(std::lround(double(segments) * k / rings)));
  };
  auto ring_radius = [&](int k) { return k == rings ? radius : radius * k / rings; };
  const int n1 = rings == 1 ? segments : ring_count(1);
  const double r1 = ring_radius(1);
  for (int i = 0; i < n1; ++i)
    soup.push_back({Vec3{0, 0, 0}, circle_point(r1, i, n1, 0), circle_point(r1, i + 1, n1, 0)});
  for (int k = 2; k <= rings; ++k) {
    const int na = ring_count(k - 1), nb = k == rings ? segments : ring_count(k);
    // zip_rings with the inner ring first winds its triangles -z (a_i -> a_i+1 runs
    // counter-clockwise and b_j lies outside): swap two corners for +z.
    Soup ring;
    zip_rings(ring, ring_radius(k - 1), na, 0, ring_radius(k), nb, 0);
    for (auto& t : ring) std::swap(t[1], t[2]);
    soup.insert(soup.end(), ring.begin(), ring.end());
  }
}

// Rows of a surface of revolution from (r0, z0) to (r1, z1), `segments` facets around.
// Normal towards the axis (for r0 == r1 and z1 > z0): (lower_i, upper_i, lower_i+1) order.
void add_band(Soup& soup, double r0, double z0, double r1, double z1, int segments, int rows) {
  for (int k = 0; k < rows; ++k) {
    // Row boundaries from integer fractions so neighbouring bands share exact end points.
    const double ta = double(k) / rows, tb = double(k + 1) / rows;
    const double ra = k == 0 ? r0 : r0 + (r1 - r0) * ta, za = k == 0 ? z0 : z0 + (z1 - z0) * ta;
    const double rb = k + 1 == rows ? r1 : r0 + (r1 - r0) * tb,
                 zb = k + 1 == rows ? z1 : z0 + (z1 - z0) * tb;
    for (int i = 0; i < segments; ++i) {
      const Vec3 p00 = circle_point(ra, i, segments, za),
                 p10 = circle_point(ra, i + 1, segments, za);
      const Vec3 p01 = circle_point(rb, i, segments, zb),
                 p11 = circle_point(rb, i + 1, segments, zb);
      soup.push_back({p00, p01, p10});
      soup.push_back({p10, p01, p11});
    }
  }
}

int auto_rows(double length, double radius, int segments) {
  const double width = 2 * kPi * radius / segments;
  return std::max(1, static_cast<int>(std::lround(length / width)));
}

TriangleMesh finish(const Soup& soup, std::string source) {
  TriangleMesh mesh = weld_triangles(soup, std::move(source));
  validate_and_orient(mesh, true);
  return mesh;
}

void check_pan(double diameter, double rim_height, int segments, int rings, int rim_rows) {
  check(std::isfinite(diameter) && diameter > 0, "pan diameter must be > 0");
  check(std::isfinite(rim_height) && rim_height > 0, "rim height must be > 0");
  check(segments >= 6 && segments <= 100000, "segments must be in [6, 100000]");
  check(rings >= 1 && rings <= 10000, "rings must be in [1, 10000]");
  check(rim_rows >= 0 && rim_rows <= 10000, "rim rows must be in [0, 10000] (0 = automatic)");
}

}  // namespace

TriangleMesh make_pan(double diameter, double rim_height, int segments, int rings, int rim_rows) {
  check_pan(diameter, rim_height, segments, rings, rim_rows);
  const double r = diameter / 2;
  if (rim_rows == 0) rim_rows = auto_rows(rim_height, r, segments);
  Soup soup;
  add_bottom(soup, r, segments, rings);
  add_band(soup, r, 0, r, rim_height, segments, rim_rows);
  return finish(soup, "pan D=" + fmt(diameter) + " H=" + fmt(rim_height) + " segments=" +
                          std::to_string(segments) + " rings=" + std::to_string(rings) +
                          " rim_rows=" + std::to_string(rim_rows));
}

TriangleMesh make_flared_pan(double diameter, double rim_height, double lip_height,
                             double lip_angle_deg, int segments, int rings, int rim_rows,
                             int lip_rows) {
  check_pan(diameter, rim_height, segments, rings, rim_rows);
  check(std::isfinite(lip_height) && lip_height > 0, "lip height must be > 0");
  check(std::isfinite(lip_angle_deg) && lip_angle_deg >= 0 && lip_angle_deg < 80,
        "lip angle must be in [0, 80) degrees from the vertical");
  check(lip_rows >= 0 && lip_rows <= 10000, "lip rows must be in [0, 10000] (0 = automatic)");
  const double r = diameter / 2;
  const double r_top = r + lip_height * std::tan(lip_angle_deg * kPi / 180);
  const double slant = std::hypot(lip_height, r_top - r);
  if (rim_rows == 0) rim_rows = auto_rows(rim_height, r, segments);
  if (lip_rows == 0) lip_rows = auto_rows(slant, r, segments);
  Soup soup;
  add_bottom(soup, r, segments, rings);
  add_band(soup, r, 0, r, rim_height, segments, rim_rows);
  add_band(soup, r, rim_height, r_top, rim_height + lip_height, segments, lip_rows);
  return finish(soup, "flared pan D=" + fmt(diameter) + " H=" + fmt(rim_height) +
                          " lip=" + fmt(lip_height) + "@" + fmt(lip_angle_deg) + "deg segments=" +
                          std::to_string(segments) + " rings=" + std::to_string(rings));
}

TriangleMesh make_bucket(double bottom_diameter, double top_diameter, double height, int segments,
                         int rings) {
  check_pan(bottom_diameter, height, segments, rings, 0);
  check(std::isfinite(top_diameter) && top_diameter > 0, "bucket top diameter must be > 0");
  const double r0 = bottom_diameter / 2, r1 = top_diameter / 2;
  Soup soup;
  add_bottom(soup, r0, segments, rings);
  add_band(soup, r0, 0, r1, height, segments,
           auto_rows(std::hypot(height, r1 - r0), 0.5 * (r0 + r1), segments));
  return finish(soup, "bucket D=" + fmt(bottom_diameter) + "-" + fmt(top_diameter) +
                          " H=" + fmt(height) + " segments=" + std::to_string(segments));
}

TriangleMesh make_sphere(double diameter, int segments) {
  check(std::isfinite(diameter) && diameter > 0, "sphere diameter must be > 0");
  check(segments >= 6 && segments <= 100000, "segments must be in [6, 100000]");
  const double r = diameter / 2;
  const int layers = std::max(3, segments / 2);
  auto ring_r = [&](int k) { return r * std::sin(kPi * k / layers); };
  auto ring_z = [&](int k) { return r * (1 - std::cos(kPi * k / layers)); };
  Soup soup;
  for (int i = 0; i < segments; ++i) {
    soup.push_back({Vec3{0, 0, 0}, circle_point(ring_r(1), i + 1, segments, ring_z(1)),
                    circle_point(ring_r(1), i, segments, ring_z(1))});
    soup.push_back({Vec3{0, 0, diameter},
                    circle_point(ring_r(layers - 1), i, segments, ring_z(layers - 1)),
                    circle_point(ring_r(layers - 1), i + 1, segments, ring_z(layers - 1))});
  }
  for (int k = 1; k + 1 < layers; ++k)
    add_band(soup, ring_r(k), ring_z(k), ring_r(k + 1), ring_z(k + 1), segments, 1);
  return finish(soup, "sphere D=" + fmt(diameter) + " segments=" + std::to_string(segments));
}

TriangleMesh make_plate(double size, int divisions) {
  check(std::isfinite(size) && size > 0, "plate size must be > 0");
  check(divisions >= 1 && divisions <= 10000, "plate divisions must be in [1, 10000]");
  auto coord = [&](int i) { return -size / 2 + size * i / divisions; };
  Soup soup;
  for (int j = 0; j < divisions; ++j)
    for (int i = 0; i < divisions; ++i) {
      const Vec3 p00{coord(i), coord(j), 0}, p10{coord(i + 1), coord(j), 0};
      const Vec3 p01{coord(i), coord(j + 1), 0}, p11{coord(i + 1), coord(j + 1), 0};
      soup.push_back({p00, p10, p11});
      soup.push_back({p00, p11, p01});
    }
  TriangleMesh mesh =
      weld_triangles(soup, "plate size=" + fmt(size) + " divisions=" + std::to_string(divisions));
  validate_and_orient(mesh, false);  // a flat plate through its own box centre: keep +z
  return mesh;
}

TriangleMesh make_box(double lx, double ly, double lz, int divisions) {
  check(std::isfinite(lx) && lx > 0 && std::isfinite(ly) && ly > 0 && std::isfinite(lz) && lz > 0,
        "box sides must be > 0");
  check(divisions >= 1 && divisions <= 10000, "box divisions must be in [1, 10000]");
  const double lo[3] = {-lx / 2, -ly / 2, 0}, len[3] = {lx, ly, lz};
  auto coord = [&](int axis, int i) {
    return i == divisions ? lo[axis] + len[axis] : lo[axis] + len[axis] * i / divisions;
  };
  Soup soup;
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    for (int side = 0; side < 2; ++side) {
      auto point = [&](int i, int j) {
        double c[3];
        c[axis] = side ? coord(axis, divisions) : coord(axis, 0);
        c[u] = coord(u, i);
        c[v] = coord(v, j);
        return Vec3{c[0], c[1], c[2]};
      };
      for (int j = 0; j < divisions; ++j)
        for (int i = 0; i < divisions; ++i) {
          // (u, v, axis) is right-handed: u x v = +axis, so (p00, p10, p11) faces +axis, which
          // is inwards on the low side.
          std::array<Vec3, 3> t1{point(i, j), point(i + 1, j), point(i + 1, j + 1)};
          std::array<Vec3, 3> t2{point(i, j), point(i + 1, j + 1), point(i, j + 1)};
          if (side) std::swap(t1[1], t1[2]), std::swap(t2[1], t2[2]);
          soup.push_back(t1);
          soup.push_back(t2);
        }
    }
  }
  return finish(soup, "box " + fmt(lx) + "x" + fmt(ly) + "x" + fmt(lz) +
                          " divisions=" + std::to_string(divisions));
}

}  // namespace pellet
