// VTK XML unstructured-grid (.vtu) frames: particles, the pan mesh, liquid bridges.
// Engine-agnostic: every writer takes non-owning views of the caller's arrays; the views must
// stay valid until the call returns and are never modified. Files are binary, appended, zlib
// compressed (raw, not base64), 64-bit headers, Float64 points; each is written atomically
// (see io/atomic_file.hpp). Errors: std::invalid_argument for inconsistent input (before any
// file is touched), std::runtime_error naming the file for I/O failures.
// VTK stays inside the .cpp files.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "geometry/vec3.hpp"

namespace pellet::io {

// Non-owning view of a contiguous array (C++17 stand-in for std::span<const T>).
template <class T>
struct Span {
  const T* data = nullptr;
  std::size_t size = 0;
  constexpr Span() = default;
  constexpr Span(const T* d, std::size_t n) : data(d), size(n) {}
  Span(const std::vector<T>& v) : data(v.data()), size(v.size()) {}  // NOLINT: implicit on purpose
  template <std::size_t N>
  constexpr Span(const std::array<T, N>& a) : data(a.data()), size(N) {}  // NOLINT
  const T* begin() const { return data; }
  const T* end() const { return data + size; }
  const T& operator[](std::size_t i) const { return data[i]; }
};

// A named per-point (or per-cell) array: `data` points to one value per point (cell).
template <class T>
struct NamedArray {
  std::string name;
  const T* data = nullptr;
};
using ScalarField = NamedArray<double>;  // Float64, 1 component
using VectorField = NamedArray<Vec3>;    // Float64, 3 components (Vec3 is 3 packed doubles)
using Int32Field = NamedArray<int32_t>;  // Int32, 1 component
using Int64Field = NamedArray<int64_t>;  // Int64, 1 component

// Per-file metadata (VTK field data, one tuple per array). `time` is written as "TIME" (s);
// the others under their own names, e.g. scalars "pan_tilt", "pan_phase" (rad), vector
// "pan_origin" (m). Owns its (few) values.
struct FieldData {
  double time = 0;
  std::vector<std::pair<std::string, double>> scalars;
  std::vector<std::pair<std::string, Vec3>> vectors;

  FieldData& add(std::string name, double v) {
    scalars.emplace_back(std::move(name), v);
    return *this;
  }
  FieldData& add(std::string name, const Vec3& v) {
    vectors.emplace_back(std::move(name), v);
    return *this;
  }
};

// The arrays of one particle frame, as non-owning views, for writing: n points at `positions`
// (m) with per-point arrays (names and units: io/frame_schema.hpp). Positions and all
// Float64/Int32/Int64 arrays are handed to VTK without copying; only the vertex cells
// (connectivity, offsets, types) are generated. Expected engine arrays: id (Int64 or Int32),
// radius (m; the glyph scale), size_class (Int32), velocity (m/s), angular_velocity (rad/s),
// force (N), coordination (Int32), bridges (Int32), wall (Int32). (The owning, in-memory frame
// a reader fills is viz::ParticleFrame, viz/frame.hpp.)
struct ParticleArrays {
  std::size_t n = 0;
  const Vec3* positions = nullptr;
  std::vector<ScalarField> scalars;
  std::vector<VectorField> vectors;
  std::vector<Int32Field> int32s;
  std::vector<Int64Field> int64s;
  FieldData field;

  ParticleArrays& add(std::string name, const double* d) {
    scalars.push_back({std::move(name), d});
    return *this;
  }
  ParticleArrays& add(std::string name, const Vec3* d) {
    vectors.push_back({std::move(name), d});
    return *this;
  }
  ParticleArrays& add(std::string name, const int32_t* d) {
    int32s.push_back({std::move(name), d});
    return *this;
  }
  ParticleArrays& add(std::string name, const int64_t* d) {
    int64s.push_back({std::move(name), d});
    return *this;
  }
};

using TriangleIndices = std::array<uint32_t, 3>;  // vertex indices
using SegmentIndices = std::array<uint32_t, 2>;   // point indices

// Particles as VTK_VERTEX cells (one per point) with the frame's arrays as point data.
void write_particles_vtu(const std::filesystem::path& path, const ParticleArrays& frame);

// The pan mesh in its current pose: body-frame `vertices` (m) are written as
// origin + body_to_world * v; `triangles` become VTK_TRIANGLE cells.
void write_mesh_vtu(const std::filesystem::path& path, Span<Vec3> vertices,
                    Span<TriangleIndices> triangles, const Mat3& body_to_world, const Vec3& origin,
                    const FieldData& field);

// Liquid bridges as VTK_LINE cells between `points` (m). Either pass all particle centres and
// the bridged pairs' particle indices (no copy), or a compact list of the bridged centres.
// Each cell field holds one value per segment (e.g. force (N), volume (m^3), gap (m)).
void write_lines_vtu(const std::filesystem::path& path, Span<Vec3> points,
                     Span<SegmentIndices> segments, const std::vector<ScalarField>& cell_fields,
                     const FieldData& field);

}  // namespace pellet::io
