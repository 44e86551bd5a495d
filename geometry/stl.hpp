// Triangle meshes: STL reading/writing, welding, validation and orientation.
//
// Units: whatever the file holds times `scale`; the project uses metres (a mm file is read with
// scale = 0.001).
//
// Invariants of a TriangleMesh returned by read_stl or by the generators (mesh_generators.hpp):
//  - vertices are welded: two corners with bit-identical coordinates (after scaling) are one
//    vertex, so triangles share vertex ids along common edges;
//  - no triangle has zero area, no two triangles use the same three vertices;
//  - the winding is consistent inside each connected component, and the normals (right-hand rule
//    of the vertex order) point to the side where particles live (see orient_towards_inside).
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "geometry/vec3.hpp"

namespace pellet {

struct TriangleMesh {
  std::vector<Vec3> vertices;                      // m (after scaling)
  std::vector<std::array<uint32_t, 3>> triangles;  // vertex ids, counter-clockwise seen from the
                                                   // particle side
  std::string source;                              // file name or generator description
};

// Thrown for files that cannot be used as walls. The message names the file and the line number
// (ASCII) or triangle index (0-based) at fault.
struct MeshError : std::runtime_error {
  using runtime_error::runtime_error;
};

// What validation found and fixed. Errors are thrown (MeshError); the counts of the error kinds
// are therefore 0 in a report returned by a successful read, and kept for completeness.
struct MeshReport {
  size_t open_edges = 0;           // edges used by one triangle only
  size_t nonmanifold_edges = 0;    // edges used by more than two triangles
  size_t duplicate_triangles = 0;  // (error)
  size_t zero_area_triangles = 0;  // (error)
  size_t flipped_triangles = 0;    // triangles whose winding was reversed to match their neighbours
  bool orientation_reversed = false;  // orient_towards_inside reversed a whole component
  std::vector<std::string> warnings;
};

struct Aabb {
  Vec3 lo{0, 0, 0}, hi{0, 0, 0};
  Vec3 centre() const { return 0.5 * (lo + hi); }
  Vec3 size() const { return hi - lo; }
};

// One closed loop of open (boundary) edges.
struct EdgeLoop {
  size_t vertex_count = 0;   // = number of edges in the loop
  Vec3 centre;               // mean of the loop's vertices
  double radius = 0;         // mean distance of the vertices from `centre`
  double radius_spread = 0;  // max - min of that distance; 0 for a perfect circle
  bool planar = false;       // all vertices within 1e-6 * radius of the plane through centre
  bool circular = false;     // planar, >= 6 vertices and radius_spread <= 1e-6 * radius
                             // (1e-6: shipped files hold float32 coordinates)
};

// Reads an ASCII or binary STL. The format is told from the content, not the file name: a file
// whose size is 84 + 50 n for the triangle count n in its header is binary unless its whole
// content is text starting with "solid" and holding "facet" (binary headers often start with
// "solid" too); otherwise a file starting with "solid" is parsed as ASCII. Facet normals in the
// file are ignored: the vertex order decides, then the mesh is made consistent and (if
// `orient_inside`) oriented with orient_towards_inside.
// Throws MeshError for: missing/unreadable file, truncated binary, ASCII syntax errors (with line
// number), NaN/Inf coordinates, zero-area and duplicate triangles (with triangle index).
// Warnings (in `report`, if given): open edges, non-manifold edges, non-orientable components.
TriangleMesh read_stl(const std::string& path, double scale = 1.0, MeshReport* report = nullptr,
                      bool orient_inside = true);

// Writers (binary: 80-byte header, little-endian float32; ASCII: "solid <name>" ... ). The facet
// normal written is the unit right-hand-rule normal. Throw MeshError if the file cannot be written.
void write_stl_binary(const TriangleMesh& mesh, const std::string& path);
void write_stl_ascii(const TriangleMesh& mesh, const std::string& path);

// Builds a welded mesh from a triangle soup (exact coordinate match; -0 and +0 are the same).
TriangleMesh weld_triangles(const std::vector<std::array<Vec3, 3>>& soup, std::string source);

// Validates a welded mesh and makes its winding consistent, then orients it (if `orient_inside`).
// Throws MeshError (zero-area, duplicate triangles; message prefixed with mesh.source).
MeshReport validate_and_orient(TriangleMesh& mesh, bool orient_inside = true);

// Orientation rule, applied per connected component after the winding has been made consistent:
//  - closed component (no open edges): normals point inwards, i.e. its signed volume
//    (1/6) sum v0 . (v1 x v2) is made negative (a closed box holds particles inside);
//  - open component (a pan): the normals point to the side holding c, the centre of the whole
//    mesh's bounding box (the pan axis point (0, 0, h/2)): sum over triangles of
//    area * n . (c - centroid) is made positive. A sum that is zero within round-off (a flat
//    plate through c) keeps the given orientation.
// Returns true if any component was reversed.
bool orient_towards_inside(TriangleMesh& mesh);

// Unit normal (right-hand rule) and area of triangle t.
Vec3 triangle_normal(const TriangleMesh& mesh, size_t t);
double triangle_area(const TriangleMesh& mesh, size_t t);
double surface_area(const TriangleMesh& mesh);   // m^2
double signed_volume(const TriangleMesh& mesh);  // m^3, > 0 for outward normals of a closed mesh
Aabb bounding_box(const TriangleMesh& mesh);
// Loops of open edges, sorted by decreasing vertex count (then by centre z).
std::vector<EdgeLoop> open_edge_loops(const TriangleMesh& mesh);

}  // namespace pellet
