#include "geometry/mesh_topology.hpp"

#include <algorithm>
#include <tuple>

namespace pellet {

size_t MeshTopology::open_edge_count() const {
  size_t n = 0;
  for (uint32_t e = 0; e < edges.size(); ++e) n += edge_valence(e) == 1;
  return n;
}

size_t MeshTopology::nonmanifold_edge_count() const {
  size_t n = 0;
  for (uint32_t e = 0; e < edges.size(); ++e) n += edge_valence(e) > 2;
  return n;
}

MeshTopology build_topology(const TriangleMesh& mesh) {
  MeshTopology topo;
  const size_t nt = mesh.triangles.size(), nv = mesh.vertices.size();
  // (a, b, triangle, local edge) with a < b, sorted: equal edges become neighbours.
  std::vector<std::tuple<uint32_t, uint32_t, uint32_t, uint8_t>> half;
  half.reserve(3 * nt);
  for (uint32_t t = 0; t < nt; ++t) {
    const auto& tri = mesh.triangles[t];
    for (uint8_t k = 0; k < 3; ++k) {
      uint32_t a = tri[k], b = tri[(k + 1) % 3];
      if (a > b) std::swap(a, b);
      half.emplace_back(a, b, t, k);
    }
  }
  std::sort(half.begin(), half.end());
  topo.tri_edges.assign(nt, {0, 0, 0});
  topo.edge_tri_begin.push_back(0);
  for (size_t i = 0; i < half.size();) {
    const uint32_t a = std::get<0>(half[i]), b = std::get<1>(half[i]);
    const uint32_t e = static_cast<uint32_t>(topo.edges.size());
    topo.edges.push_back({a, b});
    for (; i < half.size() && std::get<0>(half[i]) == a && std::get<1>(half[i]) == b; ++i) {
      topo.edge_tris.push_back(std::get<2>(half[i]));
      topo.tri_edges[std::get<2>(half[i])][std::get<3>(half[i])] = e;
    }
    topo.edge_tri_begin.push_back(static_cast<uint32_t>(topo.edge_tris.size()));
  }
  // Vertex -> triangles (ascending because t ascends).
  std::vector<uint32_t> count(nv + 1, 0);
  for (const auto& tri : mesh.triangles)
    for (uint32_t v : tri) ++count[v + 1];
  for (size_t v = 0; v < nv; ++v) count[v + 1] += count[v];
  topo.vertex_tri_begin = count;
  topo.vertex_tris.resize(3 * nt);
  for (uint32_t t = 0; t < nt; ++t)
    for (uint32_t v : mesh.triangles[t]) topo.vertex_tris[count[v]++] = t;
  // Vertex -> neighbour vertices through edges (edges are sorted by (a, b)).
  std::fill(count.begin(), count.end(), 0);
  for (const auto& e : topo.edges) {
    ++count[e[0] + 1];
    ++count[e[1] + 1];
  }
  for (size_t v = 0; v < nv; ++v) count[v + 1] += count[v];
  topo.vertex_nbr_begin = count;
  topo.vertex_nbrs.resize(2 * topo.edges.size());
  for (const auto& e : topo.edges) {
    topo.vertex_nbrs[count[e[0]]++] = e[1];
    topo.vertex_nbrs[count[e[1]]++] = e[0];
  }
  for (size_t v = 0; v < nv; ++v)
    std::sort(topo.vertex_nbrs.begin() + topo.vertex_nbr_begin[v],
              topo.vertex_nbrs.begin() + topo.vertex_nbr_begin[v + 1]);
  return topo;
}

std::vector<uint32_t> manifold_components(const TriangleMesh& mesh, const MeshTopology& topo,
                                          uint32_t* count) {
  const uint32_t none = UINT32_MAX;
  std::vector<uint32_t> comp(mesh.triangles.size(), none), stack;
  uint32_t n = 0;
  for (uint32_t seed = 0; seed < comp.size(); ++seed) {
    if (comp[seed] != none) continue;
    comp[seed] = n;
    stack.push_back(seed);
    while (!stack.empty()) {
      const uint32_t t = stack.back();
      stack.pop_back();
      for (uint32_t e : topo.tri_edges[t]) {
        if (topo.edge_valence(e) != 2) continue;
        for (uint32_t i = topo.edge_tri_begin[e]; i < topo.edge_tri_begin[e + 1]; ++i) {
          const uint32_t u = topo.edge_tris[i];
          if (comp[u] == none) {
            comp[u] = n;
            stack.push_back(u);
          }
        }
      }
    }
    ++n;
  }
  if (count) *count = n;
  return comp;
}

}  // namespace pellet
