#include "viz/render_run.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "viz/series_io.hpp"

namespace fs = std::filesystem;

namespace pellet::viz {

namespace {
const SeriesEntry* matching(const std::vector<SeriesEntry>& s, size_t k, size_t n, double t) {
  if (s.empty()) return nullptr;
  if (s.size() == n) return &s[k];
  const SeriesEntry* best = &s[0];
  for (const auto& e : s)
    if (std::fabs(e.time - t) < std::fabs(best->time - t)) best = &e;
  return best;
}

std::string shell_quote(const std::string& s) {
  std::string o = "'";
  for (char c : s) o += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return o + "'";
}
}  // namespace

std::vector<std::string> render_run(const std::string& path, const RenderRunOptions& opt) {
  const RunSeries run = open_run(path);
  const long n = static_cast<long>(run.particles.size());
  long a = n - 1, b = n - 1;
  switch (opt.frames.kind) {
    case FrameSelection::Last:
      break;
    case FrameSelection::One:
      a = b = opt.frames.first;
      break;
    case FrameSelection::Range:
      a = opt.frames.first, b = opt.frames.last;
      break;
    case FrameSelection::All:
      a = 0;
      break;
  }
  if (a < 0 || b >= n || a > b)
    throw std::runtime_error(path + ": frame selection " + std::to_string(a) + ":" +
                             std::to_string(b) + " outside the " + std::to_string(n) +
                             " frames (0.." + std::to_string(n - 1) + ") of the series");
  fs::create_directories(opt.out_dir);
  const char* cam = opt.render.camera == CameraKind::Axis ? "axis" : "oblique";
  std::vector<std::string> out;
  for (long k = a; k <= b; ++k) {
    const SeriesEntry& e = run.particles[static_cast<size_t>(k)];
    const ParticleFrame f = read_particle_frame(e.file, e.time);
    TriMesh pan;
    LineSet bridges;
    const SeriesEntry* pe = matching(run.pan, static_cast<size_t>(k), run.particles.size(), e.time);
    if (pe) pan = read_pan_mesh(pe->file);
    const SeriesEntry* be =
        matching(run.bridges, static_cast<size_t>(k), run.particles.size(), e.time);
    if (be) bridges = read_lines(be->file);
    char name[64];
    std::snprintf(name, sizeof name, "%s_%06ld.png", cam, k);
    const std::string png = (fs::path(opt.out_dir) / name).string();
    render_frame(f, pe ? &pan : nullptr, be ? &bridges : nullptr, opt.render, png);
    out.push_back(png);
  }
  return out;
}

bool ffmpeg_available() { return std::system("command -v ffmpeg >/dev/null 2>&1") == 0; }

void make_movie(const std::vector<std::string>& pngs, const std::string& movie, double fps) {
  if (!ffmpeg_available())
    throw std::runtime_error("cannot make " + movie +
                             ": ffmpeg is not installed (Debian: apt-get install ffmpeg)");
  if (pngs.empty()) throw std::runtime_error("cannot make " + movie + ": no frames");
  const fs::path tmp = fs::temp_directory_path() / ("pellet-movie-" + std::to_string(getpid()));
  fs::create_directories(tmp);
  for (size_t k = 0; k < pngs.size(); ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "%06zu.png", k);
    fs::create_symlink(fs::absolute(pngs[k]), tmp / name);
  }
  const bool gif = movie.size() >= 4 && movie.substr(movie.size() - 4) == ".gif";
  const std::string log = (tmp / "ffmpeg.log").string();
  const std::string cmd =
      "ffmpeg -y -loglevel error -framerate " + std::to_string(fps) + " -i " +
      shell_quote((tmp / "%06d.png").string()) +
      (gif ? std::string(" ")
           : " -c:v libx264 -pix_fmt yuv420p -vf 'scale=trunc(iw/2)*2:trunc(ih/2)*2' ") +
      shell_quote(movie) + " 2>" + shell_quote(log);
  const int rc = std::system(cmd.c_str());
  std::string msg;
  if (rc != 0) {
    std::ifstream l(log);
    msg.assign(std::istreambuf_iterator<char>(l), std::istreambuf_iterator<char>());
  }
  std::error_code ec;
  fs::remove_all(tmp, ec);
  if (rc != 0) throw std::runtime_error("ffmpeg failed making " + movie + ": " + msg);
}

}  // namespace pellet::viz
