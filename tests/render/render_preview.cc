// Writes a few views of the inline test tube as PNGs and prints timings; for
// looking at the camera model by eye. Usage: render_preview OUT_DIR [SIZE]
#include <chrono>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "colonsim/render/renderer.h"
#include "colonsim/render/view.h"
#include "tube.h"

using namespace colonsim;

static void Save(const Image& im, const std::string& path) {
  cv::Mat rgb(im.height, im.width, CV_8UC3, const_cast<uint8_t*>(im.rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  cv::imwrite(path, bgr);
}

int main(int argc, char** argv) {
  const std::string out = argc > 1 ? argv[1] : ".";
  const int size = argc > 2 ? std::stoi(argv[2]) : 512;
  testing::Tube tube = testing::MakeTube(600, 25, 400, 0.25, 30);
  render::CameraConfig cfg;
  render::Renderer r(tube.mesh, tube.vertex_arc_mm, size, size, cfg);
  struct View { const char* name; double s; Eigen::Vector3d dir; };
  const double s = 100;
  View views[] = {{"axis", s, tube.Tangent(s)},
                  {"wall", s, Eigen::Vector3d(0, 1, 0)},
                  {"oblique", s, (tube.Tangent(s) + Eigen::Vector3d(0, 0.8, 0)).normalized()}};
  for (const View& v : views) {
    geometry::Pose pose = render::LookAlong(tube.Point(v.s), v.dir, Eigen::Vector3d(0, 1, 0));
    const Image& im = r.Render(pose);
    Save(im, out + "/tube_" + v.name + "_" + std::to_string(size) + ".png");
    auto t0 = std::chrono::steady_clock::now();
    const int n = 200;
    for (int i = 0; i < n; ++i) r.Render(pose);
    double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / n;
    std::printf("%s %dx%d: %.3f ms/frame, %d triangles drawn\n", v.name, size, size, ms,
                r.last_triangles_drawn());
  }
  return 0;
}
