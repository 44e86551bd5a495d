// Round trips of particle, mesh and bridge frames through VTK's own XML reader, the on-disk
// format (appended raw zlib), atomic writes and input validation.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#include "io/atomic_file.hpp"
#include "io/vtu_reader.hpp"
#include "io/vtu_writer.hpp"

namespace fs = std::filesystem;
using namespace pellet;
using namespace pellet::io;

namespace {

// An empty directory of the test's own under the build tree.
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

// Names in `d` other than `keep` (hidden temporaries included).
std::vector<std::string> other_entries(const fs::path& d, const std::vector<std::string>& keep) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(d)) {
    const std::string n = e.path().filename().string();
    if (std::find(keep.begin(), keep.end(), n) == keep.end()) out.push_back(n);
  }
  return out;
}

void expect_appended_zlib(const fs::path& p) {
  const std::string text = slurp(p);
  const std::string head = text.substr(0, text.find("<AppendedData"));
  EXPECT_NE(head.find("type=\"UnstructuredGrid\""), std::string::npos);
  EXPECT_NE(head.find("compressor=\"vtkZLibDataCompressor\""), std::string::npos);
  EXPECT_NE(head.find("header_type=\"UInt64\""), std::string::npos);
  EXPECT_NE(head.find("format=\"appended\""), std::string::npos);
  EXPECT_EQ(head.find("format=\"ascii\""), std::string::npos);
  EXPECT_EQ(head.find("format=\"binary\""), std::string::npos);
  EXPECT_NE(text.find("<AppendedData encoding=\"raw\">"), std::string::npos);
}

std::vector<double> random_doubles(std::mt19937_64& rng, std::size_t n) {
  std::uniform_real_distribution<double> u(-1e3, 1e3);
  std::vector<double> v(n);
  for (auto& x : v) x = u(rng) * std::pow(10.0, static_cast<int>(rng() % 20) - 10);
  return v;
}

std::vector<Vec3> random_vecs(std::mt19937_64& rng, std::size_t n) {
  const auto d = random_doubles(rng, 3 * n);
  std::vector<Vec3> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = {d[3 * i], d[3 * i + 1], d[3 * i + 2]};
  return v;
}

void expect_array(const VtuContents& c, const std::string& name, const std::string& type,
                  const std::vector<double>& want) {
  const VtuArray* a = c.point_array(name);
  ASSERT_NE(a, nullptr) << name;
  EXPECT_EQ(a->type, type) << name;
  EXPECT_EQ(a->components, 1) << name;
  ASSERT_EQ(a->tuples, want.size()) << name;
  for (std::size_t i = 0; i < want.size(); ++i) ASSERT_EQ(a->value(i), want[i]) << name << " " << i;
}

void expect_vectors(const std::vector<VtuArray>& arrays, const std::string& name,
                    const std::vector<Vec3>& want) {
  const VtuArray* a = nullptr;
  for (const auto& x : arrays)
    if (x.name == name) a = &x;
  ASSERT_NE(a, nullptr) << name;
  EXPECT_EQ(a->type, "Float64") << name;
  EXPECT_EQ(a->components, 3) << name;
  ASSERT_EQ(a->tuples, want.size()) << name;
  for (std::size_t i = 0; i < want.size(); ++i)
    for (int k = 0; k < 3; ++k) ASSERT_EQ(a->value(i, k), want[i][k]) << name << " " << i;
}

FieldData pan_field(double t) {
  FieldData f;
  f.time = t;
  f.add("pan_tilt", 0.7853981633974483).add("pan_phase", 12.345678901234567);
  f.add("pan_origin", Vec3{0.1, -0.2, 1.0 / 3.0});
  return f;
}

void expect_field(const VtuContents& c, const FieldData& f) {
  const VtuArray* t = c.field_array("TIME");
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->type, "Float64");
  ASSERT_EQ(t->tuples, 1u);
  EXPECT_EQ(t->value(0), f.time);
  for (const auto& [name, v] : f.scalars) {
    const VtuArray* a = c.field_array(name);
    ASSERT_NE(a, nullptr) << name;
    EXPECT_EQ(a->value(0), v) << name;
  }
  for (const auto& [name, v] : f.vectors) expect_vectors(c.field_data, name, {v});
}

}  // namespace

TEST(VtuParticles, RoundTripIsExact) {
  const fs::path dir = fresh_dir();
  std::mt19937_64 rng(42);
  const std::size_t n = 1013;
  const auto pos = random_vecs(rng, n), vel = random_vecs(rng, n), spin = random_vecs(rng, n),
             force = random_vecs(rng, n);
  const auto radius = random_doubles(rng, n), wetness = random_doubles(rng, n);
  std::vector<int64_t> id(n);
  std::vector<int32_t> size_class(n), coordination(n), bridges(n);
  for (std::size_t i = 0; i < n; ++i) {
    id[i] = (int64_t{1} << 40) + static_cast<int64_t>(rng() % 1000000);  // beyond 32 bits
    size_class[i] = static_cast<int32_t>(rng() % 5);
    coordination[i] = -static_cast<int32_t>(rng() % 100000);
    bridges[i] = static_cast<int32_t>(rng());
  }
  ParticleArrays f;
  f.n = n;
  f.positions = pos.data();
  f.add("id", id.data()).add("radius", radius.data()).add("wetness", wetness.data());
  f.add("size_class", size_class.data()).add("coordination", coordination.data());
  f.add("bridges", bridges.data());
  f.add("velocity", vel.data()).add("angular_velocity", spin.data()).add("force", force.data());
  f.field = pan_field(1.2345678901234567);

  const fs::path p = dir / "particles_000000.vtu";
  write_particles_vtu(p, f);
  EXPECT_TRUE(other_entries(dir, {"particles_000000.vtu"}).empty()) << "temporaries left behind";
  expect_appended_zlib(p);

  const VtuContents c = read_vtu(p);
  EXPECT_EQ(c.points_type, "Float64");
  ASSERT_EQ(c.points.size(), n);
  for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(c.points[i], pos[i]) << i;
  ASSERT_EQ(c.cell_types.size(), n);
  for (std::size_t i = 0; i < n; ++i) {
    ASSERT_EQ(c.cell_types[i], 1) << "VTK_VERTEX";
    ASSERT_EQ(c.offsets[i + 1] - c.offsets[i], 1);
    ASSERT_EQ(c.connectivity[c.offsets[i]], static_cast<int64_t>(i));
  }
  EXPECT_EQ(c.point_data.size(), 9u);
  const VtuArray* ids = c.point_array("id");
  ASSERT_NE(ids, nullptr);
  EXPECT_EQ(ids->type, "Int64");
  ASSERT_EQ(ids->integers.size(), n);
  for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(ids->integers[i], id[i]);
  expect_array(c, "radius", "Float64", radius);
  expect_array(c, "wetness", "Float64", wetness);
  expect_array(c, "size_class", "Int32", {size_class.begin(), size_class.end()});
  expect_array(c, "coordination", "Int32", {coordination.begin(), coordination.end()});
  expect_array(c, "bridges", "Int32", {bridges.begin(), bridges.end()});
  expect_vectors(c.point_data, "velocity", vel);
  expect_vectors(c.point_data, "angular_velocity", spin);
  expect_vectors(c.point_data, "force", force);
  expect_field(c, f.field);
}

TEST(VtuParticles, EmptyFrameAndInt32Ids) {
  const fs::path dir = fresh_dir();
  ParticleArrays f;  // no particles yet (before the feed starts)
  f.add("radius", static_cast<const double*>(nullptr));
  f.field.time = 0;
  write_particles_vtu(dir / "empty.vtu", f);
  const VtuContents c = read_vtu(dir / "empty.vtu");
  EXPECT_TRUE(c.points.empty());
  EXPECT_TRUE(c.cell_types.empty());
  ASSERT_NE(c.field_array("TIME"), nullptr);

  const std::vector<Vec3> pos{{0, 0, 0}, {1, 2, 3}};
  const std::vector<int32_t> id{7, 9};
  ParticleArrays g;
  g.n = 2;
  g.positions = pos.data();
  g.add("id", id.data());
  write_particles_vtu(dir / "two.vtu", g);
  expect_array(read_vtu(dir / "two.vtu"), "id", "Int32", {7, 9});
}

TEST(VtuParticles, RejectsInconsistentInputWithoutWriting) {
  const fs::path dir = fresh_dir();
  const std::vector<Vec3> pos(3);
  const std::vector<double> r(3, 1.0);
  ParticleArrays f;
  f.n = 3;
  f.positions = pos.data();
  f.add("radius", r.data()).add("radius", r.data());
  EXPECT_THROW(write_particles_vtu(dir / "dup.vtu", f), std::invalid_argument);
  f.scalars = {{"", r.data()}};
  EXPECT_THROW(write_particles_vtu(dir / "noname.vtu", f), std::invalid_argument);
  f.scalars = {{"radius", nullptr}};
  EXPECT_THROW(write_particles_vtu(dir / "null.vtu", f), std::invalid_argument);
  f.scalars.clear();
  f.field.add("TIME", 1.0);  // clashes with the time entry
  EXPECT_THROW(write_particles_vtu(dir / "time.vtu", f), std::invalid_argument);
  EXPECT_TRUE(other_entries(dir, {}).empty());
}

TEST(VtuMesh, PoseIsAppliedAndTrianglesKept) {
  const fs::path dir = fresh_dir();
  // A square of two triangles in the body frame.
  const std::vector<Vec3> v{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  const std::vector<TriangleIndices> tri{{0, 1, 2}, {0, 2, 3}};
  const Mat3 rot = Mat3::rotation({1, 0, 0}, 0.6) * Mat3::rotation({0, 0, 1}, 2.1);
  const Vec3 origin{0.5, -1, 2};
  const FieldData field = pan_field(3.5);
  write_mesh_vtu(dir / "pan.vtu", v, tri, rot, origin, field);
  expect_appended_zlib(dir / "pan.vtu");
  EXPECT_TRUE(other_entries(dir, {"pan.vtu"}).empty());

  const VtuContents c = read_vtu(dir / "pan.vtu");
  EXPECT_EQ(c.points_type, "Float64");
  ASSERT_EQ(c.points.size(), v.size());
  for (std::size_t i = 0; i < v.size(); ++i) EXPECT_EQ(c.points[i], origin + rot * v[i]);
  ASSERT_EQ(c.cell_types, (std::vector<int>{5, 5}));  // VTK_TRIANGLE
  EXPECT_EQ(c.offsets, (std::vector<int64_t>{0, 3, 6}));
  EXPECT_EQ(c.connectivity, (std::vector<int64_t>{0, 1, 2, 0, 2, 3}));
  expect_field(c, field);

  const std::vector<TriangleIndices> bad{{0, 1, 4}};
  EXPECT_THROW(write_mesh_vtu(dir / "bad.vtu", v, bad, rot, origin, field), std::invalid_argument);
  EXPECT_FALSE(fs::exists(dir / "bad.vtu"));
}

TEST(VtuLines, BridgesAsLineCellsWithCellFields) {
  const fs::path dir = fresh_dir();
  std::mt19937_64 rng(7);
  const auto centres = random_vecs(rng, 50);  // all particle centres, not copied
  const std::vector<SegmentIndices> pairs{{0, 1}, {3, 49}, {10, 11}, {11, 12}};
  const auto force = random_doubles(rng, pairs.size()), volume = random_doubles(rng, pairs.size()),
             gap = random_doubles(rng, pairs.size());
  const std::vector<ScalarField> fields{
      {"force", force.data()}, {"volume", volume.data()}, {"gap", gap.data()}};
  FieldData field;
  field.time = 0.25;
  write_lines_vtu(dir / "bridges.vtu", centres, pairs, fields, field);
  expect_appended_zlib(dir / "bridges.vtu");

  const VtuContents c = read_vtu(dir / "bridges.vtu");
  ASSERT_EQ(c.points.size(), centres.size());
  for (std::size_t i = 0; i < centres.size(); ++i) EXPECT_EQ(c.points[i], centres[i]);
  ASSERT_EQ(c.cell_types, (std::vector<int>(4, 3)));  // VTK_LINE
  EXPECT_EQ(c.connectivity, (std::vector<int64_t>{0, 1, 3, 49, 10, 11, 11, 12}));
  EXPECT_TRUE(c.point_data.empty());
  ASSERT_EQ(c.cell_data.size(), 3u);
  for (const auto& [name, want] :
       {std::pair{"force", &force}, {"volume", &volume}, {"gap", &gap}}) {
    const VtuArray* a = c.cell_array(name);
    ASSERT_NE(a, nullptr) << name;
    EXPECT_EQ(a->type, "Float64");
    ASSERT_EQ(a->tuples, pairs.size());
    for (std::size_t i = 0; i < pairs.size(); ++i) EXPECT_EQ(a->value(i), (*want)[i]) << name;
  }
  EXPECT_EQ(c.field_array("TIME")->value(0), 0.25);

  const std::vector<SegmentIndices> bad{{0, 50}};
  EXPECT_THROW(write_lines_vtu(dir / "bad.vtu", centres, bad, {}, field), std::invalid_argument);
  EXPECT_FALSE(fs::exists(dir / "bad.vtu"));
}

TEST(AtomicWrite, MissingDirectoryThrowsNamingThePath) {
  const fs::path dir = fresh_dir();
  const std::vector<Vec3> pos(2);
  ParticleArrays f;
  f.n = 2;
  f.positions = pos.data();
  const fs::path target = dir / "no_such_dir" / "particles_000000.vtu";
  try {
    write_particles_vtu(target, f);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(target.string()), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "no_such_dir"));
  EXPECT_TRUE(other_entries(dir, {}).empty());
}

TEST(AtomicWrite, ParentIsAFileThrows) {
  // Unwritable even for root: the "directory" is a regular file.
  const fs::path dir = fresh_dir();
  std::ofstream(dir / "plain_file") << "x";
  const fs::path target = dir / "plain_file" / "pan.vtu";
  try {
    write_text_atomically(target, "hello");
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(target.string()), std::string::npos) << e.what();
  }
  EXPECT_TRUE(other_entries(dir, {"plain_file"}).empty());
}

TEST(AtomicWrite, FailedRenameRemovesTemporary) {
  // The target is an existing, non-empty directory: the data is written, the rename fails.
  const fs::path dir = fresh_dir();
  fs::create_directories(dir / "busy.vtu" / "inside");
  const std::vector<Vec3> pos(4);
  ParticleArrays f;
  f.n = 4;
  f.positions = pos.data();
  try {
    write_particles_vtu(dir / "busy.vtu", f);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find((dir / "busy.vtu").string()), std::string::npos);
  }
  EXPECT_TRUE(other_entries(dir, {"busy.vtu"}).empty()) << "temporary left behind";
  EXPECT_TRUE(fs::is_directory(dir / "busy.vtu" / "inside"));
}

TEST(AtomicWrite, ReplacesExistingFileWhole) {
  const fs::path dir = fresh_dir();
  write_text_atomically(dir / "a.txt", std::string(100000, 'x'));
  write_text_atomically(dir / "a.txt", "short");
  EXPECT_EQ(slurp(dir / "a.txt"), "short");
  EXPECT_EQ(temp_path_for(dir / "a.txt"), dir / ".a.txt.tmp");
  EXPECT_TRUE(other_entries(dir, {"a.txt"}).empty());
}

TEST(AtomicWrite, StaleTemporariesOfAKilledWriterAreRemoved) {
  const fs::path dir = fresh_dir();
  write_text_atomically(dir / "frame_0001.vtu", "kept");
  std::ofstream(temp_path_for(dir / "frame_0002.vtu")) << "half written";
  std::ofstream(dir / ".hidden") << "not ours";
  std::ofstream(dir / "notes.tmp") << "not hidden: not ours";
  EXPECT_EQ(remove_stale_temporaries(dir), 1u);
  EXPECT_TRUE(other_entries(dir, {"frame_0001.vtu", ".hidden", "notes.tmp"}).empty());
  EXPECT_EQ(slurp(dir / "frame_0001.vtu"), "kept");
  EXPECT_EQ(remove_stale_temporaries(dir), 0u);
  EXPECT_EQ(remove_stale_temporaries(dir / "missing"), 0u);
}

TEST(VtuReader, MissingFileThrows) {
  const fs::path p = fresh_dir() / "nothing.vtu";
  EXPECT_THROW(read_vtu(p), std::runtime_error);
}
