// STL reading/writing, content-based format detection, validation messages, unit scale and the
// pellet-mesh command line. Data: tests/data/geometry (made by make_test_data.py there).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "geometry/mesh_generators.hpp"
#include "geometry/mesh_tool.hpp"
#include "geometry/stl.hpp"

namespace pellet {
namespace {

std::string data(const std::string& name) {
  return std::string(PELLET_TEST_DATA_DIR) + "/geometry/" + name;
}

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "pellet_geometry_" + name;
}

// Runs read_stl and returns the MeshError message ("" if it did not throw).
std::string read_error(const std::string& path) {
  try {
    read_stl(path);
  } catch (const MeshError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

void expect_same_mesh(const TriangleMesh& a, const TriangleMesh& b) {
  ASSERT_EQ(a.vertices.size(), b.vertices.size());
  ASSERT_EQ(a.triangles.size(), b.triangles.size());
  for (size_t i = 0; i < a.vertices.size(); ++i) EXPECT_EQ(a.vertices[i], b.vertices[i]) << i;
  for (size_t t = 0; t < a.triangles.size(); ++t) EXPECT_EQ(a.triangles[t], b.triangles[t]) << t;
}

TEST(Stl, AsciiAndBinaryOfTheSameMeshAreIdentical) {
  MeshReport ra, rb;
  const TriangleMesh a = read_stl(data("box_mm_ascii.stl"), 1.0, &ra);
  const TriangleMesh b = read_stl(data("box_mm_binary.stl"), 1.0, &rb);
  EXPECT_EQ(a.triangles.size(), 12u);
  EXPECT_EQ(a.vertices.size(), 8u);
  expect_same_mesh(a, b);
  EXPECT_EQ(ra.open_edges, 0u);
  EXPECT_TRUE(ra.warnings.empty());
  // The file's outward winding is reversed: a closed mesh holds particles inside.
  EXPECT_TRUE(ra.orientation_reversed);
  EXPECT_LT(signed_volume(a), 0);
  EXPECT_NEAR(signed_volume(a), -10.0 * 20 * 40, 1e-9);
}

TEST(Stl, FormatIsDetectedFromContentNotName) {
  const TriangleMesh ref = read_stl(data("box_mm_binary.stl"));
  // Binary whose 80-byte header starts with "solid".
  expect_same_mesh(read_stl(data("binary_solid_header.stl")), ref);
  // ASCII content in a file named .bin.
  expect_same_mesh(read_stl(data("ascii_named.bin")), ref);
}

TEST(Stl, WriteReadRoundTrip) {
  const TriangleMesh pan = make_pan(0.28, 0.07, 24, 3);
  const std::string pa = temp_path("rt_ascii.stl"), pb = temp_path("rt_binary.stl");
  write_stl_ascii(pan, pa);
  write_stl_binary(pan, pb);
  MeshReport report;
  const TriangleMesh a = read_stl(pa, 1.0, &report);
  expect_same_mesh(a, pan);  // ASCII keeps 17 digits: exact
  EXPECT_EQ(report.flipped_triangles, 0u);
  EXPECT_FALSE(report.orientation_reversed);
  const TriangleMesh b = read_stl(pb);  // float32: equal to 1e-7 relative
  ASSERT_EQ(b.triangles, pan.triangles);
  for (size_t i = 0; i < b.vertices.size(); ++i)
    EXPECT_LT(norm(b.vertices[i] - pan.vertices[i]), 1e-7 * 0.14) << i;
  std::remove(pa.c_str());
  std::remove(pb.c_str());
}

TEST(Stl, UnitScaleMillimetresToMetres) {
  const TriangleMesh m = read_stl(data("box_mm_binary.stl"), 0.001);
  const Aabb b = bounding_box(m);
  EXPECT_NEAR(b.hi.x - b.lo.x, 0.010, 1e-15);
  EXPECT_NEAR(b.hi.y - b.lo.y, 0.020, 1e-15);
  EXPECT_NEAR(b.hi.z - b.lo.z, 0.040, 1e-15);
  EXPECT_NEAR(surface_area(m), 2 * (0.01 * 0.02 + 0.01 * 0.04 + 0.02 * 0.04), 1e-15);
  try {
    read_stl(data("box_mm_binary.stl"), -1.0);
    ADD_FAILURE() << "negative scale accepted";
  } catch (const MeshError& e) {
    EXPECT_TRUE(contains(e.what(), "scale")) << e.what();
  }
}

TEST(StlErrors, MissingFile) {
  const std::string msg = read_error(data("no_such_file.stl"));
  EXPECT_TRUE(contains(msg, "no_such_file.stl")) << msg;
  EXPECT_TRUE(contains(msg, "cannot open")) << msg;
}

TEST(StlErrors, TruncatedBinary) {
  const std::string msg = read_error(data("truncated.stl"));
  EXPECT_TRUE(contains(msg, "truncated.stl")) << msg;
  EXPECT_TRUE(contains(msg, "truncated binary STL")) << msg;
  EXPECT_TRUE(contains(msg, "12 triangles")) << msg;
  EXPECT_TRUE(contains(msg, "ends in triangle 11")) << msg;
}

TEST(StlErrors, AsciiSyntaxErrorGivesLineNumber) {
  const std::string msg = read_error(data("syntax_error.stl"));
  EXPECT_TRUE(contains(msg, "syntax_error.stl:26:")) << msg;
  EXPECT_TRUE(contains(msg, "expected 'vertex', found 'vertx'")) << msg;
}

TEST(StlErrors, NanCoordinate) {
  std::string msg = read_error(data("nan_ascii.stl"));
  EXPECT_TRUE(contains(msg, "nan_ascii.stl:34:")) << msg;
  EXPECT_TRUE(contains(msg, "triangle 4")) << msg;
  EXPECT_TRUE(contains(msg, "NaN")) << msg;
  msg = read_error(data("nan_binary.stl"));
  EXPECT_TRUE(contains(msg, "nan_binary.stl")) << msg;
  EXPECT_TRUE(contains(msg, "triangle 5")) << msg;
  EXPECT_TRUE(contains(msg, "NaN")) << msg;
}

TEST(StlErrors, ZeroAreaTriangle) {
  const std::string msg = read_error(data("zero_area.stl"));
  EXPECT_TRUE(contains(msg, "zero_area.stl")) << msg;
  EXPECT_TRUE(contains(msg, "triangle 2 (line 16) has zero area")) << msg;
}

TEST(StlErrors, DuplicateTriangle) {
  const std::string msg = read_error(data("duplicate.stl"));
  EXPECT_TRUE(contains(msg, "duplicate.stl")) << msg;
  EXPECT_TRUE(contains(msg, "triangle 12 (line 86) duplicates triangle 5 (line 37)")) << msg;
}

TEST(StlErrors, EmptyAndNotStl) {
  std::string msg = read_error(data("empty.stl"));
  EXPECT_TRUE(contains(msg, "empty.stl: mesh has no triangles")) << msg;
  msg = read_error(data("not_stl.stl"));
  EXPECT_TRUE(contains(msg, "not_stl.stl: not an STL file")) << msg;
}

TEST(StlValidation, InconsistentWindingIsFixedAndCounted) {
  MeshReport report;
  const TriangleMesh m = read_stl(data("flipped.stl"), 1.0, &report);
  EXPECT_EQ(report.flipped_triangles, 2u);
  ASSERT_FALSE(report.warnings.empty());
  EXPECT_TRUE(contains(report.warnings[0], "2 triangle(s) had a winding inconsistent"))
      << report.warnings[0];
  // Same triangles and orientation as the clean file.
  const TriangleMesh ref = read_stl(data("box_mm_ascii.stl"));
  EXPECT_NEAR(signed_volume(m), signed_volume(ref), 1e-9);
  for (size_t t = 0; t < m.triangles.size(); ++t)
    EXPECT_LT(norm(triangle_normal(m, t) - triangle_normal(ref, t)), 1e-15) << t;
}

TEST(StlValidation, OpenEdgesAreWarned) {
  MeshReport report;
  const TriangleMesh m = read_stl(data("open_box.stl"), 1.0, &report);
  EXPECT_EQ(report.open_edges, 4u);
  EXPECT_EQ(report.nonmanifold_edges, 0u);
  ASSERT_EQ(report.warnings.size(), 1u);
  EXPECT_TRUE(contains(report.warnings[0], "open_box.stl: 4 open edge(s)"));
  EXPECT_TRUE(contains(report.warnings[0], "particles can leave"));
  const auto loops = open_edge_loops(m);
  ASSERT_EQ(loops.size(), 1u);
  EXPECT_EQ(loops[0].vertex_count, 4u);
  EXPECT_FALSE(loops[0].circular) << "a rectangle's corners are concyclic, but 4 is too few";
  EXPECT_NEAR(loops[0].radius, std::sqrt(5.0 * 5 + 10 * 10), 1e-12);
  // Open box without its top (z = 40): normals point into it, towards the box centre.
  for (size_t t = 0; t < m.triangles.size(); ++t) {
    const auto& tri = m.triangles[t];
    const Vec3 centroid = (m.vertices[tri[0]] + m.vertices[tri[1]] + m.vertices[tri[2]]) / 3;
    EXPECT_GT(dot(triangle_normal(m, t), Vec3{5, 10, 20} - centroid), 0) << t;
  }
}

TEST(StlValidation, NonManifoldEdgesAreWarned) {
  MeshReport report;
  read_stl(data("nonmanifold.stl"), 1.0, &report);
  EXPECT_EQ(report.nonmanifold_edges, 1u);
  EXPECT_EQ(report.open_edges, 6u);
  bool found = false;
  for (const auto& w : report.warnings)
    found = found || (contains(w, "1 non-manifold edge(s)") && contains(w, "ambiguous"));
  EXPECT_TRUE(found);
}

TEST(MeshTool, GeneratesAndReports) {
  const std::string path = temp_path("tool_pan.stl");
  std::ostringstream out, err;
  EXPECT_EQ(pellet_mesh_main({"pan", "--diameter", "0.28", "--rim-height", "0.07", "--segments",
                              "32", "--rings", "4", "--out", path},
                             out, err),
            0)
      << err.str();
  EXPECT_TRUE(contains(out.str(), "wrote " + path)) << out.str();
  std::ostringstream info, err2;
  EXPECT_EQ(pellet_mesh_main({"info", path}, info, err2), 0) << err2.str();
  EXPECT_TRUE(contains(info.str(), "open edge loops: 1")) << info.str();
  EXPECT_TRUE(contains(info.str(), "32 vertices")) << info.str();
  EXPECT_TRUE(contains(info.str(), "circular")) << info.str();
  std::remove(path.c_str());
}

TEST(MeshTool, BadInputGivesMessageAndNonZeroExit) {
  std::ostringstream out, err;
  EXPECT_EQ(pellet_mesh_main({"pan", "--diameter", "-1", "--rim-height", "0.07", "--segments", "32",
                              "--rings", "4", "--out", temp_path("x.stl")},
                             out, err),
            1);
  EXPECT_TRUE(contains(err.str(), "pan diameter must be > 0")) << err.str();
  err.str("");
  EXPECT_EQ(pellet_mesh_main({"pan", "--diameter", "abc", "--rim-height", "0.07", "--segments",
                              "32", "--rings", "4", "--out", temp_path("x.stl")},
                             out, err),
            2);
  EXPECT_TRUE(contains(err.str(), "'abc' is not a number")) << err.str();
  err.str("");
  EXPECT_EQ(pellet_mesh_main({"pan", "--segmnts", "3"}, out, err), 2);
  EXPECT_TRUE(contains(err.str(), "unknown option --segmnts")) << err.str();
  err.str("");
  EXPECT_EQ(pellet_mesh_main({"plate", "--size", "0.1", "--divisions", "2"}, out, err), 2);
  EXPECT_TRUE(contains(err.str(), "missing option --out")) << err.str();
  err.str("");
  EXPECT_EQ(pellet_mesh_main({"info", data("truncated.stl")}, out, err), 1);
  EXPECT_TRUE(contains(err.str(), "truncated.stl: truncated binary STL")) << err.str();
  err.str("");
  EXPECT_EQ(pellet_mesh_main({"frobnicate"}, out, err), 2);
  EXPECT_TRUE(contains(err.str(), "unknown command 'frobnicate'")) << err.str();
  EXPECT_EQ(pellet_mesh_main({}, out, err), 2);
}

}  // namespace
}  // namespace pellet

namespace pellet {
namespace {
std::string file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}
void write_text(const std::string& path, const std::string& s) {
  std::ofstream(path, std::ios::binary) << s;
}
}  // namespace

// Files written by other tools: a UTF-8 byte-order mark before "solid", and old-Mac lone-CR line
// ends, read as the same mesh as the plain ASCII file; CR LF too.
TEST(Stl, ByteOrderMarkAndCarriageReturnLineEnds) {
  const std::string plain = file_text(data("box_mm_ascii.stl"));
  const TriangleMesh ref = read_stl(data("box_mm_ascii.stl"));
  const std::string bom = temp_path("bom.stl");
  write_text(bom, "\xEF\xBB\xBF" + plain);
  MeshReport r;
  expect_same_mesh(read_stl(bom, 1.0, &r), ref);
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_TRUE(contains(r.warnings.front(), "byte-order mark")) << r.warnings.front();
  std::string cr = plain, crlf;
  for (char& c : cr)
    if (c == '\n') c = '\r';
  for (char c : plain) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  write_text(temp_path("cr.stl"), cr);
  write_text(temp_path("crlf.stl"), crlf);
  expect_same_mesh(read_stl(temp_path("cr.stl")), ref);
  expect_same_mesh(read_stl(temp_path("crlf.stl")), ref);
  // Line numbers of messages count lone CRs as line ends: break the 3rd line's keyword.
  std::string bad = cr;
  const size_t at = bad.find("outer");
  bad.replace(at, 5, "outre");
  write_text(temp_path("cr_bad.stl"), bad);
  const std::string msg = read_error(temp_path("cr_bad.stl"));
  EXPECT_TRUE(contains(msg, "cr_bad.stl:3:")) << msg;
}

// A coordinate of 3e38 (finite in float32) is refused by name, not taken to a "zero area".
TEST(StlErrors, HugeCoordinateNamesTheVertexAndTheScale) {
  std::string text = file_text(data("box_mm_ascii.stl"));
  const size_t v = text.find("vertex");
  const size_t end = text.find('\n', v);
  text.replace(v, end - v, "vertex 3e38 0 0");
  write_text(temp_path("huge.stl"), text);
  const std::string msg = read_error(temp_path("huge.stl"));
  EXPECT_TRUE(contains(msg, "huge.stl:")) << msg;
  EXPECT_TRUE(contains(msg, "triangle 0: vertex 0")) << msg;
  EXPECT_TRUE(contains(msg, "3e+38")) << msg;
  EXPECT_TRUE(contains(msg, "pan.mesh_scale")) << msg;
  EXPECT_FALSE(contains(msg, "zero area")) << msg;
  // The same file in micrometres read at scale 1e-6 is within range.
  EXPECT_NO_THROW(read_stl(data("box_mm_ascii.stl"), 1e-6));
}
}  // namespace pellet
