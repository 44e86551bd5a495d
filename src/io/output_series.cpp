#include "io/output_series.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

namespace pellet::io {

namespace fs = std::filesystem;

namespace {

fs::path make_dir(fs::path dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw std::runtime_error("cannot create output directory '" + dir.string() +
                             "': " + ec.message());
  return dir;
}

// Writes the next frame of `series` with `write(path)` and records it at `time`.
template <class Write>
fs::path next_frame(PvdSeries& series, const std::string& name, double time, Write&& write) {
  const auto& e = series.entries();
  if (!e.empty() && !(time > e.back().time))  // checked before the file is written
    throw std::invalid_argument("frame time " + format_double(time) + " of series '" + name +
                                "' does not follow " + format_double(e.back().time));
  const std::string file = OutputSeries::frame_file_name(name, e.size());
  const fs::path path = series.dir() / file;
  write(path);
  series.add(time, file);
  return path;
}

}  // namespace

std::string OutputSeries::frame_file_name(const std::string& series, std::size_t index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "_%06zu.vtu", index);
  return series + buf;
}

namespace {

// The frame number of a frame file of one of our series, "<series>_<6 or more digits>.vtu"
// (frame_file_name), with the series in *series; -1 for any other name.
int64_t frame_number(const std::string& name, std::string* series) {
  for (const char* s : {"particles", "pan", "bridges"}) {
    const std::string pre = std::string(s) + "_";
    if (name.size() < pre.size() + 6 + 4 || name.compare(0, pre.size(), pre) != 0 ||
        name.compare(name.size() - 4, 4, ".vtu") != 0)
      continue;
    const std::string digits = name.substr(pre.size(), name.size() - pre.size() - 4);
    if (!std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
      continue;
    *series = s;
    return std::stoll(digits);
  }
  return -1;
}

// Removes the regular files of `dir` whose names `stale(name)` accepts; returns how many.
template <class Stale>
size_t remove_files(const fs::path& dir, Stale stale) {
  std::vector<fs::path> doomed;  // collected first: no removal while the directory is iterated
  for (const fs::directory_entry& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && stale(e.path().filename().string())) doomed.push_back(e.path());
  for (const fs::path& p : doomed) {
    std::error_code ec;
    if (!fs::remove(p, ec) && ec)
      throw std::runtime_error("cannot remove '" + p.string() +
                               "' of an earlier run: " + ec.message());
  }
  return doomed.size();
}

}  // namespace

OutputSeries::OutputSeries(fs::path dir, bool with_bridges)
    : dir_(make_dir(std::move(dir))),
      particles_(dir_, "particles"),
      pan_(dir_, "pan"),
      // An earlier run's frames, and its bridges.pvd unless this run writes bridges.
      stale_removed_(remove_files(dir_, [with_bridges](const std::string& name) {
        std::string series;
        return frame_number(name, &series) >= 0 || (!with_bridges && name == "bridges.pvd");
      })) {
  if (with_bridges) bridges_.emplace(dir_, "bridges");
}

OutputSeries::OutputSeries(fs::path dir, PvdSeries particles, PvdSeries pan,
                           std::optional<PvdSeries> bridges)
    : dir_(std::move(dir)),
      particles_(std::move(particles)),
      pan_(std::move(pan)),
      bridges_(std::move(bridges)) {}

OutputSeries OutputSeries::resume(fs::path dir, bool with_bridges, double t_resume) {
  PvdSeries particles = PvdSeries::resume(dir, "particles", t_resume);
  PvdSeries pan = PvdSeries::resume(dir, "pan", t_resume);
  std::optional<PvdSeries> bridges;
  if (with_bridges) {
    bridges = fs::exists(dir / "bridges.pvd") ? PvdSeries::resume(dir, "bridges", t_resume)
                                              : PvdSeries(dir, "bridges");
  }
  // The frames past t_resume: the run writes them again, or, if it now ends sooner, none.
  remove_files(dir, [&](const std::string& name) {
    std::string series;
    const int64_t k = frame_number(name, &series);
    if (k < 0) return false;
    const PvdSeries* kept = series == "particles" ? &particles
                            : series == "pan"     ? &pan
                                                  : (bridges ? &*bridges : nullptr);
    return kept && size_t(k) >= kept->entries().size();
  });
  return OutputSeries(std::move(dir), std::move(particles), std::move(pan), std::move(bridges));
}

void OutputSeries::set_pan_mesh(std::vector<Vec3> vertices,
                                std::vector<TriangleIndices> triangles) {
  pan_vertices_ = std::move(vertices);
  pan_triangles_ = std::move(triangles);
}

fs::path OutputSeries::write_particles(const ParticleArrays& frame) {
  return next_frame(particles_, "particles", frame.field.time,
                    [&](const fs::path& p) { write_particles_vtu(p, frame); });
}

fs::path OutputSeries::write_pan(const Mat3& body_to_world, const Vec3& origin,
                                 const FieldData& field) {
  if (pan_triangles_.empty()) throw std::logic_error("OutputSeries::write_pan before set_pan_mesh");
  return next_frame(pan_, "pan", field.time, [&](const fs::path& p) {
    write_mesh_vtu(p, pan_vertices_, pan_triangles_, body_to_world, origin, field);
  });
}

fs::path OutputSeries::write_bridges(Span<Vec3> points, Span<SegmentIndices> segments,
                                     const std::vector<ScalarField>& cell_fields,
                                     const FieldData& field) {
  if (!bridges_) throw std::logic_error("OutputSeries::write_bridges: bridges not enabled");
  return next_frame(*bridges_, "bridges", field.time, [&](const fs::path& p) {
    write_lines_vtu(p, points, segments, cell_fields, field);
  });
}

}  // namespace pellet::io
