// STL reading/writing and mesh validation. Formats: the de-facto STL specification (3D Systems,
// "StereoLithography Interface Specification", 1989): binary = 80-byte header, uint32 count,
// count x (12 float32 + uint16); ASCII = solid/facet normal/outer loop/vertex/endloop/endfacet.
#include "geometry/stl.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <unordered_map>

#include "geometry/mesh_topology.hpp"

namespace pellet {
namespace {

std::string vec_str(const Vec3& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.9g, %.9g, %.9g)", v.x, v.y, v.z);
  return buf;
}

// Exact-match welding key: the bit patterns of the three doubles (-0 mapped to +0).
struct VertexKey {
  double c[3];
  bool operator==(const VertexKey& o) const {
    return c[0] == o.c[0] && c[1] == o.c[1] && c[2] == o.c[2];
  }
};
struct VertexKeyHash {
  size_t operator()(const VertexKey& k) const {
    size_t h = 1469598103934665603ull;
    for (double d : k.c) {
      uint64_t bits;
      std::memcpy(&bits, &d, sizeof bits);
      h = (h ^ bits) * 1099511628211ull;
      h ^= h >> 29;
    }
    return h;
  }
};

class Welder {
 public:
  explicit Welder(TriangleMesh& mesh) : mesh_(mesh) {}
  uint32_t add(const Vec3& p) {
    const VertexKey key{{p.x + 0.0, p.y + 0.0, p.z + 0.0}};
    auto [it, inserted] = ids_.emplace(key, static_cast<uint32_t>(mesh_.vertices.size()));
    if (inserted) mesh_.vertices.push_back({key.c[0], key.c[1], key.c[2]});
    return it->second;
  }

 private:
  TriangleMesh& mesh_;
  std::unordered_map<VertexKey, uint32_t, VertexKeyHash> ids_;
};

// Where each triangle came from, for messages: line numbers of ASCII facets.
struct Provenance {
  const std::vector<size_t>* facet_lines = nullptr;
  std::string where(size_t t) const {
    std::string s = "triangle " + std::to_string(t);
    if (facet_lines && t < facet_lines->size())
      s += " (line " + std::to_string((*facet_lines)[t]) + ")";
    return s;
  }
};

MeshReport validate_impl(TriangleMesh& mesh, bool orient_inside, const Provenance& prov) {
  MeshReport report;
  const std::string& src = mesh.source;
  if (mesh.triangles.empty()) throw MeshError(src + ": mesh has no triangles");
  // Zero-area triangles: coincident corners after welding, or |cross| tiny against the edges.
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    const Vec3 &a = mesh.vertices[tri[0]], &b = mesh.vertices[tri[1]], &c = mesh.vertices[tri[2]];
    const double l2 = std::max({norm2(b - a), norm2(c - b), norm2(a - c)});
    const double cr = norm(cross(b - a, c - a));
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[2] == tri[0] || !(cr > 1e-12 * l2)) {
      ++report.zero_area_triangles;
      throw MeshError(src + ": " + prov.where(t) + " has zero area (corners " + vec_str(a) + ", " +
                      vec_str(b) + ", " + vec_str(c) + ")");
    }
  }
  // Duplicates: same three vertex ids in any order or orientation.
  {
    std::vector<std::pair<std::array<uint32_t, 3>, size_t>> keys;
    keys.reserve(mesh.triangles.size());
    for (size_t t = 0; t < mesh.triangles.size(); ++t) {
      auto k = mesh.triangles[t];
      std::sort(k.begin(), k.end());
      keys.emplace_back(k, t);
    }
    std::sort(keys.begin(), keys.end());
    for (size_t i = 1; i < keys.size(); ++i)
      if (keys[i].first == keys[i - 1].first) {
        ++report.duplicate_triangles;
        throw MeshError(src + ": " + prov.where(keys[i].second) + " duplicates " +
                        prov.where(keys[i - 1].second) + " (same three vertices)");
      }
  }
  MeshTopology topo = build_topology(mesh);
  report.open_edges = topo.open_edge_count();
  report.nonmanifold_edges = topo.nonmanifold_edge_count();
  if (report.open_edges)
    report.warnings.push_back(
        src + ": " + std::to_string(report.open_edges) +
        " open edge(s) (used by one triangle only): the wall ends there and particles can leave "
        "through that boundary");
  if (report.nonmanifold_edges)
    report.warnings.push_back(src + ": " + std::to_string(report.nonmanifold_edges) +
                              " non-manifold edge(s) (shared by more than two triangles): "
                              "wall contacts near them are ambiguous");
  // Consistent winding: breadth-first propagation across manifold edges. Two triangles sharing
  // edge (a, b) agree when they run through it in opposite directions.
  const size_t nt = mesh.triangles.size();
  std::vector<int8_t> flip(nt, -1);
  std::vector<uint32_t> stack, members;
  size_t nonorientable = 0;
  auto runs_forward = [&](uint32_t t, uint32_t e) {
    const auto& tri = mesh.triangles[t];
    for (int k = 0; k < 3; ++k)
      if (topo.tri_edges[t][k] == e) return tri[k] == topo.edges[e][0];
    return false;
  };
  for (uint32_t seed = 0; seed < nt; ++seed) {
    if (flip[seed] >= 0) continue;
    flip[seed] = 0;
    stack.assign(1, seed);
    members.clear();
    bool conflict = false;
    while (!stack.empty()) {
      const uint32_t t = stack.back();
      stack.pop_back();
      members.push_back(t);
      for (uint32_t e : topo.tri_edges[t]) {
        if (topo.edge_valence(e) != 2) continue;
        const uint32_t* et = &topo.edge_tris[topo.edge_tri_begin[e]];
        const uint32_t u = et[0] == t ? et[1] : et[0];
        const int8_t want = flip[t] ^ (runs_forward(t, e) == runs_forward(u, e));
        if (flip[u] < 0) {
          flip[u] = want;
          stack.push_back(u);
        } else if (flip[u] != want) {
          conflict = true;
        }
      }
    }
    if (conflict) ++nonorientable;
    // Keep the majority orientation of the component (ties: keep the seed's).
    size_t nflip = 0;
    for (uint32_t t : members) nflip += flip[t];
    if (2 * nflip > members.size())
      for (uint32_t t : members) flip[t] ^= 1;
  }
  for (size_t t = 0; t < nt; ++t)
    if (flip[t] == 1) {
      std::swap(mesh.triangles[t][1], mesh.triangles[t][2]);
      ++report.flipped_triangles;
    }
  if (report.flipped_triangles)
    report.warnings.push_back(src + ": " + std::to_string(report.flipped_triangles) +
                              " triangle(s) had a winding inconsistent with their neighbours "
                              "and were reversed");
  if (nonorientable)
    report.warnings.push_back(src + ": " + std::to_string(nonorientable) +
                              " component(s) are not orientable (Moebius-like): the inside of "
                              "the wall is undefined there");
  if (orient_inside) report.orientation_reversed = orient_towards_inside(mesh);
  return report;
}

// A vertex farther than this from the origin, once scaled (m), is a corrupt number or a wrong
// scale: no pan is 1000 km wide, and products of such coordinates overflow.
constexpr double kMaxCoordinate = 1e6;

// "" when every scaled coordinate is within kMaxCoordinate, else the rest of an error message.
std::string beyond_range(double x, double y, double z, double scale) {
  const double m = std::max({std::fabs(x), std::fabs(y), std::fabs(z)});
  if (m * scale <= kMaxCoordinate) return "";
  char b[200];
  std::snprintf(b, sizeof b,
                " has a coordinate of %g (%g m at pan.mesh_scale %g), beyond %g m: a corrupt "
                "number, or the wrong pan.mesh_scale",
                m, m * scale, scale, kMaxCoordinate);
  return b;
}

// ----- ASCII -----

class AsciiLexer {
 public:
  AsciiLexer(const std::string& text, const std::string& path) : s_(text), path_(path) {}
  // Next whitespace-separated token; empty at end of file.
  std::string next() {
    skip_space();
    const size_t b = i_;
    while (i_ < s_.size() && !std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
    token_line_ = line_;
    return s_.substr(b, i_ - b);
  }
  // To the end of the line: LF, CR LF or a lone CR (old Mac files) end it.
  void skip_line() {
    while (i_ < s_.size() && s_[i_] != '\n' && s_[i_] != '\r') ++i_;
  }
  size_t line() const { return token_line_; }
  [[noreturn]] void fail(const std::string& what) const {
    throw MeshError(path_ + ":" + std::to_string(token_line_) + ": " + what);
  }
  void expect(const char* keyword) {
    const std::string t = next();
    if (!iequal(t, keyword))
      fail(std::string("expected '") + keyword + "', found " +
           (t.empty() ? std::string("end of file (truncated?)") : "'" + t + "'"));
  }
  double number(const char* what) {
    const std::string t = next();
    if (t.empty()) fail(std::string("expected ") + what + ", found end of file (truncated?)");
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(t.c_str(), &end);
    if (end == t.c_str() || *end != '\0')
      fail(std::string("expected ") + what + ", found '" + t + "'");
    return v;
  }
  static bool iequal(const std::string& a, const char* b) {
    const size_t n = std::strlen(b);
    if (a.size() != n) return false;
    for (size_t k = 0; k < n; ++k)
      if (std::tolower(static_cast<unsigned char>(a[k])) != b[k]) return false;
    return true;
  }

 private:
  void skip_space() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) {
      const bool lone_cr = s_[i_] == '\r' && (i_ + 1 == s_.size() || s_[i_ + 1] != '\n');
      if (s_[i_] == '\n' || lone_cr) ++line_;
      ++i_;
    }
  }
  const std::string& s_;
  const std::string& path_;
  size_t i_ = 0, line_ = 1, token_line_ = 1;
};

void parse_ascii(const std::string& text, const std::string& path, double scale,
                 std::vector<std::array<Vec3, 3>>& soup, std::vector<size_t>& lines) {
  AsciiLexer lex(text, path);
  lex.expect("solid");
  lex.skip_line();  // solid name
  for (;;) {
    const std::string t = lex.next();
    if (t.empty()) lex.fail("unexpected end of file, missing 'endsolid' (truncated?)");
    if (AsciiLexer::iequal(t, "endsolid")) {
      lex.skip_line();
      const std::string more = lex.next();
      if (more.empty()) break;
      if (!AsciiLexer::iequal(more, "solid"))
        lex.fail("expected 'solid' or end of file after 'endsolid', found '" + more + "'");
      lex.skip_line();
      continue;
    }
    if (!AsciiLexer::iequal(t, "facet"))
      lex.fail("expected 'facet' or 'endsolid', found '" + t + "'");
    const size_t facet_line = lex.line();
    const size_t tri = soup.size();
    lex.expect("normal");
    for (int k = 0; k < 3; ++k) lex.number("a facet normal component");
    lex.expect("outer");
    lex.expect("loop");
    std::array<Vec3, 3> corners;
    for (int v = 0; v < 3; ++v) {
      lex.expect("vertex");
      double c[3];
      for (int k = 0; k < 3; ++k) c[k] = lex.number("a vertex coordinate");
      if (!std::isfinite(c[0]) || !std::isfinite(c[1]) || !std::isfinite(c[2]))
        lex.fail("triangle " + std::to_string(tri) + ": vertex " + std::to_string(v) +
                 " has a non-finite (NaN/Inf) coordinate");
      const std::string far = beyond_range(c[0], c[1], c[2], scale);
      if (!far.empty())
        lex.fail("triangle " + std::to_string(tri) + ": vertex " + std::to_string(v) + far);
      corners[v] = Vec3{c[0], c[1], c[2]} * scale;
    }
    lex.expect("endloop");
    lex.expect("endfacet");
    soup.push_back(corners);
    lines.push_back(facet_line);
  }
}

// ----- binary -----

uint32_t read_u32(const char* p) {
  uint32_t v;  // STL is little-endian, as is every platform this project targets.
  std::memcpy(&v, p, 4);
  return v;
}
float read_f32(const char* p) {
  float v;
  std::memcpy(&v, p, 4);
  return v;
}

void parse_binary(const std::string& data, const std::string& path, double scale,
                  std::vector<std::array<Vec3, 3>>& soup) {
  const uint32_t n = read_u32(data.data() + 80);
  soup.reserve(n);
  for (uint32_t t = 0; t < n; ++t) {
    const char* rec = data.data() + 84 + 50 * static_cast<size_t>(t);
    std::array<Vec3, 3> corners;
    for (int v = 0; v < 3; ++v) {
      const double x = read_f32(rec + 12 + 12 * v), y = read_f32(rec + 16 + 12 * v),
                   z = read_f32(rec + 20 + 12 * v);
      if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
        throw MeshError(path + ": triangle " + std::to_string(t) + ": vertex " + std::to_string(v) +
                        " has a non-finite (NaN/Inf) coordinate");
      const std::string far = beyond_range(x, y, z, scale);
      if (!far.empty())
        throw MeshError(path + ": triangle " + std::to_string(t) + ": vertex " + std::to_string(v) +
                        far);
      corners[v] = Vec3{x, y, z} * scale;
    }
    soup.push_back(corners);
  }
}

bool starts_with_solid(const std::string& d) {
  size_t i = 0;
  while (i < d.size() && std::isspace(static_cast<unsigned char>(d[i]))) ++i;
  if (d.size() - i < 5) return false;
  for (int k = 0; k < 5; ++k)
    if (std::tolower(static_cast<unsigned char>(d[i + k])) != "solid"[k]) return false;
  return d.size() == i + 5 || std::isspace(static_cast<unsigned char>(d[i + 5]));
}

bool looks_like_text(const std::string& d) {
  for (unsigned char c : d)
    if (!(c == '\n' || c == '\r' || c == '\t' || (c >= 32 && c < 127))) return false;
  return d.find("facet") != std::string::npos || d.find("FACET") != std::string::npos ||
         d.find("endsolid") != std::string::npos;
}

void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) throw MeshError("cannot open '" + path + "' for writing: " + std::strerror(errno));
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!f) throw MeshError("error writing '" + path + "'");
}

}  // namespace

TriangleMesh weld_triangles(const std::vector<std::array<Vec3, 3>>& soup, std::string source) {
  TriangleMesh mesh;
  mesh.source = std::move(source);
  mesh.triangles.reserve(soup.size());
  Welder welder(mesh);
  for (const auto& tri : soup)
    mesh.triangles.push_back({welder.add(tri[0]), welder.add(tri[1]), welder.add(tri[2])});
  return mesh;
}

MeshReport validate_and_orient(TriangleMesh& mesh, bool orient_inside) {
  return validate_impl(mesh, orient_inside, Provenance{});
}

TriangleMesh read_stl(const std::string& path, double scale, MeshReport* report,
                      bool orient_inside) {
  if (!(std::isfinite(scale) && scale > 0))
    throw MeshError(path + ": scale must be finite and > 0, got " + std::to_string(scale));
  std::ifstream f(path, std::ios::binary);
  if (!f) throw MeshError("cannot open STL file '" + path + "': " + std::strerror(errno));
  std::string data((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (f.bad()) throw MeshError("error reading STL file '" + path + "'");
  std::vector<std::string> read_warnings;
  // A UTF-8 byte-order mark before an ASCII "solid" (some Windows editors write one).
  if (data.rfind("\xEF\xBB\xBF", 0) == 0 && starts_with_solid(data.substr(3, 64))) {
    data.erase(0, 3);
    read_warnings.push_back(path + ": UTF-8 byte-order mark before 'solid' skipped");
  }

  std::vector<std::array<Vec3, 3>> soup;
  std::vector<size_t> lines;
  const bool solid = starts_with_solid(data);
  const bool text = solid && looks_like_text(data);
  const uint64_t announced = data.size() >= 84 ? read_u32(data.data() + 80) : 0;
  const uint64_t expected = 84 + 50 * announced;
  if (data.size() >= 84 && expected == data.size() && !text) {
    parse_binary(data, path, scale, soup);
  } else if (text || (solid && data.size() < 84)) {
    parse_ascii(data, path, scale, soup, lines);
  } else if (data.size() < 84) {
    throw MeshError(path + ": not an STL file: " + std::to_string(data.size()) +
                    " bytes, too short for a binary STL (84-byte minimum) and no ASCII 'solid'");
  } else if (data.size() < expected) {
    throw MeshError(path + ": truncated binary STL: header announces " + std::to_string(announced) +
                    " triangles (84 + 50 n = " + std::to_string(expected) +
                    " bytes) but the file has " + std::to_string(data.size()) +
                    " bytes (ends in triangle " + std::to_string((data.size() - 84) / 50) + ")");
  } else {
    read_warnings.push_back(path + ": " + std::to_string(data.size() - expected) +
                            " trailing bytes after the " + std::to_string(announced) +
                            " announced triangles ignored");
    parse_binary(data, path, scale, soup);
  }
  TriangleMesh mesh = weld_triangles(soup, path);
  MeshReport r = validate_impl(mesh, orient_inside, Provenance{lines.empty() ? nullptr : &lines});
  r.warnings.insert(r.warnings.begin(), read_warnings.begin(), read_warnings.end());
  if (report) *report = std::move(r);
  return mesh;
}

void write_stl_binary(const TriangleMesh& mesh, const std::string& path) {
  std::string out(84 + 50 * mesh.triangles.size(), '\0');
  std::string header = "pellet binary STL (m): " + mesh.source;
  std::memcpy(&out[0], header.data(), std::min<size_t>(80, header.size()));
  const uint32_t n = static_cast<uint32_t>(mesh.triangles.size());
  std::memcpy(&out[80], &n, 4);
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    float rec[12];
    const Vec3 nrm = triangle_normal(mesh, t);
    rec[0] = float(nrm.x), rec[1] = float(nrm.y), rec[2] = float(nrm.z);
    for (int v = 0; v < 3; ++v) {
      const Vec3& p = mesh.vertices[mesh.triangles[t][v]];
      rec[3 + 3 * v] = float(p.x), rec[4 + 3 * v] = float(p.y), rec[5 + 3 * v] = float(p.z);
    }
    std::memcpy(&out[84 + 50 * t], rec, sizeof rec);  // + 2 zero attribute bytes
  }
  write_file(path, out);
}

void write_stl_ascii(const TriangleMesh& mesh, const std::string& path) {
  std::string name = mesh.source;
  std::replace_if(
      name.begin(), name.end(), [](char c) { return std::isspace((unsigned char)c); }, '_');
  std::ostringstream os;
  char buf[160];
  os << "solid " << name << "\n";
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Vec3 nrm = triangle_normal(mesh, t);
    std::snprintf(buf, sizeof buf, "  facet normal %.9g %.9g %.9g\n    outer loop\n", nrm.x, nrm.y,
                  nrm.z);
    os << buf;
    for (int v = 0; v < 3; ++v) {
      const Vec3& p = mesh.vertices[mesh.triangles[t][v]];
      std::snprintf(buf, sizeof buf, "      vertex %.17g %.17g %.17g\n", p.x, p.y, p.z);
      os << buf;
    }
    os << "    endloop\n  endfacet\n";
  }
  os << "endsolid " << name << "\n";
  write_file(path, os.str());
}

bool orient_towards_inside(TriangleMesh& mesh) {
  if (mesh.triangles.empty()) return false;
  const MeshTopology topo = build_topology(mesh);
  uint32_t ncomp = 0;
  const std::vector<uint32_t> comp = manifold_components(mesh, topo, &ncomp);
  std::vector<bool> closed(ncomp, true);
  for (size_t t = 0; t < comp.size(); ++t)
    for (uint32_t e : topo.tri_edges[t])
      if (topo.edge_valence(e) != 2) closed[comp[t]] = false;
  const Aabb box = bounding_box(mesh);
  const Vec3 c = box.centre();
  const double scale = std::max({box.size().x, box.size().y, box.size().z, 1e-300});
  std::vector<double> volume(ncomp, 0), facing(ncomp, 0), area(ncomp, 0);
  for (size_t t = 0; t < comp.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    // Relative to c so the closed-mesh volume does not lose digits far from the origin.
    const Vec3 a = mesh.vertices[tri[0]] - c, b = mesh.vertices[tri[1]] - c,
               d = mesh.vertices[tri[2]] - c;
    const Vec3 n2 = cross(b - a, d - a);  // 2 * area * unit normal
    volume[comp[t]] += dot(a, cross(b, d)) / 6;
    facing[comp[t]] += dot(n2, -(a + b + d) / 3) / 2;  // area * n . (c - centroid)
    area[comp[t]] += norm(n2) / 2;
  }
  std::vector<bool> reverse(ncomp, false);
  bool any = false;
  for (uint32_t k = 0; k < ncomp; ++k) {
    if (closed[k])
      reverse[k] = volume[k] > 0;
    else
      reverse[k] = facing[k] < -1e-12 * area[k] * scale;
    any = any || reverse[k];
  }
  for (size_t t = 0; t < comp.size(); ++t)
    if (reverse[comp[t]]) std::swap(mesh.triangles[t][1], mesh.triangles[t][2]);
  return any;
}

Vec3 triangle_normal(const TriangleMesh& mesh, size_t t) {
  const auto& tri = mesh.triangles[t];
  const Vec3& a = mesh.vertices[tri[0]];
  return normalized(cross(mesh.vertices[tri[1]] - a, mesh.vertices[tri[2]] - a));
}

double triangle_area(const TriangleMesh& mesh, size_t t) {
  const auto& tri = mesh.triangles[t];
  const Vec3& a = mesh.vertices[tri[0]];
  return 0.5 * norm(cross(mesh.vertices[tri[1]] - a, mesh.vertices[tri[2]] - a));
}

double surface_area(const TriangleMesh& mesh) {
  double s = 0;
  for (size_t t = 0; t < mesh.triangles.size(); ++t) s += triangle_area(mesh, t);
  return s;
}

double signed_volume(const TriangleMesh& mesh) {
  double v = 0;
  for (const auto& tri : mesh.triangles)
    v += dot(mesh.vertices[tri[0]], cross(mesh.vertices[tri[1]], mesh.vertices[tri[2]])) / 6;
  return v;
}

Aabb bounding_box(const TriangleMesh& mesh) {
  Aabb b;
  if (mesh.vertices.empty()) return b;
  b.lo = b.hi = mesh.vertices[0];
  for (const Vec3& p : mesh.vertices) {
    b.lo = {std::min(b.lo.x, p.x), std::min(b.lo.y, p.y), std::min(b.lo.z, p.z)};
    b.hi = {std::max(b.hi.x, p.x), std::max(b.hi.y, p.y), std::max(b.hi.z, p.z)};
  }
  return b;
}

std::vector<EdgeLoop> open_edge_loops(const TriangleMesh& mesh) {
  const MeshTopology topo = build_topology(mesh);
  // Directed open edges (in the triangle's order), grouped by start vertex.
  std::multimap<uint32_t, std::pair<uint32_t, size_t>> out;  // start -> (end, edge slot)
  size_t nopen = 0;
  for (size_t t = 0; t < mesh.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k)
      if (topo.edge_valence(topo.tri_edges[t][k]) == 1)
        out.emplace(mesh.triangles[t][k], std::make_pair(mesh.triangles[t][(k + 1) % 3], nopen++));
  std::vector<bool> used(nopen, false);
  std::vector<EdgeLoop> loops;
  for (auto seed = out.begin(); seed != out.end(); ++seed) {
    if (used[seed->second.second]) continue;
    std::vector<uint32_t> verts;
    auto it = seed;
    for (;;) {
      used[it->second.second] = true;
      verts.push_back(it->first);
      const uint32_t next = it->second.first;
      auto range = out.equal_range(next);
      it = out.end();
      for (auto j = range.first; j != range.second; ++j)
        if (!used[j->second.second]) {
          it = j;
          break;
        }
      if (it == out.end()) break;  // back at the start (or a broken chain)
    }
    EdgeLoop loop;
    loop.vertex_count = verts.size();
    for (uint32_t v : verts) loop.centre += mesh.vertices[v] / double(verts.size());
    double rmin = 1e300, rmax = 0;
    Vec3 newell{0, 0, 0};
    for (size_t i = 0; i < verts.size(); ++i) {
      const Vec3 p = mesh.vertices[verts[i]] - loop.centre;
      const Vec3 q = mesh.vertices[verts[(i + 1) % verts.size()]] - loop.centre;
      newell += cross(p, q);
      const double r = norm(p);
      loop.radius += r / double(verts.size());
      rmin = std::min(rmin, r), rmax = std::max(rmax, r);
    }
    loop.radius_spread = rmax - rmin;
    // Tolerances are relative 1e-6: shipped meshes store float32 coordinates.
    double off = 0;
    if (norm(newell) > 0) {
      const Vec3 n = normalized(newell);
      for (uint32_t v : verts)
        off = std::max(off, std::abs(dot(mesh.vertices[v] - loop.centre, n)));
    }
    loop.planar = norm(newell) > 0 && off <= 1e-6 * std::max(loop.radius, 1e-300);
    loop.circular = loop.planar && verts.size() >= 6 && loop.radius_spread <= 1e-6 * loop.radius;
    loops.push_back(loop);
  }
  std::sort(loops.begin(), loops.end(), [](const EdgeLoop& a, const EdgeLoop& b) {
    if (a.vertex_count != b.vertex_count) return a.vertex_count > b.vertex_count;
    return a.centre.z < b.centre.z;
  });
  return loops;
}

}  // namespace pellet
