// Edge and vertex adjacency of a welded TriangleMesh (compressed-row tables, built once).
// Local edge k of triangle t runs from vertex k to vertex (k + 1) % 3.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "geometry/stl.hpp"

namespace pellet {

struct MeshTopology {
  std::vector<std::array<uint32_t, 2>> edges;      // vertex ids, edges[e][0] < edges[e][1]
  std::vector<uint32_t> edge_tri_begin;            // size edges + 1
  std::vector<uint32_t> edge_tris;                 // triangles using edge e, ascending
  std::vector<std::array<uint32_t, 3>> tri_edges;  // global edge id of each local edge
  std::vector<uint32_t> vertex_tri_begin;          // size vertices + 1
  std::vector<uint32_t> vertex_tris;               // triangles using vertex v, ascending
  std::vector<uint32_t> vertex_nbr_begin;          // size vertices + 1
  std::vector<uint32_t> vertex_nbrs;               // vertices joined to v by an edge, ascending

  uint32_t edge_valence(uint32_t e) const { return edge_tri_begin[e + 1] - edge_tri_begin[e]; }
  size_t open_edge_count() const;
  size_t nonmanifold_edge_count() const;
};

MeshTopology build_topology(const TriangleMesh& mesh);

// Connected components through manifold edges (edges with exactly two triangles).
// Returns the component id of every triangle (0, 1, ... in order of first triangle).
std::vector<uint32_t> manifold_components(const TriangleMesh& mesh, const MeshTopology& topo,
                                          uint32_t* count);

}  // namespace pellet
