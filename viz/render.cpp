#include "viz/render.hpp"

#include <vtkActor.h>
#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkDoubleArray.h>
#include <vtkGlyph3DMapper.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>
#include <vtkPNGWriter.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSphereSource.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowToImageFilter.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <stdexcept>

#include "geometry/pan_motion.hpp"
#include "viz/display.hpp"

namespace pellet::viz {

namespace {
// Writes through a temporary file, so that a failed write leaves no partial PNG at `path`.
void save_png(vtkImageData* image, const std::string& path) {
  vtkNew<vtkPNGWriter> writer;
  const std::string tmp = path + ".tmp.png";
  writer->SetFileName(tmp.c_str());
  writer->SetInputData(image);
  writer->Write();
  std::error_code ec;
  if (writer->GetErrorCode() != 0 || !std::filesystem::exists(tmp, ec))
    throw std::runtime_error("cannot write " + path);
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw std::runtime_error("cannot write " + path + ": " + ec.message());
}

constexpr double kPi = 3.14159265358979323846;

vtkSmartPointer<vtkPoints> to_points(const std::vector<Vec3>& p) {
  auto pts = vtkSmartPointer<vtkPoints>::New();
  pts->SetDataTypeToDouble();
  pts->SetNumberOfPoints(static_cast<vtkIdType>(p.size()));
  for (size_t i = 0; i < p.size(); ++i)
    pts->SetPoint(static_cast<vtkIdType>(i), p[i].x, p[i].y, p[i].z);
  return pts;
}

struct Basis {
  Vec3 dir, right, up;  // direction of projection, image right, image up
};

Basis basis_of(const CameraSetup& c) {
  Basis b;
  b.dir = normalized(c.focal_point - c.position);
  b.right = normalized(cross(b.dir, c.view_up));
  b.up = cross(b.right, b.dir);
  return b;
}
}  // namespace

Rgb particle_colour(double radius) {
  const double d = 2 * radius;
  if (d >= 12e-3) return {40, 170, 60};     // 16 mm: green
  if (d >= 6e-3) return {255, 100, 190};    // 8 mm: pink
  if (d >= 3e-3) return {90, 90, 90};       // 4 mm
  if (d >= 1.5e-3) return {140, 140, 140};  // 2 mm
  return {190, 190, 190};                   // 1 mm and finer
}

CameraSetup camera_for(const ParticleFrame& f, const TriMesh* pan, CameraKind kind, int width,
                       int height) {
  const double tilt = f.has_pan_pose ? f.pan_tilt : 0.0;
  const Vec3 origin = f.has_pan_pose ? f.pan_origin : Vec3{0, 0, 0};
  const Mat3 r = tilt_rotation(tilt), rt = r.transposed();
  const Vec3 axis = r * Vec3{0, 0, 1}, upslope = r * Vec3{0, 1, 0};
  // Extent in the tilted frame: radius about the axis and height above the bottom.
  double rad = 0, top = 0;
  if (pan && !pan->points.empty()) {
    for (const Vec3& p : pan->points) {
      const Vec3 q = rt * (p - origin);
      rad = std::max(rad, std::hypot(q.x, q.y));
      top = std::max(top, q.z);
    }
  } else {
    for (size_t i = 0; i < f.size(); ++i) {
      const Vec3 q = rt * (f.position[i] - origin);
      const double ri = i < f.radius.size() ? f.radius[i] : 0;
      rad = std::max(rad, std::hypot(q.x, q.y) + ri);
      top = std::max(top, q.z + ri);
    }
  }
  if (!(rad > 0)) rad = 0.15;
  CameraSetup c;
  c.focal_point = origin + 0.5 * top * axis;
  if (kind == CameraKind::Axis) {
    c.parallel = true;
    c.position = c.focal_point + (5 * rad + top) * axis;
    c.view_up = upslope;
    c.parallel_scale = 1.05 * rad * std::max(1.0, static_cast<double>(height) / width);
  } else {
    c.parallel = false;
    c.view_angle_deg = 30;
    const Vec3 side = Mat3::rotation({0, 0, 1}, 35 * kPi / 180) * axis;
    const Vec3 dir = normalized(side + Vec3{0, 0, 0.5});
    const double bound = std::hypot(rad, 0.5 * top);
    const double aspect = std::max(1.0, static_cast<double>(height) / width);
    c.position = c.focal_point + (1.15 * bound * aspect / std::sin(15 * kPi / 180)) * dir;
    const Vec3 z{0, 0, 1};
    c.view_up = normalized(z - dot(z, dir) * dir);
  }
  return c;
}

std::array<double, 2> project_to_pixel(const CameraSetup& cam, int width, int height,
                                       const Vec3& p) {
  const Basis b = basis_of(cam);
  if (cam.parallel) {
    const double k = 0.5 * height / cam.parallel_scale;
    const Vec3 rel = p - cam.focal_point;
    return {0.5 * width + k * dot(rel, b.right), 0.5 * height - k * dot(rel, b.up)};
  }
  const Vec3 rel = p - cam.position;
  const double w = dot(rel, b.dir);
  const double k = 0.5 * height / std::tan(0.5 * cam.view_angle_deg * kPi / 180);
  return {0.5 * width + k * dot(rel, b.right) / w, 0.5 * height - k * dot(rel, b.up) / w};
}

void render_frame(const ParticleFrame& f, const TriMesh* pan, const LineSet* bridges,
                  const RenderOptions& opt, const std::string& png_path) {
  if (f.radius.size() != f.size())
    throw std::runtime_error((f.source.empty() ? std::string("frame") : f.source) +
                             ": missing point array 'radius'");
  if (opt.width < 16 || opt.height < 16 || opt.width > 8192 || opt.height > 8192)
    throw std::invalid_argument("render: image size must be between 16 and 8192 pixels");
  if (!display_usable())
    throw std::runtime_error("render: no X display (call ensure_display() first; DISPLAY unset)");

  vtkNew<vtkRenderer> ren;
  ren->SetBackground(1, 1, 1);

  const CameraSetup cs = camera_for(f, pan, opt.camera, opt.width, opt.height);
  // Pixels per metre at the focal plane: sets each size's sphere tessellation, so that the 1 mm
  // fines (a pixel or two across) cost few triangles and the 16 mm spheres look round.
  const double px_per_m = 0.5 * opt.height /
                          (cs.parallel ? cs.parallel_scale
                                       : norm(cs.focal_point - cs.position) *
                                             std::tan(0.5 * cs.view_angle_deg * kPi / 180));

  // Particles: one sphere mesh per radius group, instanced per point (vtkGlyph3DMapper), scaled by
  // radius, coloured directly.
  std::map<long, std::vector<size_t>> groups;  // radius in micrometres -> particles
  for (size_t i = 0; i < f.size(); ++i) groups[std::lround(f.radius[i] * 1e6)].push_back(i);
  for (const auto& [micro, members] : groups) {
    vtkNew<vtkPolyData> cloud;
    std::vector<Vec3> centres;
    centres.reserve(members.size());
    for (size_t i : members) centres.push_back(f.position[i]);
    cloud->SetPoints(to_points(centres));
    vtkNew<vtkDoubleArray> radius;
    radius->SetName("radius");
    radius->SetNumberOfValues(static_cast<vtkIdType>(members.size()));
    vtkNew<vtkUnsignedCharArray> rgb;
    rgb->SetName("rgb");
    rgb->SetNumberOfComponents(3);
    rgb->SetNumberOfTuples(static_cast<vtkIdType>(members.size()));
    for (size_t k = 0; k < members.size(); ++k) {
      radius->SetValue(static_cast<vtkIdType>(k), f.radius[members[k]]);
      const Rgb c = particle_colour(f.radius[members[k]]);
      rgb->SetTypedTuple(static_cast<vtkIdType>(k), &c.r);
    }
    cloud->GetPointData()->AddArray(radius);
    cloud->GetPointData()->SetScalars(rgb);
    const double r_px = micro * 1e-6 * px_per_m;
    const int res = opt.sphere_resolution > 0 ? opt.sphere_resolution
                                              : std::clamp(static_cast<int>(4 + 1.5 * r_px), 6, 32);
    vtkNew<vtkSphereSource> sphere;
    sphere->SetRadius(1.0);
    sphere->SetThetaResolution(res);
    sphere->SetPhiResolution(std::max(4, res * 2 / 3));
    vtkNew<vtkGlyph3DMapper> g;
    g->SetInputData(cloud);
    g->SetSourceConnection(sphere->GetOutputPort());
    g->SetScaling(true);
    g->SetScaleModeToScaleByMagnitude();
    g->SetScaleArray("radius");
    g->SetScaleFactor(1.0);
    g->SetOrient(false);
    g->SetColorModeToDirectScalars();
    g->ScalarVisibilityOn();
    vtkNew<vtkActor> particles;
    particles->SetMapper(g);
    particles->GetProperty()->SetSpecular(0.2);
    particles->GetProperty()->SetSpecularPower(20);
    ren->AddActor(particles);
  }

  double pan_bounds[6];
  bool have_pan_bounds = false;
  if (pan && !pan->triangles.empty()) {
    vtkNew<vtkPolyData> mesh;
    mesh->SetPoints(to_points(pan->points));
    vtkNew<vtkCellArray> tris;
    for (const auto& t : pan->triangles) {
      const vtkIdType ids[3] = {t[0], t[1], t[2]};
      tris->InsertNextCell(3, ids);
    }
    mesh->SetPolys(tris);
    mesh->GetBounds(pan_bounds);
    have_pan_bounds = true;
    vtkNew<vtkPolyDataMapper> mm;
    mm->SetInputData(mesh);
    mm->ScalarVisibilityOff();
    vtkNew<vtkActor> pa;
    pa->SetMapper(mm);
    pa->GetProperty()->SetColor(0.55, 0.65, 0.85);
    pa->GetProperty()->SetOpacity(opt.pan_opacity);
    pa->GetProperty()->BackfaceCullingOff();
    ren->AddActor(pa);
  }

  if (bridges && !bridges->lines.empty()) {
    vtkNew<vtkPolyData> lines;
    lines->SetPoints(to_points(bridges->points));
    vtkNew<vtkCellArray> cells;
    for (const auto& l : bridges->lines) {
      const vtkIdType ids[2] = {l[0], l[1]};
      cells->InsertNextCell(2, ids);
    }
    lines->SetLines(cells);
    vtkNew<vtkPolyDataMapper> lm;
    lm->SetInputData(lines);
    lm->ScalarVisibilityOff();
    vtkNew<vtkActor> la;
    la->SetMapper(lm);
    la->GetProperty()->SetColor(0.1, 0.2, 0.8);
    la->GetProperty()->SetLineWidth(1.5);
    ren->AddActor(la);
  }

  const int font = std::max(10, opt.height / 36);
  vtkNew<vtkTextActor> stamp, legend;
  if (opt.show_time) {
    char text[160];
    std::snprintf(text, sizeof text, "%s%st = %.4f s", opt.caption.c_str(),
                  opt.caption.empty() ? "" : "  ", f.time);
    stamp->SetInput(text);
    stamp->GetTextProperty()->SetFontSize(font);
    stamp->GetTextProperty()->SetColor(0, 0, 0);
    stamp->SetDisplayPosition(font / 2, opt.height - font - font / 2);
    ren->AddViewProp(stamp);
  }
  if (opt.show_legend) {
    legend->SetInput("16 mm green, 8 mm pink, fines grey");
    legend->GetTextProperty()->SetFontSize(std::max(9, font * 2 / 3));
    legend->GetTextProperty()->SetColor(0.2, 0.2, 0.2);
    legend->SetDisplayPosition(font / 2, font / 2);
    ren->AddViewProp(legend);
  }

  vtkCamera* cam = ren->GetActiveCamera();
  cam->SetPosition(cs.position.x, cs.position.y, cs.position.z);
  cam->SetFocalPoint(cs.focal_point.x, cs.focal_point.y, cs.focal_point.z);
  cam->SetViewUp(cs.view_up.x, cs.view_up.y, cs.view_up.z);
  cam->SetParallelProjection(cs.parallel);
  cam->SetParallelScale(cs.parallel_scale);
  cam->SetViewAngle(cs.view_angle_deg);
  if (have_pan_bounds) {
    // Near and far planes from the pan (with room for a charge thrown above its rim), not from
    // every particle: one far from the pan would stretch the depth range until the scene
    // vanished from the image.
    double span = 0;
    for (int a = 0; a < 3; ++a) span = std::max(span, pan_bounds[2 * a + 1] - pan_bounds[2 * a]);
    for (int a = 0; a < 3; ++a) pan_bounds[2 * a] -= span, pan_bounds[2 * a + 1] += span;
    ren->ResetCameraClippingRange(pan_bounds);
  } else {
    ren->ResetCameraClippingRange();
  }

  vtkNew<vtkRenderWindow> win;
  win->SetOffScreenRendering(1);
  win->SetMultiSamples(0);
  win->SetSize(opt.width, opt.height);
  win->AddRenderer(ren);
  win->Render();

  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(win);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  grab->Update();
  save_png(grab->GetOutput(), png_path);
}

RgbImage read_png(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw std::runtime_error(path + ": no such file");
  vtkNew<vtkPNGReader> reader;
  if (!reader->CanReadFile(path.c_str())) throw std::runtime_error(path + ": not a PNG file");
  reader->SetFileName(path.c_str());
  reader->Update();
  vtkImageData* img = reader->GetOutput();
  int dims[3];
  img->GetDimensions(dims);
  vtkDataArray* s = img->GetPointData()->GetScalars();
  if (!s || dims[0] <= 0 || dims[1] <= 0) throw std::runtime_error(path + ": empty PNG");
  const int nc = s->GetNumberOfComponents();
  RgbImage out;
  out.width = dims[0];
  out.height = dims[1];
  out.rgb.resize(3 * static_cast<size_t>(out.width) * out.height);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x) {
      const vtkIdType src =
          static_cast<vtkIdType>(out.height - 1 - y) * out.width + x;  // VTK: bottom row first
      for (int c = 0; c < 3; ++c)
        out.rgb[3 * (static_cast<size_t>(y) * out.width + x) + c] =
            static_cast<unsigned char>(s->GetComponent(src, nc >= 3 ? c : 0));
    }
  return out;
}

void write_png(const RgbImage& image, const std::string& path) {
  vtkNew<vtkImageData> img;
  img->SetDimensions(image.width, image.height, 1);
  img->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
  auto* dst = static_cast<unsigned char*>(img->GetScalarPointer());
  for (int y = 0; y < image.height; ++y)  // VTK: bottom row first
    std::copy_n(&image.rgb[3 * static_cast<size_t>(image.height - 1 - y) * image.width],
                3 * static_cast<size_t>(image.width),
                dst + 3 * static_cast<size_t>(y) * image.width);
  save_png(img, path);
}

void tile_pngs(const std::vector<std::vector<std::string>>& rows, const std::string& path) {
  std::vector<std::vector<RgbImage>> img;
  int w = 0, h = 0;
  size_t cols = 0;
  for (const auto& row : rows) {
    img.emplace_back();
    cols = std::max(cols, row.size());
    for (const auto& p : row) {
      img.back().push_back(read_png(p));
      w = std::max(w, img.back().back().width);
      h = std::max(h, img.back().back().height);
    }
  }
  if (img.empty() || cols == 0) throw std::invalid_argument("tile_pngs: no images for " + path);
  RgbImage out;
  out.width = w * static_cast<int>(cols);
  out.height = h * static_cast<int>(img.size());
  out.rgb.assign(3 * static_cast<size_t>(out.width) * out.height, 255);
  for (size_t r = 0; r < img.size(); ++r)
    for (size_t c = 0; c < img[r].size(); ++c) {
      const RgbImage& a = img[r][c];
      for (int y = 0; y < a.height; ++y)
        std::copy_n(&a.rgb[3 * static_cast<size_t>(y) * a.width], 3 * static_cast<size_t>(a.width),
                    &out.rgb[3 * ((r * h + y) * static_cast<size_t>(out.width) + c * w)]);
    }
  write_png(out, path);
}

}  // namespace pellet::viz
