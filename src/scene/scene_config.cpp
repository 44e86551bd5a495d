#include "scene/scene_config.hpp"

#include <boost/program_options.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <map>
#include <sstream>

#include "geometry/mesh_frame.hpp"
#include "liquid/bridge.hpp"
#include "scene/scene_text.hpp"

namespace pellet {
namespace po = boost::program_options;
namespace {

// One scene key: how to show it, how to parse it into the Scene, how to print it back.
struct Key {
  std::string name, unit, help;
  std::function<void(Scene&, const std::string&)> set;
  std::function<std::string(const Scene&)> get;
};

std::string fmt(double v) {
  std::ostringstream o;
  o << std::setprecision(12) << v;
  return o.str();
}

// The key is named by the caller (apply), which wraps the message.
// Every number of a scene is finite: inf or nan would only turn up later as a hang, 0 steps or
// a NaN state.
double parse_double(const std::string& /*key*/, const std::string& text) {
  double v = 0;
  try {
    size_t used = 0;
    v = std::stod(text, &used);
    if (used != text.size()) throw std::invalid_argument("trailing");
  } catch (const std::exception&) {
    throw SceneError("'" + text + "' is not a number");
  }
  if (!std::isfinite(v)) throw SceneError("'" + text + "' is not a finite number");
  return v;
}
int64_t parse_int(const std::string& key, const std::string& text) {
  const double v = parse_double(key, text);
  if (v != std::floor(v) || std::fabs(v) > 9e15)
    throw SceneError("'" + text + "' is not an integer");
  return static_cast<int64_t>(v);
}
bool parse_bool(const std::string& text) {
  if (text == "true" || text == "1" || text == "yes" || text == "on") return true;
  if (text == "false" || text == "0" || text == "no" || text == "off") return false;
  throw SceneError("'" + text + "' is not true/false");
}
std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    item.erase(0, item.find_first_not_of(" \t"));
    item.erase(item.find_last_not_of(" \t") + 1);
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

Key dbl(std::string name, std::string unit, std::string help, std::function<double&(Scene&)> ref) {
  Key k{name, unit, help, nullptr, nullptr};
  k.set = [ref, name](Scene& s, const std::string& v) { ref(s) = parse_double(name, v); };
  k.get = [ref](const Scene& s) { return fmt(ref(const_cast<Scene&>(s))); };
  return k;
}
Key integer(std::string name, std::string unit, std::string help,
            std::function<int64_t(const Scene&)> get, std::function<void(Scene&, int64_t)> put) {
  Key k{name, unit, help, nullptr, nullptr};
  k.set = [put, name](Scene& s, const std::string& v) { put(s, parse_int(name, v)); };
  k.get = [get](const Scene& s) { return std::to_string(get(s)); };
  return k;
}
Key boolean(std::string name, std::string help, std::function<bool&(Scene&)> ref) {
  Key k{name, "", help, nullptr, nullptr};
  k.set = [ref](Scene& s, const std::string& v) { ref(s) = parse_bool(v); };
  k.get = [ref](const Scene& s) {
    return ref(const_cast<Scene&>(s)) ? std::string("true") : "false";
  };
  return k;
}
Key text(std::string name, std::string help, std::function<std::string&(Scene&)> ref) {
  Key k{name, "", help, nullptr, nullptr};
  k.set = [ref](Scene& s, const std::string& v) { ref(s) = v; };
  k.get = [ref](const Scene& s) { return ref(const_cast<Scene&>(s)); };
  return k;
}

const std::vector<Key>& keys() {
  static const std::vector<Key> all = [] {
    std::vector<Key> k;
    // [pan]
    k.push_back(text(
        "pan.mesh",
        "pan STL file (ASCII or binary; relative to the scene file); empty = generate a flat pan",
        [](Scene& s) -> std::string& { return s.pan.mesh; }));
    k.push_back(dbl("pan.mesh_scale", "-",
                    "factor applied to STL coordinates (0.001 for a file in mm)",
                    [](Scene& s) -> double& { return s.pan.mesh_scale; }));
    k.push_back(text("pan.mesh_axis",
                     "the mesh's own rotation axis: x, y, z, -x, -y, -z or a vector a,b,c (from "
                     "the bottom towards the mouth); the pan spins about it",
                     [](Scene& s) -> std::string& { return s.pan.mesh_axis; }));
    k.push_back(text("pan.mesh_origin",
                     "the point on that axis at the container's bottom, x,y,z in the file's units, "
                     "or auto: the surface's area centroid moved along the axis to the lowest "
                     "vertex (pellet-mesh info prints it)",
                     [](Scene& s) -> std::string& { return s.pan.mesh_origin; }));
    k.push_back(dbl("pan.diameter", "m", "inner diameter of the generated pan",
                    [](Scene& s) -> double& { return s.pan.diameter; }));
    k.push_back(dbl("pan.rim_height", "m", "rim height of the generated pan",
                    [](Scene& s) -> double& { return s.pan.rim_height; }));
    k.push_back(integer(
        "pan.segments", "-", "segments around the generated pan",
        [](const Scene& s) { return int64_t(s.pan.segments); },
        [](Scene& s, int64_t v) { s.pan.segments = int(v); }));
    k.push_back(dbl("pan.gradient_angle", "deg", "tilt of the pan bottom from the horizontal",
                    [](Scene& s) -> double& { return s.pan.tilt_deg; }));
    k.push_back(dbl("pan.rpm", "rev/min", "spin about the pan axis",
                    [](Scene& s) -> double& { return s.pan.rpm; }));
    k.push_back(dbl("pan.kn", "N/m", "wall normal spring (-1 = contact.kn)",
                    [](Scene& s) -> double& { return s.pan.kn; }));
    k.push_back(dbl("pan.restitution", "-", "wall restitution (-1 = contact.restitution)",
                    [](Scene& s) -> double& { return s.pan.restitution; }));
    k.push_back(dbl("pan.friction", "-", "wall friction coefficient (-1 = contact.friction)",
                    [](Scene& s) -> double& { return s.pan.friction; }));
    k.push_back(dbl("pan.rolling_friction", "-",
                    "wall rolling friction coefficient mu_r (-1 = contact.rolling_friction)",
                    [](Scene& s) -> double& { return s.pan.rolling_friction; }));
    k.push_back(dbl("pan.contact_angle", "deg", "liquid contact angle on the pan",
                    [](Scene& s) -> double& { return s.pan.contact_angle_deg; }));
    // [particles]
    Key dia{"particles.diameters", "m", "diameter of each size class, comma separated", nullptr,
            nullptr};
    dia.set = [](Scene& s, const std::string& v) {
      s.particles.diameters.clear();
      for (const auto& item : split_list(v))
        s.particles.diameters.push_back(parse_double("particles.diameters", item));
    };
    dia.get = [](const Scene& s) {
      std::string out;
      for (double d : s.particles.diameters) out += (out.empty() ? "" : ",") + fmt(d);
      return out;
    };
    k.push_back(dia);
    Key cnt{"particles.counts", "-", "number of particles of each size class, comma separated",
            nullptr, nullptr};
    cnt.set = [](Scene& s, const std::string& v) {
      s.particles.counts.clear();
      for (const auto& item : split_list(v))
        s.particles.counts.push_back(parse_int("particles.counts", item));
    };
    cnt.get = [](const Scene& s) {
      std::string out;
      for (int64_t c : s.particles.counts) out += (out.empty() ? "" : ",") + std::to_string(c);
      return out;
    };
    k.push_back(cnt);
    k.push_back(dbl("particles.density", "kg/m^3", "solid density",
                    [](Scene& s) -> double& { return s.particles.density; }));
    k.push_back(integer(
        "particles.seed", "-", "seed of the random placement",
        [](const Scene& s) { return int64_t(s.particles.seed); },
        [](Scene& s, int64_t v) { s.particles.seed = uint64_t(v); }));
    k.push_back(dbl("particles.fill_height", "m",
                    "height above the pan bottom of the fill region (0 = auto)",
                    [](Scene& s) -> double& { return s.particles.fill_height; }));
    k.push_back(dbl("particles.settle_time", "s",
                    "settling in the resting pan before the timed run (the run reports at the "
                    "spin start whether the charge came to rest)",
                    [](Scene& s) -> double& { return s.particles.settle_time; }));
    k.push_back(dbl("particles.perturbation", "m",
                    "move every placed particle by a random offset of up to this in each "
                    "coordinate (e.g. 1e-12: a twin run that measures the chaos floor); 0 = none",
                    [](Scene& s) -> double& { return s.particles.perturbation; }));
    k.push_back(text("particles.bed",
                     "start from the particles of another run instead of filling: its "
                     "checkpoint.bin or its output folder (relative to the scene file or the "
                     "working folder). They keep their ids and their place and motion relative to "
                     "the pan (this scene's gradient angle, speed and water apply), without their "
                     "contact history; the size classes and counts must match. Set "
                     "particles.settle_time = 0 to spin from the start. Empty = fill",
                     [](Scene& s) -> std::string& { return s.particles.bed; }));
    // [contact]
    k.push_back(dbl("contact.kn", "N/m", "normal spring constant",
                    [](Scene& s) -> double& { return s.contact.kn; }));
    k.push_back(dbl("contact.kt", "N/m", "tangential spring constant (-1 = 2/7 kn)",
                    [](Scene& s) -> double& { return s.contact.kt; }));
    k.push_back(dbl("contact.restitution", "-", "coefficient of restitution, in (0, 1]",
                    [](Scene& s) -> double& { return s.contact.restitution; }));
    k.push_back(dbl("contact.friction", "-", "Coulomb friction coefficient",
                    [](Scene& s) -> double& { return s.contact.friction; }));
    k.push_back(dbl("contact.rolling_friction", "-",
                    "rolling friction coefficient mu_r of the EPSD rolling resistance: a rolling "
                    "spring whose torque is capped at mu_r R* F_n, so a sphere rolling on a flat "
                    "decelerates at 5/7 mu_r g and rests on a slope of tan a < mu_r (0 = none, as "
                    "in the paper)",
                    [](Scene& s) -> double& { return s.contact.rolling_friction; }));
    k.push_back(dbl("contact.rolling_damping", "-",
                    "the rolling dashpot as a fraction of critical damping, eta_r in [0, 1] (off "
                    "while the rolling torque is at its cap)",
                    [](Scene& s) -> double& { return s.contact.rolling_damping; }));
    k.push_back(boolean("contact.clamp_attractive",
                        "clamp the normal force at zero (no dashpot suction)",
                        [](Scene& s) -> bool& { return s.contact.clamp_attractive; }));
    k.push_back(text("contact.damping",
                     "model | exact_clamped: normal damping from contact.restitution by model.md's "
                     "formula (exact for the unclamped law; with the clamp, e = 0.1 gives 0.253), "
                     "or chosen so that the clamped law gives exactly e (needs "
                     "contact.clamp_attractive = true; t_c is then the clamped contact's duration, "
                     "shorter, so dt = auto is smaller)",
                     [](Scene& s) -> std::string& { return s.contact.damping; }));
    k.push_back(
        boolean("contact.discrete_damping",
                "re-derive the normal damping for the time-stepping scheme at the run's dt, "
                "so that a head-on collision gives the law's restitution (mean over where "
                "in a step it begins); false: the law's damping as it is (at t_c / 10 the "
                "restitution then comes out 10 % low)",
                [](Scene& s) -> bool& { return s.contact.discrete_damping; }));
    // [liquid]
    k.push_back(dbl("liquid.water_content", "kg/kg",
                    "water per dry solid mass (0 = dry, no bridge code)",
                    [](Scene& s) -> double& { return s.liquid.water_content; }));
    k.push_back(dbl("liquid.surface_tension", "N/m", "surface tension",
                    [](Scene& s) -> double& { return s.liquid.surface_tension; }));
    k.push_back(dbl("liquid.contact_angle", "deg", "contact angle on the particles",
                    [](Scene& s) -> double& { return s.liquid.contact_angle_deg; }));
    k.push_back(dbl("liquid.bridge_fraction", "-", "f_b: bridge volume = f_b (V_i + V_j)",
                    [](Scene& s) -> double& { return s.liquid.bridge_fraction; }));
    k.push_back(dbl("liquid.density", "kg/m^3", "liquid density",
                    [](Scene& s) -> double& { return s.liquid.liquid_density; }));
    k.push_back(text("liquid.closure", "toroidal | gorge | willett",
                     [](Scene& s) -> std::string& { return s.liquid.closure; }));
    k.push_back(text("liquid.rupture", "zero-suction | lian",
                     [](Scene& s) -> std::string& { return s.liquid.rupture; }));
    k.push_back(boolean("liquid.table",
                        "tabulated bridge force (fast path) instead of the direct solve",
                        [](Scene& s) -> bool& { return s.liquid.table; }));
    // [run]
    k.push_back(dbl("run.duration", "s", "simulated time after settling",
                    [](Scene& s) -> double& { return s.run.duration; }));
    Key dt{"run.dt", "s",
           "time step, or auto (from the smallest contact time and run.steps_per_contact)", nullptr,
           nullptr};
    dt.set = [](Scene& s, const std::string& v) {
      if (v == "auto") {
        s.run.dt = 0.0;
        return;
      }
      s.run.dt = parse_double("run.dt", v);
      if (!(s.run.dt > 0)) throw SceneError("'" + v + "' is not a time step > 0 (or auto)");
    };
    dt.get = [](const Scene& s) { return s.run.dt == 0 ? std::string("auto") : fmt(s.run.dt); };
    k.push_back(dt);
    k.push_back(dbl("run.steps_per_contact", "-",
                    "steps per smallest contact time for dt = auto (which also keeps within the "
                    "packed-bed stability limit)",
                    [](Scene& s) -> double& { return s.run.steps_per_contact; }));
    k.push_back(text("run.dashpot_velocity",
                     "half_step | predicted: the velocity the normal dashpot sees, v(t + dt/2) "
                     "(stable to about twice the dt in a packed bed) or the estimate "
                     "v(t + dt/2) + dt/2 a(t) of v(t + dt)",
                     [](Scene& s) -> std::string& { return s.run.dashpot_velocity; }));
    k.push_back(boolean(
        "run.dashpot_cap",
        "cap each contact's normal and tangential dashpot at dt eta <= its share of the two "
        "particles' masses (1 / sum n_k / m_k, n_k the contacts each touches), so that in a packed "
        "bed the dashpots take at most a mode's whole velocity in a step; false: the dashpots as "
        "the law gives them, stable in a packed bed only to about t_c / 13 (needs "
        "run.dashpot_velocity = half_step)",
        [](Scene& s) -> bool& { return s.run.dashpot_cap; }));
    k.push_back(boolean("run.force_dt", "run even if dt is beyond the stability limit",
                        [](Scene& s) -> bool& { return s.run.force_dt; }));
    k.push_back(integer(
        "run.threads", "-", "threads (0 = all cores)",
        [](const Scene& s) { return int64_t(s.run.threads); },
        [](Scene& s, int64_t v) { s.run.threads = int(v); }));
    k.push_back(dbl("run.skin", "m",
                    "neighbour-list skin (0 = auto: max(half the smallest radius, dt x 50 m/s))",
                    [](Scene& s) -> double& { return s.run.skin; }));
    k.push_back(dbl("run.skin_speed_quantile", "-",
                    "particles faster than this quantile of the speeds get more neighbour-list "
                    "skin, so a few fast ones do not set the list's rebuild rate (0 = none)",
                    [](Scene& s) -> double& { return s.run.skin_speed_quantile; }));
    k.push_back(dbl("run.gravity", "m/s^2", "gravitational acceleration",
                    [](Scene& s) -> double& { return s.run.gravity; }));
    k.push_back(boolean("run.guards",
                        "stop on NaN, deep overlap, energy blow-up or escaped particles",
                        [](Scene& s) -> bool& { return s.run.guards; }));
    k.push_back(dbl("run.max_overlap", "-", "guard: largest overlap / smaller radius",
                    [](Scene& s) -> double& { return s.run.max_overlap; }));
    // [output]
    k.push_back(text("output.dir", "output directory (VTU/PVD series, log, checkpoints)",
                     [](Scene& s) -> std::string& { return s.output.dir; }));
    k.push_back(dbl("output.fps", "1/s",
                    "frames per simulated second, plus one at the end (0 = first and last only)",
                    [](Scene& s) -> double& { return s.output.fps; }));
    k.push_back(dbl("output.checkpoint_every", "s", "wall-clock seconds between checkpoints",
                    [](Scene& s) -> double& { return s.output.checkpoint_every; }));
    k.push_back(dbl("output.first_checkpoint", "s",
                    "wall-clock seconds to the first checkpoint, when sooner than "
                    "output.checkpoint_every (a run killed early has one to resume from)",
                    [](Scene& s) -> double& { return s.output.first_checkpoint; }));
    k.push_back(boolean("output.bridges", "write the liquid-bridge series (wet scenes)",
                        [](Scene& s) -> bool& { return s.output.bridges; }));
    k.push_back(boolean("output.progress",
                        "print progress and ETA (a terminal: one updating line; a log: a line per "
                        "frame, at least one a minute)",
                        [](Scene& s) -> bool& { return s.output.progress; }));
    return k;
  }();
  return all;
}

const Key* find_key(const std::string& name) {
  for (const auto& k : keys())
    if (k.name == name) return &k;
  return nullptr;
}

void apply(Scene& s, const std::string& name, const std::string& value, const std::string& where) {
  const Key* k = find_key(name);
  if (!k)
    throw SceneError(where + ": unknown key '" + name + "' (pelletizer run --help lists the keys)");
  if (value.empty() && name != "pan.mesh" && name != "particles.bed")
    throw SceneError(where + ": key '" + name + "' has no value");
  try {
    k->set(s, value);
  } catch (const SceneError& e) {
    throw SceneError(where + ": key '" + name + "': " + e.what());
  }
  s.origin[name] = where;
}

// The error names the key and where its value came from (the file, the command line), or the
// scene file when the key kept its default.
void require(bool ok, const std::string& key, const std::string& why, const Scene& s) {
  if (ok) return;
  const auto o = s.origin.find(key);
  const std::string& where = o != s.origin.end() ? o->second : s.source;
  throw SceneError(where.empty() ? key + ": " + why : where + ": key '" + key + "': " + why);
}

// What a path given by `key` names. A path the system cannot even look up (a name too long, a
// loop of links, no permission) is an error naming the key, not an exception from std::filesystem.
enum class PathKind { missing, file, directory, other };
PathKind path_kind(const std::filesystem::path& p, const std::string& key, const Scene& s) {
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::status(p, ec);
  if (st.type() == std::filesystem::file_type::not_found) return PathKind::missing;
  require(!ec, key, "cannot look up '" + p.string() + "': " + ec.message(), s);
  if (std::filesystem::is_directory(st)) return PathKind::directory;
  return std::filesystem::is_regular_file(st) ? PathKind::file : PathKind::other;
}

void validate(Scene& s) {
  const auto& p = s.particles;
  require(!p.diameters.empty(), "particles.diameters", "at least one size class is needed", s);
  require(p.diameters.size() == p.counts.size(), "particles.counts",
          "has " + std::to_string(p.counts.size()) + " entries but particles.diameters has " +
              std::to_string(p.diameters.size()),
          s);
  for (double d : p.diameters)
    require(d > 0 && std::isfinite(d), "particles.diameters", "diameter " + fmt(d) + " must be > 0",
            s);
  for (int64_t c : p.counts)
    require(c >= 0, "particles.counts", "count " + std::to_string(c) + " must be >= 0", s);
  require(p.density > 0, "particles.density", "must be > 0 (is " + fmt(p.density) + ")", s);
  require(p.settle_time >= 0, "particles.settle_time", "must be >= 0", s);
  require(p.perturbation >= 0 && p.perturbation < 1e-3, "particles.perturbation",
          "must be >= 0 and below 1 mm", s);
  require(p.fill_height >= 0, "particles.fill_height", "must be >= 0", s);
  const auto& c = s.contact;
  require(c.kn > 0 && std::isfinite(c.kn), "contact.kn", "must be > 0 (is " + fmt(c.kn) + ")", s);
  require(c.kt == -1 || c.kt > 0, "contact.kt",
          "must be > 0 or -1 for 2/7 kn (is " + fmt(c.kt) + ")", s);
  require(c.restitution > 0 && c.restitution <= 1, "contact.restitution",
          "must be in (0, 1] (is " + fmt(c.restitution) + ")", s);
  require(c.friction >= 0, "contact.friction", "must be >= 0 (is " + fmt(c.friction) + ")", s);
  require(c.rolling_friction >= 0, "contact.rolling_friction",
          "must be >= 0 (is " + fmt(c.rolling_friction) + ")", s);
  require(c.rolling_damping >= 0 && c.rolling_damping <= 1, "contact.rolling_damping",
          "must be in [0, 1] (is " + fmt(c.rolling_damping) + ")", s);
  require(c.damping == "model" || c.damping == "exact_clamped", "contact.damping",
          "'" + c.damping + "' is not one of model, exact_clamped", s);
  require(c.damping != "exact_clamped" || c.clamp_attractive, "contact.damping",
          "exact_clamped needs contact.clamp_attractive = true (the unclamped law is exact with "
          "model)",
          s);
  const auto& pan = s.pan;
  require(pan.kn == -1 || pan.kn > 0, "pan.kn", "must be > 0 or -1", s);
  require(pan.restitution == -1 || (pan.restitution > 0 && pan.restitution <= 1), "pan.restitution",
          "must be in (0, 1] or -1", s);
  require(pan.friction == -1 || pan.friction >= 0, "pan.friction", "must be >= 0 or -1", s);
  require(pan.rolling_friction == -1 || pan.rolling_friction >= 0, "pan.rolling_friction",
          "must be >= 0 or -1", s);
  require(pan.mesh_scale > 0, "pan.mesh_scale", "must be > 0", s);
  try {
    parse_mesh_axis(pan.mesh_axis);
  } catch (const std::invalid_argument& e) {
    require(false, "pan.mesh_axis", e.what(), s);
  }
  if (pan.mesh_origin != "auto") {
    try {
      parse_mesh_point(pan.mesh_origin);
    } catch (const std::invalid_argument& e) {
      require(false, "pan.mesh_origin", e.what(), s);
    }
  }
  require(pan.diameter > 0 && pan.rim_height > 0, "pan.diameter",
          "pan diameter and rim height must be > 0", s);
  require(pan.segments >= 8, "pan.segments", "must be >= 8", s);
  require(pan.tilt_deg >= 0 && pan.tilt_deg <= 90, "pan.gradient_angle", "must be in [0, 90] deg",
          s);
  require(std::isfinite(pan.rpm), "pan.rpm", "must be a finite number", s);
  require(pan.contact_angle_deg >= 0 && pan.contact_angle_deg < 90, "pan.contact_angle",
          "must be in [0, 90) deg", s);
  if (!pan.mesh.empty()) {
    namespace fs = std::filesystem;
    fs::path m(pan.mesh);
    if (m.is_relative() && !s.source.empty()) {
      const fs::path beside = fs::path(s.source).parent_path() / m;
      if (path_kind(beside, "pan.mesh", s) != PathKind::missing) m = beside;
    }
    const PathKind kind = path_kind(m, "pan.mesh", s);
    require(kind != PathKind::missing, "pan.mesh", "STL file '" + pan.mesh + "' not found", s);
    require(kind != PathKind::directory, "pan.mesh",
            "'" + pan.mesh + "' is a directory, not an STL file", s);
    s.pan.mesh_resolved = m.string();
  }
  if (!s.particles.bed.empty()) {
    namespace fs = std::filesystem;
    fs::path b(s.particles.bed);
    if (b.is_relative() && !s.source.empty()) {
      const fs::path beside = fs::path(s.source).parent_path() / b;
      if (path_kind(beside, "particles.bed", s) != PathKind::missing) b = beside;
    }
    if (path_kind(b, "particles.bed", s) == PathKind::directory) b /= "checkpoint.bin";
    require(path_kind(b, "particles.bed", s) == PathKind::file, "particles.bed",
            "checkpoint '" + b.string() + "' not found (give a run's checkpoint.bin or its folder)",
            s);
    s.particles.bed_resolved = b.string();
  }
  const auto& l = s.liquid;
  require(l.water_content >= 0, "liquid.water_content",
          "must be >= 0 (is " + fmt(l.water_content) + ")", s);
  require(l.surface_tension > 0, "liquid.surface_tension", "must be > 0", s);
  require(l.contact_angle_deg >= 0 && l.contact_angle_deg < 90, "liquid.contact_angle",
          "must be in [0, 90) deg", s);
  require(l.bridge_fraction > 0 && l.bridge_fraction <= 1, "liquid.bridge_fraction",
          "must be in (0, 1]", s);
  require(l.liquid_density > 0, "liquid.density", "must be > 0", s);
  liquid::Closure closure;
  liquid::Rupture rupture;
  require(liquid::closure_from_name(l.closure, &closure), "liquid.closure",
          "'" + l.closure + "' is not one of " + liquid::kClosureNames, s);
  require(liquid::rupture_from_name(l.rupture, &rupture), "liquid.rupture",
          "'" + l.rupture + "' is not one of " + liquid::kRuptureNames, s);
  const auto& r = s.run;
  require(r.duration >= 0, "run.duration", "must be >= 0", s);
  require(r.dt >= 0 && std::isfinite(r.dt), "run.dt", "must be > 0 or auto", s);
  require(r.steps_per_contact >= 2, "run.steps_per_contact", "must be >= 2", s);
  require(!r.dashpot_cap || r.dashpot_velocity == "half_step", "run.dashpot_cap",
          "needs run.dashpot_velocity = half_step (set run.dashpot_cap = false for predicted)", s);
  require(r.dashpot_velocity == "half_step" || r.dashpot_velocity == "predicted",
          "run.dashpot_velocity", "'" + r.dashpot_velocity + "' is not one of half_step, predicted",
          s);
  require(r.threads >= 0, "run.threads", "must be >= 0", s);
  require(r.skin >= 0, "run.skin", "must be >= 0", s);
  require(r.skin_speed_quantile >= 0 && r.skin_speed_quantile <= 1, "run.skin_speed_quantile",
          "must be in [0, 1]", s);
  require(r.gravity >= 0, "run.gravity", "must be >= 0", s);
  require(r.max_overlap > 0, "run.max_overlap", "must be > 0", s);
  require(s.output.fps >= 0, "output.fps", "must be >= 0", s);
  require(s.output.checkpoint_every > 0, "output.checkpoint_every", "must be > 0", s);
  require(s.output.first_checkpoint >= 0, "output.first_checkpoint", "must be >= 0", s);
  require(!s.output.dir.empty(), "output.dir", "must not be empty", s);
}

}  // namespace

Scene load_scene(const std::string& path, const std::vector<std::string>& overrides) {
  Scene s;
  s.source = path;
  if (!path.empty()) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec))
      throw SceneError("scene file '" + path + "' is a directory, not a scene file");
    std::ifstream in(path);
    if (!in)
      throw SceneError("cannot open scene file '" + path + "'" +
                       (ec ? ": " + ec.message() : std::string()));
    // Program_options parses sections into "section.key" names; every key is registered as
    // a string and converted by the key table, which names the key and file on error.
    po::options_description desc;
    for (const auto& k : keys()) desc.add_options()(k.name.c_str(), po::value<std::string>());
    po::variables_map vm;
    try {
      po::store(po::parse_config_file(in, desc, /*allow_unregistered=*/false), vm);
    } catch (const po::unknown_option& e) {
      throw SceneError(path + ": unknown key '" + e.get_option_name() +
                       "' (pelletizer run --help lists the keys)");
    } catch (const po::error& e) {
      throw SceneError(path + ": " + e.what());
    }
    size_t given = 0;
    for (const auto& k : keys())
      if (vm.count(k.name)) apply(s, k.name, vm[k.name].as<std::string>(), path), ++given;
    // An empty file would run the 55,202-sphere default scene without a word.
    if (given == 0)
      throw SceneError(path +
                       ": sets no keys (an empty scene file would run the default scene; give "
                       "its keys, e.g. start from cases/quick.cfg)");
  }
  for (std::string o : overrides) {
    if (o.rfind("--", 0) == 0) o = o.substr(2);
    const size_t eq = o.find('=');
    if (eq == std::string::npos)
      throw SceneError("command line: '--" + o + "' needs a value (--" + o + "=VALUE)");
    apply(s, o.substr(0, eq), o.substr(eq + 1), "command line");
  }
  validate(s);
  s.effective_text = scene_to_text(s);
  return s;
}

std::string scene_to_text(const Scene& s) {
  std::ostringstream out;
  std::string section;
  for (const auto& k : keys()) {
    const std::string sec = k.name.substr(0, k.name.find('.'));
    if (sec != section) {
      out << (section.empty() ? "" : "\n") << "[" << sec << "]\n";
      section = sec;
    }
    out << k.name.substr(sec.size() + 1) << " = " << k.get(s) << "\n";
  }
  return out.str();
}

namespace {
// Keys that later builds added with a default that reproduces what earlier builds did: a
// checkpoint whose scene lacks one ran with its default.
bool absent_means_default(const std::string& key) {
  return key == "contact.rolling_friction" || key == "contact.rolling_damping" ||
         key == "pan.rolling_friction";
}
bool may_change_on_resume(const std::string& key) {
  return key == "run.duration" || key == "run.threads" || key == "run.guards" ||
         key == "run.force_dt" || key == "run.max_overlap" || key == "particles.bed" ||
         key.rfind("output.", 0) == 0;
}

// A key's default as the effective scene text writes it.
std::string default_value(const std::string& key) {
  const Scene defaults;
  for (const auto& k : keys())
    if (k.name == key) return k.get(defaults);
  return "(none)";
}
}  // namespace

std::vector<std::string> resume_differences(const std::string& checkpoint_text,
                                            const std::string& scene_text) {
  const auto a = scene_text_values(checkpoint_text), b = scene_text_values(scene_text);
  std::vector<std::string> out;
  auto value = [](const std::map<std::string, std::string>& m, const std::string& k) {
    const auto it = m.find(k);
    if (it != m.end()) return it->second;
    if (absent_means_default(k)) return default_value(k);
    return std::string("(none)");
  };
  std::map<std::string, bool> keys_seen;
  for (const auto& [k, _] : a) keys_seen[k] = true;
  for (const auto& [k, _] : b) keys_seen[k] = true;
  for (const auto& [k, _] : keys_seen)
    if (!may_change_on_resume(k) && value(a, k) != value(b, k))
      out.push_back(k + ": " + value(a, k) + " -> " + value(b, k));
  return out;
}

std::string scene_help() {
  std::ostringstream out;
  const Scene defaults;
  std::string section;
  for (const auto& k : keys()) {
    const std::string sec = k.name.substr(0, k.name.find('.'));
    if (sec != section) {
      out << "\n[" << sec << "]\n";
      section = sec;
    }
    std::string head =
        "  --" + k.name + (k.unit.empty() || k.unit == "-" ? "" : " (" + k.unit + ")");
    if (head.size() < 38) head.resize(38, ' ');
    out << head << " " << k.help << " [default: " << k.get(defaults) << "]\n";
  }
  return out.str();
}

}  // namespace pellet
