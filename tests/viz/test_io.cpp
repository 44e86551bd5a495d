// Reading series back: round trips through the VTK writer, a hand-written ASCII VTU, bad input.
#include <gtest/gtest.h>

#include <fstream>

#include "synthetic.hpp"
#include "viz/analysis_io.hpp"
#include "viz/plot.hpp"
#include "viz/series_io.hpp"

using namespace pellet;
using namespace pellet::viz;
using namespace pellet::viz::test;
namespace fs = std::filesystem;

namespace {
void write_text(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// Runs `fn`, expects std::runtime_error whose message contains every one of `parts`.
template <class F>
void expect_error(F fn, std::vector<std::string> parts) {
  try {
    fn();
    ADD_FAILURE() << "no error thrown";
  } catch (const std::runtime_error& e) {
    for (const auto& p : parts)
      EXPECT_NE(std::string(e.what()).find(p), std::string::npos)
          << "'" << p << "' not in: " << e.what();
  }
}

ParticleFrame sample_frame(double t) {
  ParticleFrame f = empty_frame(t);
  f.pan_phase = 0.25;
  add_tilt(f, 7, 0, 8e-3, {0.01, 0.02, 8e-3}, {0.1, 0.2, 0.3});
  add_tilt(f, 3000000000LL, 1, 4e-3, {-0.03, -0.05, 4e-3}, {-0.1, 0, 0});
  f.angular_velocity = {{1, 2, 3}, {4, 5, 6}};
  f.force = {{0, 0, -1}, {0, 0, -2}};
  f.coordination = {3, 4};
  f.bridges = {1, 2};
  return f;
}
// Particle k of `f` is particle i of `ref` in every array.
void expect_same_particle(const ParticleFrame& f, size_t k, const ParticleFrame& ref, size_t i) {
  EXPECT_EQ(f.position[k], ref.position[i]);
  EXPECT_EQ(f.velocity[k], ref.velocity[i]);
  EXPECT_EQ(f.angular_velocity[k], ref.angular_velocity[i]);
  EXPECT_EQ(f.force[k], ref.force[i]);
  EXPECT_EQ(f.radius[k], ref.radius[i]);
  EXPECT_EQ(f.id[k], ref.id[i]);
  EXPECT_EQ(f.size_class[k], ref.size_class[i]);
  EXPECT_EQ(f.coordination[k], ref.coordination[i]);
  EXPECT_EQ(f.bridges[k], ref.bridges[i]);
}
}  // namespace

TEST(SeriesIO, RoundTripThroughRunDirectory) {
  const std::string dir = scratch_dir("roundtrip");
  std::vector<ParticleFrame> frames = {sample_frame(0.5), sample_frame(0.25)};  // out of order
  frames[0].id[1] = 12;  // Int32 ids in write_run
  frames[1].id[1] = 12;
  write_run(dir, frames, {pan_mesh(kBeta, 0, kOrigin)});
  const RunSeries run = open_run(dir);
  ASSERT_EQ(run.particles.size(), 2u);
  ASSERT_EQ(run.pan.size(), 2u);
  EXPECT_TRUE(run.bridges.empty());
  EXPECT_DOUBLE_EQ(run.particles[0].time, 0.25);  // sorted by time
  EXPECT_EQ(fs::path(run.particles[0].file).filename(), "particles_000001.vtu");
  const ParticleFrame f = read_particle_frame(run.particles[0].file);
  const ParticleFrame& ref = frames[1];
  ASSERT_EQ(f.size(), 2u);
  EXPECT_DOUBLE_EQ(f.time, 0.25);
  EXPECT_TRUE(f.has_pan_pose);
  EXPECT_DOUBLE_EQ(f.pan_tilt, kBeta);
  EXPECT_DOUBLE_EQ(f.pan_phase, 0.25);
  EXPECT_EQ(f.pan_origin, kOrigin);
  for (size_t i = 0; i < 2; ++i) expect_same_particle(f, i, ref, i);
  const TriMesh m = read_pan_mesh(run.pan[0].file);
  EXPECT_EQ(m.triangles.size(), 3u * 48);
  EXPECT_EQ(m.points.size(), 1u + 2 * 48);
  // A .pvd path works as well as the directory.
  EXPECT_EQ(open_run(dir + "/particles.pvd").particles.size(), 2u);
}

TEST(SeriesIO, Int64Ids) {
  const std::string dir = scratch_dir("int64");
  const ParticleFrame ref = sample_frame(1);
  write_particle_vtu(ref, dir + "/p.vtu", true);
  const ParticleFrame f = read_particle_frame(dir + "/p.vtu");
  EXPECT_EQ(f.id[1], 3000000000LL);
}

// A series written before the simulator left parked particles out of its frames holds them
// 100 m below the pan (scene/diagnostics.cpp, park); reading leaves them out and counts them,
// with every array of the others kept in step.
TEST(SeriesIO, ParkedParticlesOfOlderSeriesAreLeftOut) {
  const std::string dir = scratch_dir("parked");
  ParticleFrame ref = sample_frame(1);
  add_tilt(ref, 9, 1, 4e-3, {0.02, 0.01, 4e-3}, {0.3, 0, 0});
  ref.position[1] = ref.pan_origin + Vec3{0, 0, -100.0 - 0.05 * 12};  // parked, id 12
  ref.velocity[1] = {};
  ref.angular_velocity.push_back({7, 8, 9});
  ref.force.push_back({0, 0, -3});
  ref.bridges[2] = 3;
  ref.wall = {1, 0, 3};  // touching the pan, parked, touching and held by a wall bridge
  write_particle_vtu(ref, dir + "/p.vtu", true);
  const ParticleFrame f = read_particle_frame(dir + "/p.vtu");
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f.parked_left_out, 1u);
  expect_same_particle(f, 0, ref, 0);
  expect_same_particle(f, 1, ref, 2);  // the third particle moved up to index 1
  EXPECT_EQ(f.radius.size(), 2u);
  EXPECT_EQ(f.bridges.size(), 2u);
  EXPECT_EQ(f.wall, (std::vector<int>{1, 3}));
}

// An ASCII VTU written by hand (not by VTK), as another writer might produce it.
TEST(SeriesIO, HandWrittenAsciiVtu) {
  const std::string dir = scratch_dir("ascii");
  write_text(dir + "/particles_000000.vtu", R"(<?xml version="1.0"?>
<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" header_type="UInt64">
  <UnstructuredGrid>
    <FieldData>
      <DataArray type="Float64" Name="TIME" NumberOfTuples="1" format="ascii">0.125</DataArray>
      <DataArray type="Float64" Name="pan_tilt" NumberOfTuples="1" format="ascii">0.8726646259971648</DataArray>
      <DataArray type="Float64" Name="pan_phase" NumberOfTuples="1" format="ascii">1.5</DataArray>
      <DataArray type="Float64" Name="pan_origin" NumberOfComponents="3" NumberOfTuples="1" format="ascii">0 0 0.2</DataArray>
    </FieldData>
    <Piece NumberOfPoints="2" NumberOfCells="0">
      <Points>
        <DataArray type="Float64" NumberOfComponents="3" format="ascii">0.01 0.02 0.03 -0.01 0 0.25</DataArray>
      </Points>
      <PointData>
        <DataArray type="Int64" Name="id" format="ascii">5 6</DataArray>
        <DataArray type="Float64" Name="radius" format="ascii">0.008 0.004</DataArray>
        <DataArray type="Int32" Name="size_class" format="ascii">0 1</DataArray>
        <DataArray type="Float64" Name="velocity" NumberOfComponents="3" format="ascii">1 0 0 0 2 0</DataArray>
      </PointData>
      <Cells>
        <DataArray type="Int64" Name="connectivity" format="ascii"></DataArray>
        <DataArray type="Int64" Name="offsets" format="ascii"></DataArray>
        <DataArray type="UInt8" Name="types" format="ascii"></DataArray>
      </Cells>
    </Piece>
  </UnstructuredGrid>
</VTKFile>
)");
  write_text(dir + "/particles.pvd", R"(<?xml version="1.0"?>
<VTKFile type="Collection" version="0.1">
  <Collection>
    <DataSet timestep="0.125" group="" part="0" file="particles_000000.vtu"/>
  </Collection>
</VTKFile>
)");
  const RunSeries run = open_run(dir);
  ASSERT_EQ(run.particles.size(), 1u);
  const ParticleFrame f = read_particle_frame(run.particles[0].file, 99);
  ASSERT_EQ(f.size(), 2u);
  EXPECT_DOUBLE_EQ(f.time, 0.125);
  EXPECT_DOUBLE_EQ(f.pan_tilt, 0.8726646259971648);
  EXPECT_DOUBLE_EQ(f.pan_phase, 1.5);
  EXPECT_EQ(f.pan_origin, (Vec3{0, 0, 0.2}));
  EXPECT_EQ(f.position[1], (Vec3{-0.01, 0, 0.25}));
  EXPECT_EQ(f.id[1], 6);
  EXPECT_EQ(f.size_class[1], 1);
  EXPECT_DOUBLE_EQ(f.radius[0], 0.008);
  EXPECT_EQ(f.velocity[1], (Vec3{0, 2, 0}));
  EXPECT_TRUE(f.coordination.empty());
  // The analysis runs on it: both particles are coarse.
  EXPECT_EQ(max_heights_of_run(dir).all.count, 2u);
}

// Entries in time order whatever the file's order; relative files resolved against the .pvd's
// directory, absolute ones kept.
TEST(SeriesIO, ReadPvdSortsByTimeAndResolvesFiles) {
  const std::string dir = scratch_dir("pvd_order");
  const std::string abs = (fs::path(dir) / "elsewhere" / "c.vtu").string();
  write_text(dir + "/s.pvd",
             "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\">\n"
             "<Collection>\n<DataSet timestep=\"0.5\" file=\"sub/b.vtu\"/>\n"
             "<DataSet timestep=\"0.25\" file=\"./a.vtu\"/>\n"
             "<DataSet timestep=\"1\" file=\"" +
                 abs +
                 "\"/>\n"
                 "</Collection>\n</VTKFile>\n");
  const std::vector<SeriesEntry> e = read_pvd(dir + "/s.pvd");
  ASSERT_EQ(e.size(), 3u);
  EXPECT_EQ(e[0].time, 0.25);
  EXPECT_EQ(e[0].file, (fs::path(dir) / "a.vtu").string());
  EXPECT_EQ(e[1].time, 0.5);
  EXPECT_EQ(e[1].file, (fs::path(dir) / "sub" / "b.vtu").string());
  EXPECT_EQ(e[2].file, abs);
}

TEST(SeriesIO, BadInputNamesFileAndArray) {
  const std::string dir = scratch_dir("bad");
  expect_error([&] { read_pvd(dir + "/nothere.pvd"); }, {"nothere.pvd", "no such file"});
  expect_error([&] { open_run(dir); }, {dir, "no particles.pvd"});
  write_text(dir + "/empty.pvd", "");
  expect_error([&] { read_pvd(dir + "/empty.pvd"); }, {"empty.pvd", "empty"});
  write_text(dir + "/broken.pvd", "<VTKFile type=\"Collection\"><Collection><DataSet ");
  expect_error([&] { read_pvd(dir + "/broken.pvd"); }, {"broken.pvd", "not valid XML"});
  write_text(dir + "/none.pvd", "<VTKFile type=\"Collection\"><Collection></Collection></VTKFile>");
  expect_error([&] { read_pvd(dir + "/none.pvd"); }, {"none.pvd", "lists no <DataSet>"});
  write_text(dir + "/wrong.pvd", "<VTKFile type=\"UnstructuredGrid\"></VTKFile>");
  expect_error([&] { read_pvd(dir + "/wrong.pvd"); }, {"wrong.pvd", "Collection"});
  write_text(
      dir + "/notime.pvd",
      "<VTKFile type=\"Collection\"><Collection><DataSet file=\"a.vtu\"/></Collection></VTKFile>");
  expect_error([&] { read_pvd(dir + "/notime.pvd"); }, {"notime.pvd", "timestep"});

  // A PVD that points at a missing VTU: the analysis names the VTU.
  write_text(dir + "/particles.pvd",
             "<VTKFile type=\"Collection\"><Collection><DataSet timestep=\"0\" "
             "file=\"particles_000000.vtu\"/>"
             "</Collection></VTKFile>");
  expect_error([&] { analyze_run(dir); }, {"particles_000000.vtu", "no such file"});
  write_text(dir + "/particles_000000.vtu", "this is not xml");
  expect_error([&] { analyze_run(dir); }, {"particles_000000.vtu", "not a readable VTU"});

  // Missing arrays.
  ParticleFrame f = sample_frame(0);
  f.radius.clear();
  write_particle_vtu(f, dir + "/particles_000000.vtu");
  expect_error([&] { analyze_run(dir); }, {"particles_000000.vtu", "missing point array 'radius'"});
  f = sample_frame(0);
  f.velocity.clear();
  write_particle_vtu(f, dir + "/particles_000000.vtu");
  expect_error([&] { analyze_run(dir); },
               {"particles_000000.vtu", "missing point array 'velocity'"});
  f = sample_frame(0);
  f.has_pan_pose = false;
  write_particle_vtu(f, dir + "/particles_000000.vtu");
  expect_error([&] { analyze_run(dir); },
               {"particles_000000.vtu", "missing field data 'pan_tilt'"});
}

// The paper's measurements are of the spinning pan: by default the analysis starts where the
// run's scene.cfg says the settling ends; --t-min (here opt.t_min) overrides it.
TEST(AnalysisIO, SkipsTheSettlingByDefault) {
  const std::string dir = scratch_dir("analysis_settle");
  std::vector<ParticleFrame> frames;
  for (int k = 0; k < 12; ++k) {
    ParticleFrame f = empty_frame(0.1 * k);
    add_tilt(f, 1, 0, 8e-3, {0.1, k < 5 ? 0.25 : 0.02 * k, 8e-3});  // highest while settling
    frames.push_back(f);
  }
  write_run(dir, frames, {pan_mesh(kBeta, 0, kOrigin)});
  EXPECT_EQ(analyze_run(dir).frames_used, 12u);                       // no scene.cfg: every frame
  std::ofstream(dir + "/scene.cfg") << "[run]\nsettle_time = 0.95\n"  // not the key
                                    << "[particles]\ndiameters = 0.016\nsettle_time = 0.45\n";
  const RunAnalysis r = analyze_run(dir);
  EXPECT_EQ(r.frames_used, 7u);  // t = 0.5 .. 1.1
  EXPECT_DOUBLE_EQ(r.t_min, 0.45);
  EXPECT_NE(r.t_min_from.find("scene.cfg"), std::string::npos) << r.t_min_from;
  // The highest point reached after settling, not during it.
  EXPECT_NEAR(r.heights.particles[0].max_height, 0.22 * std::sin(kBeta) + 8e-3 * std::cos(kBeta),
              1e-12);
  AnalysisOptions all;
  all.t_min = 0;
  EXPECT_EQ(analyze_run(dir, all).frames_used, 12u);
}

TEST(AnalysisIO, WritesTablesAndReport) {
  const std::string dir = scratch_dir("analysis");
  std::vector<ParticleFrame> frames;
  for (int k = 0; k < 12; ++k) {
    ParticleFrame f = empty_frame(0.1 * k);
    const double a = 2 * kPi * k / 12;
    add_tilt(f, 1, 0, 8e-3, {0.1 * std::cos(a), 0.1 * std::sin(a), 8e-3},
             {-0.3 * std::sin(a), 0.3 * std::cos(a), 0});
    add_tilt(f, 2, 1, 4e-3, {0.05 * std::cos(a), 0.05 * std::sin(a), 4e-3},
             {-0.15 * std::sin(a), 0.15 * std::cos(a), 0});
    add_tilt(f, 3, 3, 1e-3, {0.0, -0.1, 1e-3}, {0.01, 0, 0});
    frames.push_back(f);
  }
  write_run(dir + "/wet", frames, {pan_mesh(kBeta, 0, kOrigin)});
  frames.pop_back();
  write_run(dir + "/dry", frames);
  const RunAnalysis r = analyze_run(dir + "/wet");
  EXPECT_EQ(r.frames_used, 12u);
  EXPECT_NEAR(r.heights.particles[0].max_height, 0.1 * std::sin(kBeta) + 8e-3 * std::cos(kBeta),
              1e-12);
  EXPECT_EQ(analyze_run(dir + "/wet", {}, 5).frames_used, 3u);  // stride
  write_analysis(r, dir + "/out", "wet");
  for (const char* f :
       {"trajectories.csv", "max_heights.csv", "max_height_stats.csv", "velocity_class0.csv",
        "velocity_class3.csv", "segregation.csv", "summary.md"})
    EXPECT_TRUE(fs::exists(dir + "/out/" + std::string(f))) << f;
  std::ifstream stats(dir + "/out/max_height_stats.csv");
  std::string header, row;
  std::getline(stats, header);
  std::getline(stats, row);
  EXPECT_EQ(header, "group,count,mean_m,min_m,max_m,p50_m,p90_m,p95_m");
  EXPECT_EQ(row.rfind("coarse,2,", 0), 0u) << row;
  std::ifstream traj(dir + "/out/trajectories.csv");
  int lines = 0;
  for (std::string l; std::getline(traj, l);) ++lines;
  EXPECT_EQ(lines, 1 + 2 * 12);
  if (gnuplot_available()) {
    EXPECT_TRUE(fs::exists(dir + "/out/trajectories.png"));
    EXPECT_TRUE(fs::exists(dir + "/out/velocity_class1.png"));
    EXPECT_TRUE(fs::exists(dir + "/out/segregation_depth.png"));
  }
  write_report(dir + "/wet", dir + "/dry", dir + "/report", "wet", "dry");
  EXPECT_TRUE(fs::exists(dir + "/report/report.md"));
  EXPECT_TRUE(fs::exists(dir + "/report/report.html"));
  EXPECT_TRUE(fs::exists(dir + "/report/run_b/segregation.csv"));
  std::ifstream html(dir + "/report/report.html");
  const std::string text((std::istreambuf_iterator<char>(html)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("S_depth"), std::string::npos);
  if (gnuplot_available()) {
    EXPECT_NE(text.find("run_b/velocity_class0.png"), std::string::npos);
  }
}
