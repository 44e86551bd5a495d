#include "geometry/wall_mesh.hpp"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <string>
#include <utility>

#include "geometry/mesh_topology.hpp"

namespace pellet {
namespace {

using K = CGAL::Simple_cartesian<double>;
using CgalTriangles = std::vector<K::Triangle_3>;
using Primitive = CGAL::AABB_triangle_primitive<K, CgalTriangles::const_iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

K::Point_3 to_cgal(const Vec3& v) { return {v.x, v.y, v.z}; }
Vec3 from_cgal(const K::Point_3& p) { return {p.x(), p.y(), p.z()}; }

struct TriData {
  Vec3 v[3];         // corners
  Vec3 n;            // unit normal
  uint32_t vid[3];   // vertex ids
  uint32_t edge[3];  // global edge id of local edge k (v_k -> v_k+1)
};

// Range query: descend into nodes whose box overlaps the query box, and test each primitive
// with the exact point-triangle distance (no box-triangle test in between). The traversal-traits
// interface is the one CGAL's own all_intersected_primitives uses.
struct RangeTraits {
  const TriData* tri;
  CgalTriangles::const_iterator base;
  Vec3 p;
  double range2;
  std::vector<uint32_t>* out;
  std::vector<std::pair<double, uint32_t>>* with_distance;  // if set: (d^2, t) instead of out
  bool go_further() const { return true; }
  void intersection(const CGAL::Bbox_3&, const Primitive& primitive);
  bool do_intersect(const CGAL::Bbox_3& query,
                    const CGAL::AABB_node<Tree::AABB_traits>& node) const {
    return CGAL::do_overlap(query, node.bbox());
  }
};

struct Candidate {
  Vec3 point, normal;
  double overlap;
  double key;  // back-side: -depth; front: distance
  uint32_t triangle;
  uint32_t feature_id;  // triangle, edge or vertex id
  uint8_t feature;
  bool behind;
};

// Uninitialised stack slot: a plain Candidate array would zero 256 Vec3 pairs on every call.
union CandidateSlot {
  Candidate c;
  CandidateSlot() {}
};

bool before(const Candidate& a, const Candidate& b) {
  if (a.behind != b.behind) return a.behind;
  if (a.key != b.key) return a.key < b.key;
  if (a.triangle != b.triangle) return a.triangle < b.triangle;
  return a.feature < b.feature;
}

}  // namespace

void RangeTraits::intersection(const CGAL::Bbox_3&, const Primitive& primitive) {
  const uint32_t t = static_cast<uint32_t>(primitive.id() - base);
  uint8_t f;
  const TriData& d = tri[t];
  const double d2 = norm2(p - closest_point_on_triangle(p, d.v[0], d.v[1], d.v[2], &f));
  if (d2 > range2) return;
  if (with_distance)
    with_distance->push_back({d2, t});
  else
    out->push_back(t);
}

namespace {
// The body of closest_point_on_triangle, inlined into sphere_contacts: called, its 24-byte
// result came back through memory, and the candidate built from it stalled on store forwarding.
[[gnu::always_inline]] inline Vec3 closest_point_inline(const Vec3& p, const Vec3& a, const Vec3& b,
                                                        const Vec3& c, uint8_t* feature) {
  // Ericson (2005), "Real-Time Collision Detection", sec. 5.1.5, ClosestPtPointTriangle.
  auto region = [feature](uint8_t f, const Vec3& q) {
    *feature = f;
    return q;
  };
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return region(kFeatureVertex0 + 0, a);
  const Vec3 bp = p - b;
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return region(kFeatureVertex0 + 1, b);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return region(kFeatureEdge0 + 0, a + (d1 / (d1 - d3)) * ab);
  const Vec3 cp = p - c;
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return region(kFeatureVertex0 + 2, c);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return region(kFeatureEdge0 + 2, a + (d2 / (d2 - d6)) * ac);
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return region(kFeatureEdge0 + 1, b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b));
  const double denom = 1 / (va + vb + vc);
  *feature = kFeatureFace;
  return a + (vb * denom) * ab + (vc * denom) * ac;
}
}  // namespace

Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c,
                               uint8_t* feature) {
  return closest_point_inline(p, a, b, c, feature);
}

struct WallMesh::Impl {
  TriangleMesh mesh;
  WallMeshOptions options;
  double margin;
  double smooth_cos;  // cos(smooth_angle_deg)
  Aabb box;
  std::vector<TriData> tri;
  MeshTopology topo;
  std::vector<uint8_t> vertex_on_boundary;  // some edge at the vertex is not shared by exactly 2
  CgalTriangles cgal_tris;
  Tree tree;

  // Per triangle: unit normal and first corner, the signed distance is dot(x - v0, n) exactly
  // as plane_distance computes it; 48 bytes, so the plane pre-filter of sphere_contacts reads
  // one or two cache lines per candidate instead of the whole TriData.
  struct Plane {
    Vec3 n, v0;
  };
  std::vector<Plane> planes;
  // Per triangle: id of its plane, shared by the triangles whose normal and offset agree to
  // 1e-12 (the flat pan bottom is one plane).
  std::vector<uint32_t> plane_group;

  double plane_distance(uint32_t t, const Vec3& c) const { return dot(c - tri[t].v[0], tri[t].n); }

  // Is q on edge e the closest point of every triangle using e? (normal-cone test)
  bool edge_is_local_min(uint32_t e, const Vec3& diff) const {
    const Vec3& a = mesh.vertices[topo.edges[e][0]];
    const Vec3 dir = mesh.vertices[topo.edges[e][1]] - a;
    const double dd = norm2(dir), dn = norm(diff);
    for (uint32_t i = topo.edge_tri_begin[e]; i < topo.edge_tri_begin[e + 1]; ++i) {
      const TriData& u = tri[topo.edge_tris[i]];
      const uint32_t* id = u.vid;
      const uint32_t w = (id[0] != topo.edges[e][0] && id[0] != topo.edges[e][1])   ? id[0]
                         : (id[1] != topo.edges[e][0] && id[1] != topo.edges[e][1]) ? id[1]
                                                                                    : id[2];
      const Vec3 aw = mesh.vertices[w] - a;
      const Vec3 perp = aw - (dot(aw, dir) / dd) * dir;  // into triangle u, perpendicular to e
      if (dot(diff, perp) > 1e-10 * dn * norm(perp)) return false;
    }
    return true;
  }
  bool vertex_is_local_min(uint32_t v, const Vec3& diff) const {
    const Vec3& p = mesh.vertices[v];
    const double dn = norm(diff);
    for (uint32_t i = topo.vertex_nbr_begin[v]; i < topo.vertex_nbr_begin[v + 1]; ++i) {
      const Vec3 e = mesh.vertices[topo.vertex_nbrs[i]] - p;
      if (dot(diff, e) > 1e-10 * dn * norm(e)) return false;
    }
    return true;
  }
  bool triangle_has_edge(uint32_t t, uint32_t e) const {
    return tri[t].edge[0] == e || tri[t].edge[1] == e || tri[t].edge[2] == e;
  }
  bool triangle_has_vertex(uint32_t t, uint32_t v) const {
    return tri[t].vid[0] == v || tri[t].vid[1] == v || tri[t].vid[2] == v;
  }
};

WallMesh::WallMesh(TriangleMesh mesh, WallMeshOptions options) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.mesh = std::move(mesh);
  m.options = options;
  m.margin = options.backside_margin;
  m.smooth_cos = std::cos(options.smooth_angle_deg * 3.14159265358979323846 / 180);
  if (m.mesh.triangles.empty()) throw MeshError(m.mesh.source + ": wall mesh has no triangles");
  if (!(m.margin >= 0 && std::isfinite(m.margin)))
    throw MeshError(m.mesh.source + ": backside margin must be finite and >= 0");
  if (!(options.smooth_angle_deg >= 0 && options.smooth_angle_deg < 90))
    throw MeshError(m.mesh.source + ": smooth angle must be in [0, 90) degrees");
  m.box = bounding_box(m.mesh);
  m.topo = build_topology(m.mesh);
  const size_t nt = m.mesh.triangles.size();
  m.tri.resize(nt);
  m.cgal_tris.reserve(nt);
  for (size_t t = 0; t < nt; ++t) {
    TriData& d = m.tri[t];
    for (int k = 0; k < 3; ++k) {
      d.vid[k] = m.mesh.triangles[t][k];
      d.v[k] = m.mesh.vertices[d.vid[k]];
      d.edge[k] = m.topo.tri_edges[t][k];
    }
    const Vec3 cr = cross(d.v[1] - d.v[0], d.v[2] - d.v[0]);
    if (!(norm(cr) > 0) || !isfinite(cr))
      throw MeshError(m.mesh.source + ": triangle " + std::to_string(t) +
                      " is degenerate (zero area)");
    d.n = normalized(cr);
    m.planes.push_back({d.n, d.v[0]});
    m.cgal_tris.emplace_back(to_cgal(d.v[0]), to_cgal(d.v[1]), to_cgal(d.v[2]));
  }
  {
    std::map<std::array<int64_t, 4>, uint32_t> groups;
    const double scale = 1 + norm(m.box.size());
    auto q = [](double v) { return static_cast<int64_t>(std::llround(v * 1e12)); };
    m.plane_group.resize(nt);
    for (size_t t = 0; t < nt; ++t) {
      const Vec3& n = m.tri[t].n;
      const std::array<int64_t, 4> key{q(n.x), q(n.y), q(n.z), q(dot(n, m.tri[t].v[0]) / scale)};
      m.plane_group[t] = groups.emplace(key, static_cast<uint32_t>(groups.size())).first->second;
    }
  }
  m.vertex_on_boundary.assign(m.mesh.vertices.size(), 0);
  for (uint32_t e = 0; e < m.topo.edges.size(); ++e)
    if (m.topo.edge_valence(e) != 2)
      m.vertex_on_boundary[m.topo.edges[e][0]] = m.vertex_on_boundary[m.topo.edges[e][1]] = 1;
  // Build the tree and the distance-query search tree now, not lazily on the first (possibly
  // concurrent) query.
  m.tree.insert(m.cgal_tris.cbegin(), m.cgal_tris.cend());
  m.tree.build();
  m.tree.accelerate_distance_queries();
}

WallMesh::~WallMesh() = default;
WallMesh::WallMesh(WallMesh&&) noexcept = default;
WallMesh& WallMesh::operator=(WallMesh&&) noexcept = default;

const TriangleMesh& WallMesh::mesh() const { return impl_->mesh; }
size_t WallMesh::triangle_count() const { return impl_->tri.size(); }
const Vec3& WallMesh::normal(uint32_t t) const { return impl_->tri[t].n; }
double WallMesh::backside_margin() const { return impl_->margin; }
const WallMeshOptions& WallMesh::options() const { return impl_->options; }
const Aabb& WallMesh::bounds() const { return impl_->box; }

bool WallMesh::near_bounds(const Vec3& p, double margin) const {
  const Aabb& b = impl_->box;
  return p.x >= b.lo.x - margin && p.x <= b.hi.x + margin && p.y >= b.lo.y - margin &&
         p.y <= b.hi.y + margin && p.z >= b.lo.z - margin && p.z <= b.hi.z + margin;
}

void WallMesh::triangles_near(const Vec3& p, double range, std::vector<uint32_t>& out,
                              bool nearest_first) const {
  out.clear();
  if (!(range >= 0)) return;
  const Impl& m = *impl_;
  // Grow the box a little so that round-off in the box overlap test cannot lose a triangle at
  // exactly `range`; the exact distance decides.
  const double r = range * (1 + 1e-9) + 1e-12 * (1 + norm(m.box.size()));
  const CGAL::Bbox_3 query(p.x - r, p.y - r, p.z - r, p.x + r, p.y + r, p.z + r);
  thread_local std::vector<std::pair<double, uint32_t>> by_distance;
  by_distance.clear();
  RangeTraits traits{m.tri.data(),
                     m.cgal_tris.cbegin(),
                     p,
                     range * range,
                     &out,
                     nearest_first ? &by_distance : nullptr};
  m.tree.traversal(query, traits);
  if (!nearest_first) {
    std::sort(out.begin(), out.end());
    return;
  }
  std::sort(by_distance.begin(), by_distance.end());
  out.resize(by_distance.size());
  for (size_t k = 0; k < out.size(); ++k) out[k] = by_distance[k].second;
}

bool WallMesh::face_contact(const Vec3& c, double radius, uint32_t t, WallContact* out) const {
  const Impl& m = *impl_;
  // planes[t].n is tri[t].n (one copy of it), so the whole contact comes from one 48-byte record.
  const Impl::Plane& pl = m.planes[t];
  const double s = dot(c - pl.v0, pl.n);
  if (!(s >= 0 && s < radius - 1e-9)) return false;
  out->point = c - s * pl.n;
  out->normal = pl.n;
  out->overlap = radius - std::abs(s);
  out->triangle = t;
  out->feature = kFeatureFace;
  out->behind = false;
  return true;
}

int WallMesh::sphere_contacts(const Vec3& c, double radius, const uint32_t* tris, size_t n,
                              WallContact* out, int max_out, double* clearance,
                              SingleFaceBound* single_face) const {
  const Impl& m = *impl_;
  CandidateSlot slots[kMaxCandidates];
  int nbuf = 0;
  const double reach = radius + m.margin;
  // Smallest move of the centre that could let a rejected triangle pass the three distance
  // tests below (plane distance and point distance change by at most the move); 0 once one
  // passed them. clear_rejected: the same over the rejected ones only; passed: how many passed.
  double clear = INFINITY, clear_rejected = INFINITY;
  int passed = 0;
  uint32_t face_plane = UINT32_MAX;  // plane of a front face contact found so far
  for (size_t i = 0; i < n; ++i) {
    const uint32_t t = tris[i];
    if (m.plane_group[t] == face_plane) continue;
    // Cheap reject: every point of the triangle is at least |plane distance| away, so a sphere
    // clear of the plane in front (s >= r) or beyond the back-side reach cannot touch it.
    const double s_plane = dot(c - m.planes[t].v0, m.planes[t].n);
    if (s_plane >= radius || s_plane < -reach) {
      clear_rejected =
          std::min(clear_rejected, s_plane >= radius ? s_plane - radius : -reach - s_plane);
      continue;
    }
    const TriData& d = m.tri[t];
    // The closest point is inlined and the feature has its own variable, so the point stays in
    // registers: returned through memory, it stalled the candidate's copy into the slots on
    // store forwarding.
    Candidate cand;
    uint8_t feature = 0;
    cand.point = closest_point_inline(c, d.v[0], d.v[1], d.v[2], &feature);
    cand.feature = feature;
    const Vec3 diff = c - cand.point;
    const double d2 = norm2(diff);
    if (d2 > reach * reach) {
      clear_rejected = std::min(clear_rejected, std::sqrt(d2) - reach);
      continue;
    }
    // In front of this triangle's plane, the centre is behind no feature of it (a back-side
    // edge or vertex contact needs the centre behind every face around it, this one included):
    // only a front contact is possible, and it needs distance < radius.
    if (s_plane >= 0 && d2 >= radius * radius) {
      // to go behind, or in
      clear_rejected = std::min(clear_rejected, std::min(s_plane, std::sqrt(d2) - radius));
      continue;
    }
    clear = 0;
    ++passed;
    cand.triangle = t;
    bool boundary = false, behind = true;
    double dist;
    if (cand.feature == kFeatureFace) {
      const double s = s_plane;
      behind = s < 0;
      dist = std::abs(s);
      cand.point = c - s * d.n;  // exact on a flat wall
      cand.feature_id = t;
    } else if (cand.feature < kFeatureVertex0) {
      const uint32_t e = d.edge[cand.feature - kFeatureEdge0];
      cand.feature_id = e;
      boundary = m.topo.edge_valence(e) != 2;
      for (uint32_t k = m.topo.edge_tri_begin[e]; k < m.topo.edge_tri_begin[e + 1]; ++k)
        behind = behind && m.plane_distance(m.topo.edge_tris[k], c) < 0;
      if (!m.edge_is_local_min(e, diff)) continue;
      dist = std::sqrt(d2);
    } else {
      const uint32_t v = d.vid[cand.feature - kFeatureVertex0];
      cand.feature_id = v;
      boundary = m.vertex_on_boundary[v] != 0;
      for (uint32_t k = m.topo.vertex_tri_begin[v]; k < m.topo.vertex_tri_begin[v + 1]; ++k)
        behind = behind && m.plane_distance(m.topo.vertex_tris[k], c) < 0;
      if (!m.vertex_is_local_min(v, diff)) continue;
      dist = std::sqrt(d2);
    }
    cand.behind = behind && !boundary;
    if (cand.behind) {
      if (dist > reach) continue;
      cand.overlap = radius + dist;
      cand.key = -dist;
      cand.normal = cand.feature == kFeatureFace || dist == 0 ? d.n : -(diff / dist);
    } else {
      if (!(dist < radius)) continue;
      cand.overlap = radius - dist;
      cand.key = dist;
      cand.normal = cand.feature == kFeatureFace || dist == 0 ? d.n : diff / dist;
      if (cand.feature == kFeatureFace) face_plane = m.plane_group[t];
    }
    // Keep slots sorted; when full, drop the last (farthest) candidate.
    if (nbuf == kMaxCandidates) {
      if (!before(cand, slots[nbuf - 1].c)) continue;
      --nbuf;
    }
    int j = nbuf++;
    for (; j > 0 && before(cand, slots[j - 1].c); --j) slots[j].c = slots[j - 1].c;
    slots[j].c = cand;
  }
  int nout = 0;
  const double coincide2 = 1e-18 * radius * radius;
  for (int i = 0; i < nbuf && nout < max_out; ++i) {
    const Candidate& cand = slots[i].c;
    bool keep = true;
    for (int j = 0; j < nout && keep; ++j) {
      const uint32_t at = out[j].triangle;
      if (cand.feature != kFeatureFace && cand.feature < kFeatureVertex0)
        keep = !m.triangle_has_edge(at, cand.feature_id);
      else if (cand.feature >= kFeatureVertex0)
        keep = !m.triangle_has_vertex(at, cand.feature_id);
      keep = keep && norm2(cand.point - out[j].point) > coincide2;
      keep = keep && dot(cand.normal, out[j].normal) < m.smooth_cos;
    }
    if (!keep) continue;
    // Field by field: a WallContact built whole was assembled on the stack from narrow stores
    // and copied with wide loads, which stalled on store forwarding (a fifth of this
    // function's samples in the wet bed).
    WallContact& o = out[nout++];
    o.point = cand.point;
    o.normal = cand.normal;
    o.overlap = cand.overlap;
    o.triangle = cand.triangle;
    o.feature = cand.feature;
    o.behind = cand.behind;
  }
  clear = std::min(clear, clear_rejected);
  if (clearance) *clearance = std::max(clear, 0.0);
  if (single_face) {
    single_face->triangle = SingleFaceBound::kNoTriangle;
    if (passed == 1 && nout == 1 && out[0].feature == kFeatureFace && !out[0].behind) {
      // The face region: the projection q of the centre stays inside the triangle while it
      // moves less than q's distance to the nearest edge line (q moves no more than c).
      const uint32_t t = out[0].triangle;
      const TriData& d = m.tri[t];
      const Vec3& q = out[0].point;
      double inside = INFINITY;
      for (int k = 0; k < 3; ++k) {
        const Vec3 e = d.v[(k + 1) % 3] - d.v[k];
        inside = std::min(inside, norm(cross(e, q - d.v[k])) / norm(e));
      }
      single_face->triangle = t;
      single_face->margin = std::min(clear_rejected, inside);
    }
  }
  return nout;
}

bool WallMesh::encloses(const Vec3& p) const {
  static const Vec3 kDirections[3] = {
      {0.5773502691896258, 0.5962847939999439, 0.5576775686748447},
      {-0.3110728205378263, 0.8426152466245367, -0.4395628118963741},
      {0.7071067811865476, -0.2236067977499790, -0.6708203932499369}};
  int odd = 0;
  for (const Vec3& d : kDirections) odd += int(crossings(p, d) % 2);
  return odd >= 2;
}

size_t WallMesh::crossings(const Vec3& p, const Vec3& direction) const {
  const K::Ray_3 ray(to_cgal(p), K::Vector_3(direction.x, direction.y, direction.z));
  return impl_->tree.number_of_intersected_primitives(ray);
}

double WallMesh::distance(const Vec3& p) const {
  uint32_t no_hint = UINT32_MAX;  // CGAL's k-d tree gives the hint
  return distance(p, &no_hint);
}

double WallMesh::distance(const Vec3& p, uint32_t* closest) const {
  const K::Point_3 q = to_cgal(p);
  const Tree& tree = impl_->tree;
  const CgalTriangles& tris = impl_->cgal_tris;
  // The hint seeds the traversal's bound only; the result is the same exact minimum. A
  // triangle's corner is what CGAL's own k-d tree hint would give (its reference point).
  const Tree::Point_and_primitive_id hit =
      *closest < tris.size()
          ? tree.closest_point_and_primitive(
                q, Tree::Point_and_primitive_id(tris[*closest].vertex(0), tris.cbegin() + *closest))
          : tree.closest_point_and_primitive(q);
  *closest = static_cast<uint32_t>(hit.second - tris.cbegin());
  return std::sqrt(CGAL::squared_distance(q, hit.first));
}

Vec3 WallMesh::closest_point(const Vec3& p) const {
  return from_cgal(impl_->tree.closest_point(to_cgal(p)));
}

Vec3 WallMesh::closest_point(const Vec3& p, uint32_t* triangle) const {
  const auto hit = impl_->tree.closest_point_and_primitive(to_cgal(p));
  if (triangle) *triangle = static_cast<uint32_t>(hit.second - impl_->cgal_tris.cbegin());
  return from_cgal(hit.first);
}

}  // namespace pellet
