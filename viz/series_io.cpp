#include "viz/series_io.hpp"

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <numeric>
#include <optional>
#include <stdexcept>

#include "io/frame_schema.hpp"  // the frames' array names (shared with the writer)
#include "io/output_series.hpp"
#include "io/pvd_series.hpp"
#include "io/vtu_reader.hpp"
#include "io/vtu_writer.hpp"

namespace fs = std::filesystem;

namespace pellet::viz {

namespace {

// io::read_vtu, its error message prefixed with what the file is ("particle file: ...").
io::VtuContents read_vtu_file(const std::string& path, const char* what) {
  try {
    return io::read_vtu(path);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(std::string(what) + ": " + e.what());
  }
}

// The point array `name` with `components` components and one tuple per point, or nullptr
// when it is absent and not `required`.
const io::VtuArray* point_array(const io::VtuContents& c, const char* name, int components,
                                const std::string& path, bool required) {
  const io::VtuArray* a = c.point_array(name);
  if (!a) {
    if (required) throw std::runtime_error(path + ": missing point array '" + name + "'");
    return nullptr;
  }
  if (a->components != components)
    throw std::runtime_error(path + ": point array '" + name + "' has " +
                             std::to_string(a->components) + " components, expected " +
                             std::to_string(components));
  if (a->tuples != c.points.size())
    throw std::runtime_error(path + ": point array '" + name + "' has " +
                             std::to_string(a->tuples) + " values for " +
                             std::to_string(c.points.size()) + " points");
  return a;
}

template <class T>
void read_scalars(const io::VtuArray* a, std::vector<T>& out) {
  if (!a) return;
  out.resize(a->tuples);
  for (size_t i = 0; i < a->tuples; ++i)
    out[i] = a->is_integer() ? static_cast<T>(a->integers[i]) : static_cast<T>(a->reals[i]);
}

void read_vectors(const io::VtuArray* a, std::vector<Vec3>& out) {
  if (!a) return;
  out.resize(a->tuples);
  for (size_t i = 0; i < a->tuples; ++i) out[i] = {a->value(i, 0), a->value(i, 1), a->value(i, 2)};
}

// Field data `name` with `components` values: one tuple of that many components, or that many
// tuples of one.
bool field_value(const io::VtuContents& c, const char* name, int components, double* out) {
  const io::VtuArray* a = c.field_array(name);
  if (!a || a->tuples < 1 || a->components * a->tuples < size_t(components)) return false;
  for (int k = 0; k < components; ++k)
    out[k] = a->components >= components ? a->value(0, k) : a->value(k, 0);
  return true;
}

}  // namespace

std::vector<SeriesEntry> read_pvd(const std::string& pvd_path) {
  const std::vector<io::PvdSeries::Entry> entries = io::PvdSeries::read(pvd_path);
  const auto fail = [&](const std::string& why) {
    return std::runtime_error("cannot read '" + pvd_path + "': " + why);
  };
  if (entries.empty()) throw fail("lists no <DataSet>");
  const fs::path base = fs::path(pvd_path).parent_path();
  std::vector<SeriesEntry> out;
  for (const auto& e : entries) {
    if (e.file.empty())
      throw fail("<DataSet timestep=\"" + io::format_double(e.time) + "\"> has an empty 'file'");
    fs::path f(e.file);
    if (f.is_relative()) f = base / f;
    out.push_back({e.time, f.lexically_normal().string()});
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const SeriesEntry& a, const SeriesEntry& b) { return a.time < b.time; });
  return out;
}

RunSeries open_run(const std::string& path) {
  std::error_code ec;
  fs::path p(path);
  RunSeries run;
  fs::path particles;
  if (fs::is_directory(p, ec)) {
    particles = p / "particles.pvd";
    if (!fs::exists(particles, ec))
      throw std::runtime_error("run directory " + path + ": no particles.pvd in it");
  } else {
    if (!fs::exists(p, ec)) throw std::runtime_error(path + ": no such file or directory");
    particles = p;
  }
  run.dir = particles.parent_path().string();
  if (run.dir.empty()) run.dir = ".";
  run.particles = read_pvd(particles.string());
  const fs::path dir(run.dir);
  if (fs::exists(dir / "pan.pvd", ec)) run.pan = read_pvd((dir / "pan.pvd").string());
  if (fs::exists(dir / "bridges.pvd", ec)) run.bridges = read_pvd((dir / "bridges.pvd").string());
  return run;
}

ParticleFrame read_particle_frame(const std::string& vtu_path, double fallback_time) {
  io::VtuContents c = read_vtu_file(vtu_path, "particle file");
  ParticleFrame f;
  f.source = vtu_path;
  read_scalars(point_array(c, frame::kRadius, 1, vtu_path, true), f.radius);
  read_scalars(point_array(c, frame::kId, 1, vtu_path, false), f.id);
  read_scalars(point_array(c, frame::kSizeClass, 1, vtu_path, false), f.size_class);
  read_vectors(point_array(c, frame::kVelocity, 3, vtu_path, false), f.velocity);
  read_vectors(point_array(c, frame::kAngularVelocity, 3, vtu_path, false), f.angular_velocity);
  read_vectors(point_array(c, frame::kForce, 3, vtu_path, false), f.force);
  read_scalars(point_array(c, frame::kCoordination, 1, vtu_path, false), f.coordination);
  read_scalars(point_array(c, frame::kBridges, 1, vtu_path, false), f.bridges);
  read_scalars(point_array(c, frame::kWall, 1, vtu_path, false), f.wall);
  f.position = std::move(c.points);  // after the arrays' checks against the point count
  double v[3];
  f.time = field_value(c, frame::kTime, 1, v) ? v[0] : fallback_time;
  const bool tilt = field_value(c, frame::kPanTilt, 1, v);
  if (tilt) f.pan_tilt = v[0];
  if (field_value(c, frame::kPanPhase, 1, v)) f.pan_phase = v[0];
  const bool origin = field_value(c, frame::kPanOrigin, 3, v);
  if (origin) f.pan_origin = {v[0], v[1], v[2]};
  f.has_pan_pose = tilt && origin;
  // Particles the simulator took out of the run (spilled over the rim) sit parked 100 m below
  // the pan; series written before it left them out of the frames still hold them.
  if (f.has_pan_pose) {
    std::vector<char> keep(f.size());
    for (size_t i = 0; i < f.size(); ++i) keep[i] = f.position[i].z > f.pan_origin.z - kParkedDepth;
    f.parked_left_out = size_t(std::count(keep.begin(), keep.end(), 0));
    if (f.parked_left_out) {
      const size_t n = f.size();
      auto drop = [&](auto& a) {
        if (a.size() != n) return;
        size_t o = 0;
        for (size_t i = 0; i < n; ++i)
          if (keep[i]) a[o++] = a[i];
        a.resize(o);
      };
      drop(f.radius), drop(f.id), drop(f.size_class), drop(f.velocity);
      drop(f.angular_velocity), drop(f.force), drop(f.coordination), drop(f.bridges);
      drop(f.wall);
      drop(f.position);
    }
  }
  return f;
}

TriMesh read_pan_mesh(const std::string& vtu_path) {
  io::VtuContents c = read_vtu_file(vtu_path, "pan mesh file");
  TriMesh m;
  m.points = std::move(c.points);
  for (size_t k = 0; k < c.cell_types.size(); ++k) {
    const int type = c.cell_types[k];
    const int64_t b = c.offsets[k], e = c.offsets[k + 1];
    if ((type == io::cell::kTriangle || type == io::cell::kPolygon || type == io::cell::kQuad) &&
        e - b >= 3)
      for (int64_t i = b + 1; i + 1 < e; ++i)
        m.triangles.push_back({static_cast<int>(c.connectivity[b]),
                               static_cast<int>(c.connectivity[i]),
                               static_cast<int>(c.connectivity[i + 1])});
  }
  if (m.triangles.empty())
    throw std::runtime_error("pan mesh file " + vtu_path + ": has no triangle cells");
  return m;
}

LineSet read_lines(const std::string& vtu_path) {
  io::VtuContents c = read_vtu_file(vtu_path, "bridge file");
  LineSet s;
  s.points = std::move(c.points);
  for (size_t k = 0; k < c.cell_types.size(); ++k)
    for (int64_t i = c.offsets[k]; i + 1 < c.offsets[k + 1]; ++i)
      s.lines.push_back(
          {static_cast<int>(c.connectivity[i]), static_cast<int>(c.connectivity[i + 1])});
  return s;
}

void require_arrays(const ParticleFrame& f, const std::vector<std::string>& names) {
  const std::string src =
      f.source.empty() ? std::string("frame at t = ") + std::to_string(f.time) : f.source;
  for (const auto& name : names) {
    bool ok = true;
    if (name == frame::kRadius)
      ok = f.radius.size() == f.size();
    else if (name == frame::kId)
      ok = f.id.size() == f.size();
    else if (name == frame::kSizeClass)
      ok = f.size_class.size() == f.size();
    else if (name == frame::kVelocity)
      ok = f.velocity.size() == f.size();
    else if (name == frame::kWall)
      ok = f.wall.size() == f.size();
    else if (name == frame::kPanTilt || name == frame::kPanOrigin)
      ok = f.has_pan_pose;
    else
      throw std::logic_error("require_arrays: unknown array " + name);
    if (!ok) {
      const bool field = name == frame::kPanTilt || name == frame::kPanOrigin;
      throw std::runtime_error(src + ": missing " + (field ? "field data" : "point array") + " '" +
                               name + "'");
    }
  }
}

void write_particle_vtu(const ParticleFrame& f, const std::string& path, bool id_int64) {
  io::ParticleArrays a;
  a.n = f.size();
  a.positions = f.position.data();
  // Adds `v` under `name` unless it is empty.
  auto add = [&](const char* name, const auto& v) {
    if (v.empty()) return;
    if (v.size() != a.n)
      throw std::runtime_error("cannot write '" + path + "': array '" + name + "' has " +
                               std::to_string(v.size()) + " values for " + std::to_string(a.n) +
                               " particles");
    a.add(name, v.data());
  };
  std::vector<int32_t> id32;
  if (id_int64) {
    add(frame::kId, f.id);
  } else {
    id32.assign(f.id.begin(), f.id.end());
    add(frame::kId, id32);
  }
  add(frame::kRadius, f.radius);
  add(frame::kSizeClass, f.size_class);
  add(frame::kVelocity, f.velocity);
  add(frame::kAngularVelocity, f.angular_velocity);
  add(frame::kForce, f.force);
  add(frame::kCoordination, f.coordination);
  add(frame::kBridges, f.bridges);
  add(frame::kWall, f.wall);
  a.field.time = f.time;
  if (f.has_pan_pose)
    a.field.add(frame::kPanTilt, f.pan_tilt)
        .add(frame::kPanPhase, f.pan_phase)
        .add(frame::kPanOrigin, f.pan_origin);
  io::write_particles_vtu(path, a);
}

void write_pan_vtu(const TriMesh& mesh, const std::string& path, double time) {
  std::vector<io::TriangleIndices> triangles;
  for (const auto& t : mesh.triangles) {
    if (*std::min_element(t.begin(), t.end()) < 0)
      throw std::invalid_argument("cannot write '" + path +
                                  "': mesh triangle refers to a negative vertex index");
    triangles.push_back({uint32_t(t[0]), uint32_t(t[1]), uint32_t(t[2])});
  }
  io::FieldData field;
  field.time = time;
  // The mesh is in the world frame already: the identity pose.
  io::write_mesh_vtu(path, mesh.points, triangles, Mat3::identity(), {0, 0, 0}, field);
}

void write_run(const std::string& dir, const std::vector<ParticleFrame>& frames,
               const std::vector<TriMesh>& pan) {
  fs::create_directories(dir);
  // Frame k is file number k; the series list them in time order.
  std::vector<size_t> order(frames.size());
  std::iota(order.begin(), order.end(), size_t(0));
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return frames[a].time < frames[b].time; });
  io::PvdSeries particles(dir, "particles");
  std::optional<io::PvdSeries> pan_series;
  if (!pan.empty()) pan_series.emplace(dir, "pan");
  for (size_t k : order) {
    const double t = frames[k].time;
    const std::string name = io::OutputSeries::frame_file_name("particles", k);
    write_particle_vtu(frames[k], (fs::path(dir) / name).string());
    particles.add(t, name);
    if (pan_series) {
      const std::string mesh_name = io::OutputSeries::frame_file_name("pan", k);
      write_pan_vtu(pan[std::min(k, pan.size() - 1)], (fs::path(dir) / mesh_name).string(), t);
      pan_series->add(t, mesh_name);
    }
  }
}

}  // namespace pellet::viz
