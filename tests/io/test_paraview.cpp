// ParaView opens what we write: pvbatch loads the .pvd series with paraview.simple, updates the
// pipeline at every time step, glyphs the particles by radius, and prints what it saw.
// Skipped when pvbatch (or ParaView's Python modules) is missing. Debian 12's python3-paraview
// conflicts with python3-vtk9 / libvtk9-dev, so its files may be unpacked outside /usr instead:
// set PELLET_PARAVIEW_PYTHONPATH, or unpack it under /opt/paraview-python (see src/io/README.md).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include "io/output_series.hpp"
#include "io/pvd_series.hpp"

namespace fs = std::filesystem;
using namespace pellet;
using namespace pellet::io;

namespace {

const char* kScript = R"py(
import sys
from paraview.simple import *
from paraview import servermanager

for pvd in sys.argv[1:]:
    name = pvd.split('/')[-1]
    r = PVDReader(FileName=pvd)
    times = list(r.TimestepValues) if hasattr(r.TimestepValues, '__len__') else [r.TimestepValues]
    print('PV SERIES', name, len(times), flush=True)
    for t in times:
        r.UpdatePipeline(t)
        info = r.GetDataInformation()
        d = servermanager.Fetch(r)
        fd = d.GetFieldData().GetArray('TIME')
        print('PV FRAME', name, repr(t), info.GetNumberOfPoints(), info.GetNumberOfCells(),
              repr(fd.GetValue(0)) if fd else 'none', flush=True)
    if name == 'particles.pvd':
        print('PV ARRAYS', name, ' '.join(sorted(r.PointData.keys())), flush=True)
        g = Glyph(Input=r, GlyphType='Sphere')
        g.ScaleArray = ['POINTS', 'radius']
        g.ScaleFactor = 1.0
        g.GlyphMode = 'All Points'
        g.UpdatePipeline(times[-1])
        print('PV GLYPH', g.GetDataInformation().GetNumberOfPoints(), flush=True)
print('PV DONE', flush=True)
)py";

std::string run(const std::string& cmd) {
  std::string out;
  if (std::FILE* p = popen(cmd.c_str(), "r")) {
    char buf[4096];
    while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
    pclose(p);
  }
  return out;
}

bool on_path(const std::string& exe) {
  return run("command -v " + exe + " 2>/dev/null").find(exe) != std::string::npos;
}

std::string paraview_pythonpath() {
  if (const char* env = std::getenv("PELLET_PARAVIEW_PYTHONPATH")) return env;
  const fs::path unpacked = "/opt/paraview-python/usr/lib/python3/dist-packages";
  return fs::exists(unpacked / "paraview" / "simple.py") ? unpacked.string() : "";
}

}  // namespace

TEST(ParaView, PvbatchOpensTheSeries) {
  if (!on_path("pvbatch")) GTEST_SKIP() << "pvbatch not found (apt-get install paraview)";

  const fs::path dir = fs::path(PELLET_BINARY_DIR) / "test_io_tmp" / "ParaView.series";
  fs::remove_all(dir);
  const std::size_t n = 30;
  std::vector<Vec3> pos;
  std::vector<double> radius;
  std::vector<int64_t> id;
  std::vector<int32_t> size_class;
  std::vector<SegmentIndices> pairs;
  std::vector<double> force;
  for (std::size_t i = 0; i < n; ++i) {
    pos.push_back({0.01 * (i % 5), 0.01 * (i / 5), 0.05});
    radius.push_back(0.003 + 1e-4 * (i % 3));
    id.push_back(static_cast<int64_t>(i));
    size_class.push_back(static_cast<int32_t>(i % 3));
  }
  for (uint32_t i = 0; i + 1 < n; i += 2) {
    pairs.push_back({i, i + 1});
    force.push_back(1e-4 * i);
  }
  const std::vector<double> times{0.0, 0.05, 0.125};
  {
    OutputSeries out(dir, true);
    out.set_pan_mesh({{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}}, {{0, 1, 2}, {0, 2, 3}});
    for (double t : times) {
      ParticleArrays f;
      f.n = n;
      f.positions = pos.data();
      f.add("radius", radius.data()).add("id", id.data()).add("size_class", size_class.data());
      f.field.time = t;
      out.write_particles(f);
      out.write_pan(Mat3::rotation({1, 0, 0}, 0.6), {}, f.field);
      out.write_bridges(pos, pairs, {{"force", force.data()}}, f.field);
    }
  }
  const fs::path script = dir / "open_series.py";
  std::ofstream(script) << kScript;

  std::string cmd;
  const std::string pp = paraview_pythonpath();
  if (!pp.empty()) cmd += "PYTHONPATH='" + pp + "'${PYTHONPATH:+:$PYTHONPATH} ";
  const std::string args = " '" + script.string() + "' '" + (dir / "particles.pvd").string() +
                           "' '" + (dir / "pan.pvd").string() + "' '" +
                           (dir / "bridges.pvd").string() + "' 2>&1";
  std::string out = run(cmd + "timeout 60 pvbatch --force-offscreen-rendering" + args);
  if (out.find("No module named 'paraview'") != std::string::npos)
    GTEST_SKIP() << "pvbatch cannot import paraview.simple: install python3-paraview or unpack it "
                    "and set PELLET_PARAVIEW_PYTHONPATH (see src/io/README.md)";
  if (out.find("PV DONE") == std::string::npos && on_path("xvfb-run"))
    out = run(cmd + "timeout 60 xvfb-run -a pvbatch" + args);
  ASSERT_NE(out.find("PV DONE"), std::string::npos) << out;

  // series -> number of time steps; (series, step) -> "points cells TIME"
  std::map<std::string, int> steps;
  std::map<std::string, std::vector<std::string>> frames;
  std::string arrays;
  long glyph_points = -1;
  std::istringstream lines(out);
  for (std::string line; std::getline(lines, line);) {
    std::istringstream ls(line);
    std::string tag, kind, name;
    ls >> tag >> kind;
    if (tag != "PV") continue;
    if (kind == "SERIES") {
      ls >> name >> steps[name];
    } else if (kind == "FRAME") {
      std::string t, rest;
      ls >> name >> t;
      std::getline(ls, rest);
      frames[name].push_back(t + rest);
    } else if (kind == "ARRAYS") {
      ls >> name;
      std::getline(ls, arrays);
    } else if (kind == "GLYPH") {
      ls >> glyph_points;
    }
  }
  const auto expect_series = [&](const std::string& name, std::size_t points, std::size_t cells) {
    ASSERT_EQ(steps[name], 3) << out;
    ASSERT_EQ(frames[name].size(), 3u) << out;
    for (std::size_t i = 0; i < 3; ++i) {
      std::istringstream f(frames[name][i]);
      double t = -1, time_field = -1;
      std::size_t p = 0, c = 0;
      f >> t >> p >> c >> time_field;
      EXPECT_EQ(t, times[i]) << name << ": " << frames[name][i];
      EXPECT_EQ(time_field, times[i]) << name << ": " << frames[name][i];
      EXPECT_EQ(p, points) << name;
      EXPECT_EQ(c, cells) << name;
    }
  };
  expect_series("particles.pvd", n, n);
  expect_series("pan.pvd", 4, 2);
  expect_series("bridges.pvd", n, pairs.size());
  EXPECT_EQ(arrays, " id radius size_class") << out;
  EXPECT_GT(glyph_points, static_cast<long>(10 * n)) << "one sphere per particle";
}
