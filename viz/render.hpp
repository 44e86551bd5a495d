// Offscreen snapshots of a frame: spheres at their true radii (instanced glyphs), coloured by size
// like the paper (16 mm green, 8 mm pink, finer classes in greys), the pan mesh translucent in its
// pose of that frame, bridges as lines, a time stamp. VTK stays in render.cpp; call
// ensure_display() (display.hpp) before rendering.
#pragma once
#include <array>
#include <string>
#include <vector>

#include "viz/frame.hpp"

namespace pellet::viz {

enum class CameraKind {
  Axis,     // along the pan axis, looking into the pan, parallel projection; image right = +x_tilt,
            // image up = +y_tilt (up-slope): the paper's view
  Oblique,  // perspective view from above and to the side of the pan
};

// A camera in plain numbers (world frame, m). parallel: parallel_scale = half the image height in
// m. Otherwise view_angle_deg is the vertical view angle.
struct CameraSetup {
  Vec3 position, focal_point, view_up;
  bool parallel = true;
  double parallel_scale = 0.15;
  double view_angle_deg = 30;
};

struct RenderOptions {
  int width = 1024, height = 1024;  // pixels
  CameraKind camera = CameraKind::Axis;
  double pan_opacity = 0.25;
  bool show_time = true, show_legend = true;
  std::string caption;        // written before the time stamp, e.g. "wet"
  int sphere_resolution = 0;  // theta resolution of the sphere meshes; 0 = by on-screen size
};

struct Rgb {
  unsigned char r, g, b;
};

// Colour by diameter d = 2 r: d >= 12 mm green, 6 mm <= d < 12 mm pink, below: greys, lighter for
// smaller (4 mm, 2 mm, 1 mm classes -> 90, 140, 190).
Rgb particle_colour(double radius);

// The camera render_frame uses: pan pose from the frame's field data (identity when absent); extent
// from the pan mesh when given, else from the particles.
CameraSetup camera_for(const ParticleFrame& f, const TriMesh* pan, CameraKind kind, int width,
                       int height);

// Pixel of world point p for that camera: x from the left edge, y from the top row (PNG order),
// pixel centres at integer + 0.5.
std::array<double, 2> project_to_pixel(const CameraSetup& cam, int width, int height,
                                       const Vec3& p);

// Renders one PNG. `pan` and `bridges` may be null. Throws std::runtime_error on failure.
void render_frame(const ParticleFrame& f, const TriMesh* pan, const LineSet* bridges,
                  const RenderOptions& opt, const std::string& png_path);

// RGB pixels of a PNG, row 0 = top. Throws naming the file when it cannot be read.
struct RgbImage {
  int width = 0, height = 0;
  std::vector<unsigned char> rgb;  // 3 bytes per pixel
  Rgb at(int x, int y) const {
    const size_t k = 3 * (static_cast<size_t>(y) * width + x);
    return {rgb[k], rgb[k + 1], rgb[k + 2]};
  }
};
RgbImage read_png(const std::string& path);
// Writes an RGB image as PNG (through a temporary file: no partial PNG is left on failure).
void write_png(const RgbImage& image, const std::string& path);
// The PNGs laid out in a grid, rows[r][c] at row r, column c, on white, each cell as large as the
// largest image; written to `path`.
void tile_pngs(const std::vector<std::vector<std::string>>& rows, const std::string& path);

}  // namespace pellet::viz
