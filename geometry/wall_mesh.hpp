// Sphere-wall contacts against a triangulated wall, in the wall's body frame (m).
//
// The mesh is the pan (or any wall) in its body frame; the engine moves the query points into
// that frame each step (style.md 7). One CGAL AABB tree is built in the constructor, with
// accelerate_distance_queries(), so every const member is safe to call from many threads at once
// (no lazy state, no mutable members). CGAL stays in wall_mesh.cpp.
//
// Contact rule (model.md section 4), sphere of centre c and radius r:
//  1. For each candidate triangle, the closest point q and its feature (face, edge or vertex;
//     Ericson, "Real-Time Collision Detection", 2005, sec. 5.1.5, region method).
//  2. A candidate is kept only if q is a local minimum of the distance to the whole surface:
//     an edge point must be the closest point of every triangle on that edge, a vertex the
//     closest point of every triangle around it (its normal cone / Voronoi region test).
//     On a flat or smooth surface this leaves one contact whatever the triangulation; at a
//     concave corner (pan bottom meets rim) it leaves one per face, as a real corner does.
//  3. Front contact: c on the particle side of the feature (in front of its face, or of at least
//     one face of its edge/vertex) or the feature lies on an open boundary (the rim top, treated
//     as a thin two-sided edge): overlap = r - |c - q| > 0, normal = (c - q) / |c - q|, or the
//     face normal for face contacts (so a flat wall is exact).
//  4. Back-side (tunnelled) contact: c behind the face (negative signed distance -depth), or
//     behind every face around an interior edge/vertex, with depth <= r + backside_margin:
//     overlap = r + depth, normal = the face normal (for edges/vertices (q - c)/|q - c|), so a
//     particle pushed through the soft wall is pushed back to the inside. Such contacts carry
//     `behind`; the engine applies one only to a particle whose contact history says it was
//     on the front of that wall at a similar normal (it came through the wall), never to one
//     that went over an open rim and is outside (src/core/stepper.hpp, wall_forces_of).
//  5. Candidates are taken back-side first (deepest first), then by increasing distance; a
//     candidate whose edge/vertex belongs to an already accepted triangle, or whose point
//     coincides with an accepted point, is dropped (guards against round-off in 2).
//  6. A candidate whose normal is within smooth_angle_deg of an accepted contact's normal is
//     dropped: the facets of a curved wall (the rim polygon meets at 180 - 360/segments deg,
//     a concave edge) then give one contact, the nearest, instead of two nearly parallel ones
//     that would double the force. Corners sharper than that (the 90 deg bottom-rim corner)
//     keep one contact per face.
#pragma once
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "geometry/stl.hpp"

namespace pellet {

struct WallContact {
  Vec3 point;      // contact point on the mesh (body frame, m)
  Vec3 normal;     // unit vector from the wall towards the sphere centre (body frame)
  double overlap;  // > 0 (m)
  uint32_t triangle;
  uint8_t feature;      // 0 face, 1..3 edge (v0v1, v1v2, v2v0), 4..6 vertex v0, v1, v2
  bool behind = false;  // back-side (tunnelled) contact, rule 4
};

enum : uint8_t { kFeatureFace = 0, kFeatureEdge0 = 1, kFeatureVertex0 = 4 };

// What sphere_contacts can promise about the query's neighbourhood when its one contact is a
// front face contact: while the centre stays within `margin` (m) of the query's centre (same
// radius, same candidates), and face_contact finds it still in front of the face and touching
// it, sphere_contacts would again give exactly one contact, that face contact, as face_contact
// computes it alone. triangle = kNoTriangle: no such promise.
struct SingleFaceBound {
  static constexpr uint32_t kNoTriangle = UINT32_MAX;
  uint32_t triangle = kNoTriangle;
  double margin = 0;
};

// Closest point on triangle (a, b, c) to p, Ericson's region method. `feature` gets the region
// with the numbering of WallContact::feature.
Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c,
                               uint8_t* feature);

struct WallMeshOptions {
  // Depth beyond the radius within which a tunnelled centre is still pushed back (m).
  double backside_margin = 0.005;
  // Contacts whose normals differ by less than this belong to one smooth surface (deg).
  double smooth_angle_deg = 20;
};

class WallMesh {
 public:
  // sphere_contacts keeps at most this many candidates (the closest ones) on its stack.
  static constexpr int kMaxCandidates = 256;

  // Takes a validated, oriented mesh (read_stl or a generator). Throws MeshError if it is empty,
  // holds a degenerate triangle or the options are out of range.
  explicit WallMesh(TriangleMesh mesh, WallMeshOptions options = WallMeshOptions());
  ~WallMesh();
  WallMesh(WallMesh&&) noexcept;
  WallMesh& operator=(WallMesh&&) noexcept;
  WallMesh(const WallMesh&) = delete;
  WallMesh& operator=(const WallMesh&) = delete;

  const TriangleMesh& mesh() const;
  size_t triangle_count() const;
  const Vec3& normal(uint32_t triangle) const;  // unit, towards the particle side
  double backside_margin() const;
  const WallMeshOptions& options() const;

  // All triangles with distance(p, triangle) <= range, ascending ids (AABB box query, then
  // the exact point-triangle distance). `out` is cleared first; reuse it to avoid allocations.
  // nearest_first: ordered by distance to p instead (ties by id), the order sphere_contacts is
  // fastest with (it skips the triangles coplanar with a face contact it has found).
  void triangles_near(const Vec3& p, double range, std::vector<uint32_t>& out,
                      bool nearest_first = false) const;

  // Contacts of the sphere (centre, radius) with the candidate triangles tris[0..n) (typically
  // from triangles_near with range >= radius + backside_margin). Writes at most max_out
  // contacts and returns their number. No heap allocation. Once a front face contact is found,
  // the later candidates in its plane are skipped: in a plane the face point is the nearest,
  // their edges and vertices are no local minima (rule 2) or fall to rules 5-6.
  // clearance (optional): 0 if some candidate came within the contact tests' range; else how
  // far (m) the centre may move, any direction, before one could: until then the same
  // candidates give no contact, whatever max_out.
  // single_face (optional): see SingleFaceBound. It holds when no candidate but the contact's
  // triangle came within the distance tests' range; the margin is the lesser of that clearance
  // and the distance of the centre's projection from the triangle's edges (its face region).
  int sphere_contacts(const Vec3& centre, double radius, const uint32_t* tris, size_t n,
                      WallContact* out, int max_out, double* clearance = nullptr,
                      SingleFaceBound* single_face = nullptr) const;
  // The front face contact of the sphere with triangle t, computed as sphere_contacts computes
  // it (the same operations, so bit for bit the same contact where single_face promised it).
  // False, and nothing written, unless the centre's plane distance s is in [0, radius - 1 nm):
  // in front, and touching with a nanometre to spare for the round-off of sphere_contacts' own
  // distance test (its closest point is computed another way).
  bool face_contact(const Vec3& centre, double radius, uint32_t t, WallContact* out) const;

  // Unsigned distance to the mesh and the closest point on it (CGAL accelerated).
  double distance(const Vec3& p) const;
  // Inside a closed mesh: the parity of a ray's crossings, taken by the majority of three rays in
  // unrelated directions (a ray through an edge or a vertex counts it twice or not at all).
  // Meaningless for an open mesh.
  bool encloses(const Vec3& p) const;
  // How many triangles the ray from p along `direction` (any length > 0) crosses.
  size_t crossings(const Vec3& p, const Vec3& direction) const;
  // The same distance (bit for bit, up to ties between closest points), seeded with the corner
  // of triangle *closest (a triangle index; an index >= the triangle count asks CGAL for a hint
  // from its k-d tree, which allocates); returns the triangle of the closest point in *closest.
  // For repeated queries of one moving point: no allocation, and the bound starts tight.
  double distance(const Vec3& p, uint32_t* closest) const;
  Vec3 closest_point(const Vec3& p) const;
  Vec3 closest_point(const Vec3& p, uint32_t* triangle) const;

  const Aabb& bounds() const;
  // True if p lies in the bounding box grown by `margin` on every side.
  bool near_bounds(const Vec3& p, double margin) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pellet
