#include "geometry/mesh_tool.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>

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

void print_info(const TriangleMesh& mesh, const MeshReport& report, std::ostream& out) {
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
      print_info(mesh, report, out);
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
