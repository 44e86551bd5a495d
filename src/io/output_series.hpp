// One output directory holding the run's time series:
//   particles.pvd + particles_000000.vtu, ...   (always)
//   pan.pvd       + pan_000000.vtu, ...         (the pan mesh in its pose)
//   bridges.pvd   + bridges_000000.vtu, ...     (only when bridges are enabled)
// Each series numbers its own frames 0, 1, 2, ... ; the time of a frame is field.time.
#pragma once
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "io/pvd_series.hpp"
#include "io/vtu_writer.hpp"

namespace pellet::io {

class OutputSeries {
 public:
  // Creates `dir` if needed and starts fresh series: old .pvd files are replaced, and the frame
  // files of an earlier run in `dir` (particles_NNNNNN.vtu, pan_..., bridges_..., and
  // bridges.pvd when this run writes no bridges) are removed, so the folder never mixes two
  // runs' frames (a file series opened by pattern in ParaView would show both). Other files
  // are left alone.
  OutputSeries(std::filesystem::path dir, bool with_bridges);
  // How many files of an earlier run the constructor removed.
  std::size_t stale_files_removed() const { return stale_removed_; }

  // Reopens the series in `dir` after a restart from t_resume (s): frames with time > t_resume
  // are dropped from the .pvd files, their files removed and their numbers reused. A missing
  // bridges.pvd (bridges newly enabled) starts empty; a missing particles.pvd or pan.pvd throws
  // std::runtime_error.
  static OutputSeries resume(std::filesystem::path dir, bool with_bridges, double t_resume);

  // The pan mesh in its body frame (m), copied once; needed before write_pan.
  void set_pan_mesh(std::vector<Vec3> vertices, std::vector<TriangleIndices> triangles);

  // Each writes the next frame of its series and returns the .vtu path written.
  std::filesystem::path write_particles(const ParticleArrays& frame);
  std::filesystem::path write_pan(const Mat3& body_to_world, const Vec3& origin,
                                  const FieldData& field);
  // Throws std::logic_error when bridges were not enabled.
  std::filesystem::path write_bridges(Span<Vec3> points, Span<SegmentIndices> segments,
                                      const std::vector<ScalarField>& cell_fields,
                                      const FieldData& field);

  const std::filesystem::path& dir() const { return dir_; }
  const PvdSeries& particles() const { return particles_; }
  const PvdSeries& pan() const { return pan_; }
  const PvdSeries* bridges() const { return bridges_ ? &*bridges_ : nullptr; }

  // "particles_000042.vtu" (six digits, more when needed).
  static std::string frame_file_name(const std::string& series, std::size_t index);

 private:
  OutputSeries(std::filesystem::path dir, PvdSeries particles, PvdSeries pan,
               std::optional<PvdSeries> bridges);

  std::filesystem::path dir_;
  PvdSeries particles_, pan_;
  std::optional<PvdSeries> bridges_;
  std::vector<Vec3> pan_vertices_;
  std::vector<TriangleIndices> pan_triangles_;
  std::size_t stale_removed_ = 0;
};

}  // namespace pellet::io
