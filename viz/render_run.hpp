// Rendering a run's frames to PNGs (and optionally a movie through ffmpeg).
#pragma once
#include <string>
#include <vector>

#include "viz/render.hpp"

namespace pellet::viz {

struct FrameSelection {
  enum Kind { Last, One, Range, All } kind = Last;
  long first = 0, last = 0;  // 0-based indices into the time-sorted PVD entries (Range: inclusive)
};

struct RenderRunOptions {
  RenderOptions render;
  FrameSelection frames;
  std::string out_dir = ".";
};

// Renders the selected frames of a run directory (or particles .pvd) to
// out_dir/<axis|oblique>_NNNNNN.png (NNNNNN = frame index) with the pan mesh of the same frame
// (same index when pan.pvd has as many entries, else nearest in time) and the bridges when
// present. Needs an X display (ensure_display()). Returns the PNG paths in frame order.
std::vector<std::string> render_run(const std::string& path, const RenderRunOptions& opt);

bool ffmpeg_available();
// Encodes the PNGs (in order) into `movie` (.mp4: H.264, or .gif) at `fps`. Throws with the
// package to install when ffmpeg is missing, or with ffmpeg's log when it fails.
void make_movie(const std::vector<std::string>& pngs, const std::string& movie, double fps = 10);

}  // namespace pellet::viz
