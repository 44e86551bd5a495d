// PVD time series (write, read back, resume), the three-series output directory, the CSV log.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "io/csv_log.hpp"
#include "io/output_series.hpp"
#include "io/pvd_series.hpp"
#include "io/vtu_reader.hpp"

namespace fs = std::filesystem;
using namespace pellet;
using namespace pellet::io;

namespace {

fs::path fresh_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path d = fs::path(PELLET_BINARY_DIR) / "test_io_tmp" /
                     (std::string(info->test_suite_name()) + "." + info->name());
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool has_hidden_files(const fs::path& d) {
  for (const auto& e : fs::directory_iterator(d))
    if (e.path().filename().string()[0] == '.') return true;
  return false;
}

// (timestep, file) pairs found by plain string search, independent of PvdSeries::read.
// (Not std::regex: GCC 12 warns inside <regex> under -O1 -fsanitize.)
std::vector<std::pair<double, std::string>> datasets(const std::string& xml) {
  const auto attr = [](const std::string& tag, const std::string& key) {
    const std::size_t b = tag.find(" " + key + "=\"") + key.size() + 3;
    return tag.substr(b, tag.find('"', b) - b);
  };
  std::vector<std::pair<double, std::string>> out;
  for (std::size_t pos = 0; (pos = xml.find("<DataSet ", pos)) != std::string::npos; ++pos) {
    const std::string tag = xml.substr(pos, xml.find("/>", pos) - pos);
    out.emplace_back(std::stod(attr(tag, "timestep")), attr(tag, "file"));
  }
  return out;
}

// A small scene: n particles on a line, a two-triangle "pan", bridges between neighbours.
struct Scene {
  std::vector<Vec3> pos;
  std::vector<double> radius;
  std::vector<int32_t> id;
  std::vector<SegmentIndices> pairs;
  std::vector<double> bridge_force;
  explicit Scene(std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
      pos.push_back({0.01 * i, 0, 0.1});
      radius.push_back(0.002 + 1e-4 * i);
      id.push_back(static_cast<int32_t>(i));
      if (i > 0) {
        pairs.push_back({static_cast<uint32_t>(i - 1), static_cast<uint32_t>(i)});
        bridge_force.push_back(1e-3 * i);
      }
    }
  }
  ParticleArrays frame(double t) const {
    ParticleArrays f;
    f.n = pos.size();
    f.positions = pos.data();
    f.add("radius", radius.data()).add("id", id.data());
    f.field.time = t;
    return f;
  }
};

const std::vector<Vec3> kPanVertices{{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
const std::vector<TriangleIndices> kPanTriangles{{0, 1, 2}, {0, 2, 3}};

void write_frames(OutputSeries& out, const Scene& s, const std::vector<double>& times) {
  for (double t : times) {
    out.write_particles(s.frame(t));
    FieldData f;
    f.time = t;
    f.add("pan_tilt", 0.5).add("pan_phase", 2.0 * t).add("pan_origin", Vec3{0, 0, 0});
    out.write_pan(Mat3::rotation({1, 0, 0}, 0.5) * Mat3::rotation({0, 0, 1}, 2.0 * t), {}, f);
    if (out.bridges()) out.write_bridges(s.pos, s.pairs, {{"force", s.bridge_force.data()}}, f);
  }
}

}  // namespace

TEST(PvdSeries, ThreeFramesReadBack) {
  const fs::path dir = fresh_dir();
  PvdSeries s(dir, "particles");
  EXPECT_TRUE(fs::exists(dir / "particles.pvd"));  // an empty series exists from the start
  EXPECT_TRUE(PvdSeries::read(s.path()).empty());
  const std::vector<double> times{0.0, 0.1, 0.30000000000000004};
  for (std::size_t i = 0; i < times.size(); ++i)
    s.add(times[i], OutputSeries::frame_file_name("particles", i));
  EXPECT_FALSE(has_hidden_files(dir));

  const std::string xml = slurp(s.path());
  EXPECT_NE(xml.find("<VTKFile type=\"Collection\""), std::string::npos);
  const auto found = datasets(xml);
  ASSERT_EQ(found.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(found[i].first, times[i]);  // exact: shortest round-trip formatting
    EXPECT_EQ(found[i].second, OutputSeries::frame_file_name("particles", i));
  }
  const auto entries = PvdSeries::read(s.path());
  ASSERT_EQ(entries.size(), 3u);
  EXPECT_EQ(entries[2].time, times[2]);
  EXPECT_EQ(entries[1].file, "particles_000001.vtu");

  EXPECT_THROW(s.add(0.3, "late.vtu"), std::invalid_argument);  // time must increase
  EXPECT_EQ(PvdSeries::read(s.path()).size(), 3u);
}

TEST(PvdSeries, AbsolutePathsBecomeRelativeAndNamesAreEscaped) {
  const fs::path dir = fresh_dir();
  PvdSeries s(dir, "x");
  s.add(1, (fs::absolute(dir) / "sub" / "a&b.vtu").string());
  s.add(2, "plain \"q\".vtu");
  EXPECT_NE(slurp(s.path()).find("file=\"sub/a&amp;b.vtu\""), std::string::npos);
  const auto e = PvdSeries::read(s.path());
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(e[0].file, "sub/a&b.vtu");
  EXPECT_EQ(e[1].file, "plain \"q\".vtu");
}

TEST(PvdSeries, ResumeKeepsFramesUpToRestartTime) {
  const fs::path dir = fresh_dir();
  {
    PvdSeries s(dir, "particles");
    for (int i = 0; i < 5; ++i) s.add(0.1 * i, OutputSeries::frame_file_name("particles", i));
  }
  PvdSeries r = PvdSeries::resume(dir, "particles", 0.2);  // 0.1 * 2 == 0.2 exactly
  ASSERT_EQ(r.entries().size(), 3u);
  EXPECT_EQ(r.entries().back().time, 0.2);
  EXPECT_EQ(datasets(slurp(r.path())).size(), 3u);  // the file was truncated too
  r.add(0.25, "particles_000003.vtu");
  const auto e = PvdSeries::read(r.path());
  ASSERT_EQ(e.size(), 4u);
  EXPECT_EQ(e[3].time, 0.25);

  EXPECT_EQ(PvdSeries::resume(dir, "particles", -1).entries().size(), 0u);
  EXPECT_THROW(PvdSeries::resume(dir, "missing", 1.0), std::runtime_error);
  std::ofstream(dir / "broken.pvd") << "<VTKFile type=\"Collection\"><Collection><DataSet timest";
  EXPECT_THROW(PvdSeries::resume(dir, "broken", 1.0), std::runtime_error);
}

TEST(OutputSeries, ThreeSeriesInOneDirectory) {
  const fs::path dir = fresh_dir() / "run";  // created by OutputSeries
  const Scene scene(20);
  OutputSeries out(dir, /*with_bridges=*/true);
  out.set_pan_mesh(kPanVertices, kPanTriangles);
  write_frames(out, scene, {0.0, 0.5, 1.0});

  for (const char* name : {"particles", "pan", "bridges"}) {
    const auto e = PvdSeries::read(dir / (std::string(name) + ".pvd"));
    ASSERT_EQ(e.size(), 3u) << name;
    for (std::size_t i = 0; i < 3; ++i) {
      EXPECT_EQ(e[i].time, 0.5 * i);
      EXPECT_EQ(e[i].file, OutputSeries::frame_file_name(name, i));
      const VtuContents c = read_vtu(dir / e[i].file);
      EXPECT_EQ(c.field_array("TIME")->value(0), 0.5 * i);
    }
  }
  EXPECT_TRUE(fs::exists(dir / "particles_000002.vtu"));
  EXPECT_EQ(read_vtu(dir / "bridges_000001.vtu").cell_types.size(), 19u);
  EXPECT_EQ(read_vtu(dir / "pan_000000.vtu").cell_types.size(), 2u);
  EXPECT_FALSE(has_hidden_files(dir));
  EXPECT_THROW(out.write_particles(scene.frame(1.0)), std::invalid_argument);  // same time
  EXPECT_FALSE(fs::exists(dir / "particles_000003.vtu"));
}

TEST(OutputSeries, BridgesOnlyWhenAsked) {
  const fs::path dir = fresh_dir();
  OutputSeries out(dir, false);
  EXPECT_EQ(out.bridges(), nullptr);
  EXPECT_FALSE(fs::exists(dir / "bridges.pvd"));
  EXPECT_THROW(out.write_pan(Mat3{}, {}, {}), std::logic_error);  // no mesh yet
  const Scene s(3);
  EXPECT_THROW(out.write_bridges(s.pos, s.pairs, {}, {}), std::logic_error);
}

// A fresh series in a folder that holds an earlier run's: its frames go (and its bridges.pvd
// when this run writes no bridges), so the folder never mixes two runs; other files stay.
TEST(OutputSeries, FreshSeriesRemoveAnEarlierRunsFrames) {
  const fs::path dir = fresh_dir();
  const Scene scene(5);
  {
    OutputSeries out(dir, true);
    out.set_pan_mesh(kPanVertices, kPanTriangles);
    write_frames(out, scene, {0.0, 0.5, 1.0, 1.5});
  }
  std::ofstream(dir / "notes.txt") << "mine";
  std::ofstream(dir / "particles_best.vtu") << "not a frame of ours";
  std::ofstream(dir / "particles_12.vtu") << "too few digits";
  OutputSeries out(dir, /*with_bridges=*/false);
  EXPECT_EQ(out.stale_files_removed(), 13u);  // 4 frames x 3 series + bridges.pvd
  out.set_pan_mesh(kPanVertices, kPanTriangles);
  write_frames(out, scene, {0.0});
  EXPECT_TRUE(fs::exists(dir / "particles_000000.vtu"));
  EXPECT_FALSE(fs::exists(dir / "particles_000001.vtu"));
  EXPECT_FALSE(fs::exists(dir / "pan_000003.vtu"));
  EXPECT_FALSE(fs::exists(dir / "bridges_000000.vtu"));
  EXPECT_FALSE(fs::exists(dir / "bridges.pvd"));
  EXPECT_TRUE(fs::exists(dir / "notes.txt"));
  EXPECT_TRUE(fs::exists(dir / "particles_best.vtu"));
  EXPECT_TRUE(fs::exists(dir / "particles_12.vtu"));
  EXPECT_EQ(PvdSeries::read(dir / "particles.pvd").size(), 1u);
}

TEST(OutputSeries, ResumeContinuesNumbering) {
  const fs::path dir = fresh_dir();
  const Scene scene(5);
  {
    OutputSeries out(dir, false);
    out.set_pan_mesh(kPanVertices, kPanTriangles);
    write_frames(out, scene, {0.0, 0.5, 1.0, 1.5});
  }
  OutputSeries out = OutputSeries::resume(dir, /*with_bridges=*/true, 0.5);
  out.set_pan_mesh(kPanVertices, kPanTriangles);
  EXPECT_EQ(out.particles().entries().size(), 2u);
  ASSERT_NE(out.bridges(), nullptr);
  EXPECT_EQ(out.bridges()->entries().size(), 0u);  // newly enabled: starts empty
  write_frames(out, scene, {0.75});
  const auto e = PvdSeries::read(dir / "particles.pvd");
  ASSERT_EQ(e.size(), 3u);
  EXPECT_EQ(e[2].time, 0.75);
  EXPECT_EQ(e[2].file, "particles_000002.vtu");  // the old frame 2 (t = 1) is overwritten
  EXPECT_EQ(read_vtu(dir / "particles_000002.vtu").field_array("TIME")->value(0), 0.75);
  EXPECT_FALSE(fs::exists(dir / "particles_000003.vtu"));  // the old t = 1.5: removed
  EXPECT_FALSE(fs::exists(dir / "pan_000003.vtu"));
  EXPECT_EQ(PvdSeries::read(dir / "pan.pvd").size(), 3u);
  EXPECT_EQ(PvdSeries::read(dir / "bridges.pvd")[0].file, "bridges_000000.vtu");
  EXPECT_THROW(OutputSeries::resume(fresh_dir(), false, 1.0), std::runtime_error);
}

TEST(CsvLog, HeaderRowsAndFlushPerRow) {
  const fs::path p = fresh_dir() / "log.csv";
  CsvLog log(p, {"time", "n_particles", "kinetic_energy"});
  EXPECT_EQ(slurp(p), "time,n_particles,kinetic_energy\n");
  log.row({0.1, 1000, 1.0 / 3.0});
  // Visible to another reader before the log is closed.
  EXPECT_EQ(slurp(p), "time,n_particles,kinetic_energy\n0.1,1000,0.3333333333333333\n");
  log.row({0.2, 1001, 2.5e-12});
  EXPECT_EQ(slurp(p),
            "time,n_particles,kinetic_energy\n0.1,1000,0.3333333333333333\n0.2,1001,2.5e-12\n");
  EXPECT_THROW(log.row({1.0}), std::invalid_argument);
  EXPECT_THROW(CsvLog(p.parent_path() / "nodir" / "x.csv", {"t"}), std::runtime_error);
  EXPECT_THROW(CsvLog(p.parent_path() / "y.csv", {"a,b"}), std::invalid_argument);
}

TEST(CsvLog, ResumeAppendsAfterRestartTime) {
  const fs::path p = fresh_dir() / "log.csv";
  {
    CsvLog log(p, {"time", "x"});
    for (int i = 0; i < 5; ++i) log.row({0.5 * i, 10.0 * i});
  }
  { std::ofstream(p, std::ios::app) << "2.5,2"; }  // a partial line from a killed run
  {
    CsvLog log = CsvLog::resume(p, {"time", "x"}, 1.0);
    log.row({1.25, -1});
  }
  EXPECT_EQ(slurp(p), "time,x\n0,0\n0.5,10\n1,20\n1.25,-1\n");
  EXPECT_THROW(CsvLog::resume(p, {"time", "y"}, 1.0), std::runtime_error);
  const fs::path q = p.parent_path() / "new.csv";
  CsvLog::resume(q, {"time"}, 3.0).row({4});
  EXPECT_EQ(slurp(q), "time\n4\n");
}
