#include "geometry/mesh_tool.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>

#include "geometry/mesh_frame.hpp"
#include "geometry/mesh_generators.hpp"
#include "geometry/stl.hpp"

namespace pellet {

const char* const kPelletMeshUsage =
    "usage:\n"
    "  pellet-mesh pan --diameter D --rim-height H --segments N --rings K [--rim-rows M]\n"
    "                  --out FILE [--ascii]\n"
    "  pellet-mesh flared-pan --diameter D --rim-height H --lip-height L --lip-angle DEG\n"
    "                  --segments N --rings K [--rim-rows M] [--lip-rows M] --out FILE [--ascii]\n"
    "  pellet-mesh plate --size S --divisions N --out FILE [--ascii]\n"
    "  pellet-mesh box --lx X --ly Y --lz Z --divisions N --out FILE [--ascii]\n"
    "  pellet-mesh info FILE [--scale S]\n"
    "Lengths in metres (info --scale 0.001 reads a mm file). Normals point to the particle side.\n";

namespace {

struct UsageError : std::runtime_error {
  using runtime_error::runtime_error;
};

class Options {
 public:
  Options(const std::vector<std::string>& args, size_t first, const std::set<std::string>& valued,
          const std::set<std::string>& flags) {
    for (size_t i = first; i < args.size(); ++i) {
      const std::string& a = args[i];
      if (a.rfind("--", 0) != 0) {
        positional_.push_back(a);
      } else if (flags.count(a)) {
        values_[a] = "1";
      } else if (valued.count(a)) {
        if (i + 1 >= args.size()) throw UsageError("option " + a + " needs a value");
        values_[a] = args[++i];
      } else {
        throw UsageError("unknown option " + a);
      }
    }
  }
  double number(const std::string& key) const {
    const std::string& s = required(key);
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (end == s.c_str() || *end || !std::isfinite(v))
      throw UsageError("option " + key + ": '" + s + "' is not a number");
    return v;
  }
  int integer(const std::string& key, int fallback, bool has_fallback = true) const {
    if (!values_.count(key)) {
      if (has_fallback) return fallback;
      required(key);
    }
    const std::string& s = values_.at(key);
    char* end = nullptr;
    const long v = std::strtol(s.c_str(), &end, 10);
    if (end == s.c_str() || *end || v < -1000000000L || v > 1000000000L)
      throw UsageError("option " + key + ": '" + s + "' is not an integer");
    return static_cast<int>(v);
  }
  int integer(const std::string& key) const { return integer(key, 0, false); }
  const std::string& required(const std::string& key) const {
    auto it = values_.find(key);
    if (it == values_.end()) throw UsageError("missing option " + key);
    return it->second;
  }
  bool flag(const std::string& key) const { return values_.count(key) != 0; }
  bool has(const std::string& key) const { return values_.count(key) != 0; }
  const std::vector<std::string>& positional() const { return positional_; }

 private:
  std::map<std::string, std::string> values_;
  std::vector<std::string> positional_;
};

// An axis as the scene key takes it: a name when it is one, else a vector.
std::string axis_text(const Vec3& a) {
  const char* names[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k)
    if (std::fabs(std::fabs(a[k]) - 1) < 1e-9) return std::string(a[k] < 0 ? "-" : "") + names[k];
  char b[96];
  std::snprintf(b, sizeof b, "%.6g,%.6g,%.6g", a.x, a.y, a.z);
  return b;
}

// The scene keys that put this mesh in a scene: a scale from its size, its axis (an open mesh:
// from its surface's centroid towards its mouth; a closed one: the odd one out of its box's
// extents, else z) and the origin pan.mesh_origin = auto finds, in the file's units.
void print_scene_keys(const TriangleMesh& mesh, const std::vector<EdgeLoop>& loops, double scale,
                      std::ostream& out) {
  const Aabb b = bounding_box(mesh);
  const Vec3 e = b.hi - b.lo;
  const double size = std::max({e.x, e.y, e.z}) / scale;  // file units
  const double guess = size > 2e4 ? 1e-6 : size > 20 ? 1e-3 : 1;
  Vec3 axis{0, 0, 1};
  std::string why = "no odd extent: z assumed";
  const Vec3 centroid = surface_centroid(mesh);
  if (loops.size() == 1) {
    const Vec3 d = loops[0].centre - centroid;
    if (norm(d) > 0) axis = d / norm(d), why = "from the surface's centroid towards the mouth";
    for (int k = 0; k < 3; ++k) {  // snap to a coordinate axis
      Vec3 u{0, 0, 0};
      (k == 0 ? u.x : k == 1 ? u.y : u.z) = axis[k] < 0 ? -1 : 1;
      if (dot(axis, u) > 1 - 1e-6) axis = u;
    }
  } else if (loops.empty()) {
    const double tol = 1e-6 * norm(e);
    const bool xy = std::fabs(e.x - e.y) < tol, yz = std::fabs(e.y - e.z) < tol,
               zx = std::fabs(e.z - e.x) < tol;
    if (xy && !yz) axis = {0, 0, 1}, why = "its box's odd extent";
    if (yz && !xy) axis = {1, 0, 0}, why = "its box's odd extent";
    if (zx && !xy) axis = {0, 1, 0}, why = "its box's odd extent";
  } else {
    why = "several open loops: z assumed";
  }
  Vec3 origin = auto_mesh_origin(mesh, axis) / scale;
  if (norm(origin) * scale <= 1e-9 * norm(e)) origin = {0, 0, 0};  // round-off of a centred mesh
  char buf[200];
  out << "closed: " << (loops.empty() ? "yes" : "no (open edge loops above)") << "\n";
  out << "scene keys (check them):\n";
  std::snprintf(buf, sizeof buf,
                "  pan.mesh_scale = %g   (largest extent %g in the file's units)\n", guess, size);
  out << buf;
  out << "  pan.mesh_axis = " << axis_text(axis) << "   (" << why << ")\n";
  std::snprintf(buf, sizeof buf,
                "  pan.mesh_origin = %.6g,%.6g,%.6g   (in the file's units; auto finds the same)\n",
                origin.x, origin.y, origin.z);
  out << buf;
}

void print_info(const TriangleMesh& mesh, const MeshReport& report, double scale,
                std::ostream& out) {
  const Aabb b = bounding_box(mesh);
  char buf[256];
  out << "source: " << mesh.source << "\n";
  out << "vertices: " << mesh.vertices.size() << "\ntriangles: " << mesh.triangles.size() << "\n";
  std::snprintf(buf, sizeof buf, "area: %.9g m^2\nbbox: [%.9g, %.9g, %.9g] - [%.9g, %.9g, %.9g]\n",
                surface_area(mesh), b.lo.x, b.lo.y, b.lo.z, b.hi.x, b.hi.y, b.hi.z);
  out << buf;
  const auto loops = open_edge_loops(mesh);
  out << "open edge loops: " << loops.size() << "\n";
  for (const auto& l : loops) {
    std::snprintf(buf, sizeof buf,
                  "  %zu vertices, centre (%.6g, %.6g, %.6g), radius %.9g, spread %.3g%s\n",
                  l.vertex_count, l.centre.x, l.centre.y, l.centre.z, l.radius, l.radius_spread,
                  l.circular ? ", circular" : "");
    out << buf;
  }
  out << "flipped triangles: " << report.flipped_triangles
      << "\norientation reversed: " << (report.orientation_reversed ? "yes" : "no") << "\n";
  for (const auto& w : report.warnings) out << "warning: " << w << "\n";
  print_scene_keys(mesh, loops, scale, out);
}

}  // namespace

int pellet_mesh_main(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  try {
    if (args.empty()) throw UsageError("no command given");
    const std::string& cmd = args[0];
    if (cmd == "--help" || cmd == "-h" || cmd == "help") {
      out << kPelletMeshUsage;
      return 0;
    }
    TriangleMesh mesh;
    const std::set<std::string> out_flags{"--ascii"};
    if (cmd == "info") {
      Options o(args, 1, {"--scale"}, {});
      if (o.positional().size() != 1) throw UsageError("info needs exactly one FILE");
      const double scale = o.has("--scale") ? o.number("--scale") : 1.0;
      MeshReport report;
      mesh = read_stl(o.positional()[0], scale, &report);
      print_info(mesh, report, scale, out);
      return 0;
    }
    std::unique_ptr<Options> o;
    if (cmd == "pan") {
      o.reset(new Options(
          args, 1, {"--diameter", "--rim-height", "--segments", "--rings", "--rim-rows", "--out"},
          out_flags));
      // Read the options in order (not as call arguments) so the first problem is reported.
      const double d = o->number("--diameter"), h = o->number("--rim-height");
      const int n = o->integer("--segments"), k = o->integer("--rings");
      mesh = make_pan(d, h, n, k, o->integer("--rim-rows", 0));
    } else if (cmd == "flared-pan") {
      o.reset(new Options(args, 1,
                          {"--diameter", "--rim-height", "--lip-height", "--lip-angle",
                           "--segments", "--rings", "--rim-rows", "--lip-rows", "--out"},
                          out_flags));
      const double d = o->number("--diameter"), h = o->number("--rim-height");
      const double lh = o->number("--lip-height"), la = o->number("--lip-angle");
      const int n = o->integer("--segments"), k = o->integer("--rings");
      mesh = make_flared_pan(d, h, lh, la, n, k, o->integer("--rim-rows", 0),
                             o->integer("--lip-rows", 0));
    } else if (cmd == "plate") {
      o.reset(new Options(args, 1, {"--size", "--divisions", "--out"}, out_flags));
      const double size = o->number("--size");
      mesh = make_plate(size, o->integer("--divisions"));
    } else if (cmd == "box") {
      o.reset(new Options(args, 1, {"--lx", "--ly", "--lz", "--divisions", "--out"}, out_flags));
      const double lx = o->number("--lx"), ly = o->number("--ly"), lz = o->number("--lz");
      mesh = make_box(lx, ly, lz, o->integer("--divisions"));
    } else {
      throw UsageError("unknown command '" + cmd + "'");
    }
    const Options* used = o.get();
    if (!used->positional().empty())
      throw UsageError("unexpected argument '" + used->positional()[0] + "'");
    const std::string& path = used->required("--out");
    if (used->flag("--ascii"))
      write_stl_ascii(mesh, path);
    else
      write_stl_binary(mesh, path);
    out << "wrote " << path << ": " << mesh.triangles.size() << " triangles (" << mesh.source
        << ")\n";
    return 0;
  } catch (const UsageError& e) {
    err << "pellet-mesh: " << e.what() << "\n" << kPelletMeshUsage;
    return 2;
  } catch (const std::exception& e) {
    err << "pellet-mesh: error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace pellet
