// Offscreen rendering of a small synthetic frame: image size, and the paper's colours where the
// spheres project. Needs X: we start our own Xvfb (ensure_display); skipped only without Xvfb.
#include <gtest/gtest.h>

#include <cmath>

#include "synthetic.hpp"
#include "viz/display.hpp"
#include "viz/render.hpp"

using namespace pellet;
using namespace pellet::viz;
using namespace pellet::viz::test;

namespace {

bool is_green(Rgb c) { return c.g > c.r + 50 && c.g > c.b + 50; }
bool is_pink(Rgb c) { return c.r > c.g + 60 && c.b > c.g + 30; }

class Render : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!display_usable() && xvfb_available()) {
      display_ = ensure_display();
      display_->detach();  // keep it for the whole process: VTK holds X connections until exit
    }
  }
  void SetUp() override {
    if (!display_usable()) GTEST_SKIP() << "no X display and no Xvfb (apt-get install xvfb)";
  }
  static std::unique_ptr<VirtualDisplay> display_;
};
std::unique_ptr<VirtualDisplay> Render::display_;

// Two 16 mm and two 8 mm spheres on the pan bottom, two 1 mm fines.
struct Scene {
  ParticleFrame f = empty_frame(0.75);
  TriMesh pan = pan_mesh(kBeta, 0.3, kOrigin);
  std::vector<Vec3> green = {{0.05, -0.06, 0.008}, {-0.07, -0.02, 0.008}};
  std::vector<Vec3> pink = {{0.0, 0.06, 0.004}, {-0.03, -0.09, 0.004}};
  Scene() {
    f.pan_phase = 0.3;
    for (const auto& p : green) add_tilt(f, f.size(), 0, 8e-3, p);
    for (const auto& p : pink) add_tilt(f, f.size(), 1, 4e-3, p);
    add_tilt(f, 10, 4, 0.5e-3, {0.08, 0.05, 0.5e-3});
    add_tilt(f, 11, 4, 0.5e-3, {0.09, 0.05, 0.5e-3});
  }
};

// Fraction of the 3x3 pixels around (x, y) that pass `test`.
template <class F>
double fraction_around(const RgbImage& img, double x, double y, F test) {
  int hits = 0, n = 0;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      const int px = static_cast<int>(std::floor(x)) + dx,
                py = static_cast<int>(std::floor(y)) + dy;
      if (px < 0 || py < 0 || px >= img.width || py >= img.height) continue;
      ++n;
      hits += test(img.at(px, py));
    }
  return n ? static_cast<double>(hits) / n : 0;
}

}  // namespace

TEST(Colours, PaperColoursBySize) {
  EXPECT_TRUE(is_green(particle_colour(8e-3)));
  EXPECT_TRUE(is_pink(particle_colour(4e-3)));
  for (double r : {2e-3, 1e-3, 0.5e-3}) {
    const Rgb c = particle_colour(r);
    EXPECT_TRUE(c.r == c.g && c.g == c.b) << r;
  }
  EXPECT_LT(particle_colour(2e-3).r, particle_colour(1e-3).r);  // finer = lighter
}

TEST_F(Render, AxisViewPutsColoursWhereSpheresProject) {
  const Scene s;
  const std::string dir = scratch_dir("render_axis");
  RenderOptions opt;
  opt.width = 400;
  opt.height = 300;
  opt.camera = CameraKind::Axis;
  const std::string png = dir + "/axis.png";
  render_frame(s.f, &s.pan, nullptr, opt, png);
  const RgbImage img = read_png(png);
  ASSERT_EQ(img.width, 400);
  ASSERT_EQ(img.height, 300);

  // By hand: parallel view along the axis, image right = +x_tilt, image up = +y_tilt, centred on
  // the axis, half height = 1.05 * pan radius (0.14 m) * max(1, H / W) = 0.147 m.
  const double k = 150 / (1.05 * 0.14);  // pixels per metre
  const CameraSetup cam = camera_for(s.f, &s.pan, CameraKind::Axis, 400, 300);
  auto by_hand = [&](Vec3 t) { return std::array<double, 2>{200 + k * t.x, 150 - k * t.y}; };
  const Mat3 rx = tilt_rotation(kBeta);
  for (const auto* set : {&s.green, &s.pink})
    for (const Vec3& t : *set) {
      const auto px = by_hand(t);
      const auto lib = project_to_pixel(cam, 400, 300, kOrigin + rx * t);
      EXPECT_NEAR(px[0], lib[0], 1e-6);
      EXPECT_NEAR(px[1], lib[1], 1e-6);
      if (set == &s.green)
        EXPECT_GE(fraction_around(img, px[0], px[1], is_green), 0.99) << t.x << " " << t.y;
      else
        EXPECT_GE(fraction_around(img, px[0], px[1], is_pink), 0.99) << t.x << " " << t.y;
    }
  // Empty pan bottom and the background: neither colour.
  for (Vec3 t : {Vec3{0.0, -0.03, 0}, Vec3{0.1, -0.1, 0}}) {
    const auto px = by_hand(t);
    const Rgb c = img.at(static_cast<int>(px[0]), static_cast<int>(px[1]));
    EXPECT_FALSE(is_green(c) || is_pink(c));
  }
  EXPECT_FALSE(is_green(img.at(2, 150)) || is_pink(img.at(2, 150)));
  // True radii: inside 0.6 r of the centre the colour holds, beyond 1.4 r it is gone (r = 8.2 px
  // and 4.1 px), and the coloured areas are close to pi (k r)^2 (less a shaded rim).
  for (const auto* set : {&s.green, &s.pink}) {
    const double r_px = k * (set == &s.green ? 8e-3 : 4e-3);
    auto matches = [&](Rgb c) { return set == &s.green ? is_green(c) : is_pink(c); };
    for (const Vec3& t : *set) {
      const auto c = by_hand(t);
      for (int q = 0; q < 4; ++q) {
        const double dx = q == 0 ? 1 : q == 1 ? -1 : 0, dy = q == 2 ? 1 : q == 3 ? -1 : 0;
        EXPECT_TRUE(matches(img.at(static_cast<int>(c[0] + 0.6 * r_px * dx),
                                   static_cast<int>(c[1] + 0.6 * r_px * dy))));
        EXPECT_FALSE(matches(img.at(static_cast<int>(c[0] + 1.4 * r_px * dx),
                                    static_cast<int>(c[1] + 1.4 * r_px * dy))));
      }
    }
  }
  int green = 0, pink = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      green += is_green(img.at(x, y));
      pink += is_pink(img.at(x, y));
    }
  const double ag = 2 * kPi * std::pow(k * 8e-3, 2), ap = 2 * kPi * std::pow(k * 4e-3, 2);
  EXPECT_GT(green, 0.55 * ag);
  EXPECT_LT(green, 1.1 * ag);
  EXPECT_GT(pink, 0.45 * ap);
  EXPECT_LT(pink, 1.1 * ap);
}

TEST_F(Render, ObliqueViewAndNoPan) {
  const Scene s;
  const std::string dir = scratch_dir("render_oblique");
  RenderOptions opt;
  opt.width = 320;
  opt.height = 320;
  opt.camera = CameraKind::Oblique;
  render_frame(s.f, &s.pan, nullptr, opt, dir + "/oblique.png");
  RgbImage img = read_png(dir + "/oblique.png");
  ASSERT_EQ(img.width, 320);
  const CameraSetup cam = camera_for(s.f, &s.pan, CameraKind::Oblique, 320, 320);
  EXPECT_FALSE(cam.parallel);
  const Mat3 rx = tilt_rotation(kBeta);
  for (const Vec3& t : s.green) {
    const auto px = project_to_pixel(cam, 320, 320, kOrigin + rx * t);
    EXPECT_GE(fraction_around(img, px[0], px[1], is_green), 0.99);
  }
  // Without a pan mesh the extent comes from the particles; still renders.
  render_frame(s.f, nullptr, nullptr, opt, dir + "/nopan.png");
  EXPECT_EQ(read_png(dir + "/nopan.png").height, 320);
}

// A particle far from the pan (older runs parked the spilled ones 100 m below it) must not
// stretch the depth range: the view's near and far planes come from the pan. With them taken
// from every actor the whole image came out white.
TEST_F(Render, AParticleFarFromThePanLeavesTheViewIntact) {
  for (CameraKind kind : {CameraKind::Axis, CameraKind::Oblique}) {
    Scene s;
    add_tilt(s.f, 99, 4, 1e-3, {0, 0, -100});
    const std::string dir = scratch_dir("render_far");
    RenderOptions opt;
    opt.width = opt.height = 200;
    opt.camera = kind;
    render_frame(s.f, &s.pan, nullptr, opt, dir + "/far.png");
    const RgbImage img = read_png(dir + "/far.png");
    const CameraSetup cam = camera_for(s.f, &s.pan, kind, 200, 200);
    const Mat3 rx = tilt_rotation(kBeta);
    for (const Vec3& t : s.green) {
      const auto px = project_to_pixel(cam, 200, 200, kOrigin + rx * t);
      EXPECT_GE(fraction_around(img, px[0], px[1], is_green), 0.99)
          << (kind == CameraKind::Axis ? "axis" : "oblique");
    }
  }
}

TEST_F(Render, Errors) {
  Scene s;
  s.f.radius.clear();
  s.f.source = "x/particles_000003.vtu";
  try {
    render_frame(s.f, nullptr, nullptr, RenderOptions{}, scratch_dir("render_err") + "/a.png");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("particles_000003.vtu: missing point array 'radius'"),
              std::string::npos);
  }
  EXPECT_THROW(read_png("/nonexistent/x.png"), std::runtime_error);
}
