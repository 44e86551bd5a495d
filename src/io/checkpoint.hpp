// Checkpoints: the complete dynamic state of a System in one versioned binary file, so that a
// run resumed from it is bit-identical to the uninterrupted run, given the same executable (the
// thread count may differ: the stepper's results do not depend on it).
//
// Saved: every particle array, clock (time, step), dt, gravity, reorder_every, the stepper's
// scratch that carries over between steps (primed, partner_share; the file keeps empty
// kick_v/kick_w slots), the neighbour list with its history and build bookkeeping, the wall
// history, the wall candidate bookkeeping, StageTimes, and CheckpointMeta. Not saved (they come
// from the scene and are only verified): the walls' geometry and motion, the contact table's
// dimensions.
// Layout and error behaviour: io/README.md, "Checkpoints".
#pragma once
#include <cstdint>
#include <string>

#include "core/system.hpp"

namespace pellet::io {

// Run bookkeeping outside the System, restored together with it. A new field goes at the end of
// the META section in checkpoint.cpp, with a format version bump.
struct CheckpointMeta {
  std::string scene_text;           // effective scene configuration, verbatim
  uint64_t frames_written = 0;      // output frames written so far
  double next_frame_time = 0;       // (s)
  double next_checkpoint_time = 0;  // (s)
};

// Writes the state of `s` to `path` atomically (temp file + rename). Throws std::runtime_error
// naming `path` on failure (the previous file, if any, is then left untouched).
void save_checkpoint(const std::string& path, const System& s, const CheckpointMeta& meta);

// Restores the dynamic state saved by save_checkpoint into `s`, which must already hold the
// scene's walls and contact table. Throws std::runtime_error naming `path` when the file is
// missing, is not a checkpoint, has an unsupported version or byte order, is truncated or
// corrupted (checksum), or does not fit the scene (wall count, wall geometry or motion, mesh
// triangle count, contact table size, the lists' skin and reach as configured by the scene). On
// error `s` and `meta` are left unchanged. Contact parameters are not compared: compare
// meta.scene_text with the scene if that matters.
void load_checkpoint(const std::string& path, System& s, CheckpointMeta& meta);

// A checkpoint's particles with its clock and the motion and triangle count of each mesh wall,
// from any scene, for starting another scene from its bed (scene key particles.bed; the bench's
// --bed). Its file and structure are checked as load_checkpoint checks them, not its fit to a
// scene; the contact history is not kept. Throws std::runtime_error naming `path` as
// load_checkpoint does.
struct CheckpointBed {
  ParticleStore particles;
  double time = 0;  // s
  struct Mesh {
    PanMotion motion;
    uint64_t triangles = 0;
  };
  std::vector<Mesh> meshes;
};
CheckpointBed load_checkpoint_bed(const std::string& path);

// The effective scene text a checkpoint was saved with (CheckpointMeta::scene_text), its file
// checked as load_checkpoint checks it. Throws std::runtime_error naming `path`.
std::string checkpoint_scene_text(const std::string& path);

// The step a checkpoint was saved at (its file checked as load_checkpoint checks it), e.g. to
// set the scene's pan in motion or at rest before loading it. Throws std::runtime_error naming
// `path`.
uint64_t checkpoint_step(const std::string& path);

}  // namespace pellet::io
