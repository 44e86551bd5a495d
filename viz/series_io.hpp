// A run's series as viz's in-memory frames (viz/frame.hpp): reading the simulator's output back
// (PVD collections of XML VTU files), and writing synthetic series of the same layout (tests,
// examples). The files are read and written by pellet_io (io::PvdSeries, io::read_vtu,
// io::write_particles_vtu, io::write_mesh_vtu); the array names are io/frame_schema.hpp's.
// Every reading error is a std::runtime_error whose message names the file and, where it
// applies, the missing array.
#pragma once
#include <string>
#include <vector>

#include "viz/frame.hpp"

namespace pellet::viz {

// Parses a ParaView collection (<VTKFile type="Collection"><Collection><DataSet timestep= file=/>)
// with io::PvdSeries::read. Relative `file` attributes are resolved against the PVD's directory.
// Entries are sorted by time. Throws when the file is missing or empty, is not valid XML / not a
// collection, or lists no data set.
std::vector<SeriesEntry> read_pvd(const std::string& pvd_path);

// `path` is a run directory (holding particles.pvd) or a particles .pvd file. pan.pvd and
// bridges.pvd next to it are read when present.
RunSeries open_run(const std::string& path);

// Reads one particle VTU (io::read_vtu). Required: points and point array `radius`; all others
// optional (see ParticleFrame). `fallback_time` is used when field data TIME is absent.
ParticleFrame read_particle_frame(const std::string& vtu_path, double fallback_time = 0);

// Pan mesh (triangles; polygons are fanned) and bridge lines.
TriMesh read_pan_mesh(const std::string& vtu_path);
LineSet read_lines(const std::string& vtu_path);

// Throw "<source>: missing point array '<name>'" unless the frame has it.
void require_arrays(const ParticleFrame& f, const std::vector<std::string>& names);

// Writers, through io's (the simulator's file format, written atomically). `id_int64` chooses
// the id array type (else Int32). Arrays that are empty in the frame are not written (lets tests
// drop arrays); one of another length than the positions throws std::runtime_error naming the
// file and the array. A failed write throws std::runtime_error naming the file; a triangle with
// a vertex index out of range, std::invalid_argument.
void write_particle_vtu(const ParticleFrame& f, const std::string& path, bool id_int64 = false);
void write_pan_vtu(const TriMesh& mesh, const std::string& path, double time = 0);

// Writes dir/particles.pvd + particles_NNNNNN.vtu (and pan.pvd + pan_NNNNNN.vtu when `pan` has one
// mesh per frame, or a single mesh reused for all frames). Frame k is file number k; the .pvd
// lists them in time order (io::PvdSeries), so the frames' times must differ
// (std::invalid_argument otherwise).
void write_run(const std::string& dir, const std::vector<ParticleFrame>& frames,
               const std::vector<TriMesh>& pan = {});

}  // namespace pellet::viz
