// Runs the lumen detector on rendered views down a colon's centreline,
// prints each detection and the detection cost; optionally writes overlay
// PNGs. A tool, not a test.
// Usage: lumen_bench COLON [OUT_PREFIX]   e.g. lumen_bench C1 /tmp/c1
#include <chrono>
#include <cstdio>
#include <ctime>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "colonsim/geometry/io.h"
#include "colonsim/render/renderer.h"
#include "colonsim/render/view.h"
#include "colonsim/vision/lumen.h"

using namespace colonsim;

static double ThreadCpuUs() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec * 1e6 + t.tv_nsec * 1e-3;
}

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: lumen_bench COLON [OUT_PREFIX]\n");
    return 2;
  }
  geometry::ColonModel colon = geometry::LoadNamedColon(argv[1]);
  const std::string prefix = argc > 2 ? argv[2] : "";
  render::CameraConfig cam;
  render::Renderer r128(colon.mesh, colon.vertex_arc_mm, 128, 128, cam);
  vision::LumenDetector d{vision::LumenConfig()};
  double total_us = 0, cpu_us = 0;
  int frames = 0, detected = 0;
  for (double f = 0.05; f < 0.951; f += 0.05) {
    const double arc = f * colon.centerline.length_mm();
    const geometry::Pose pose = render::CenterlineView(colon.centerline, arc);
    const Image& im = r128.Render(pose);
    vision::Lumen l = d.Detect(im);
    const int reps = 200;
    auto t0 = std::chrono::steady_clock::now();
    const double c0 = ThreadCpuUs();
    for (int i = 0; i < reps; ++i) l = d.Detect(im);
    cpu_us += (ThreadCpuUs() - c0) / reps;
    total_us += std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() / reps;
    ++frames;
    detected += l.detected;
    Eigen::Vector2d px(-1, -1);
    render::ProjectPoint(cam, 128, 128, pose, colon.centerline.PointAt(arc + 120), &px);
    std::printf("f %.2f: detected %d P_L (%.1f, %.1f) LD %.2f area %.0f mean %.1f thr %.1f | centreline+120mm at (%.1f, %.1f)\n",
                f, l.detected, l.center_px.x(), l.center_px.y(), l.ld, l.area_px, l.mean_grey,
                l.threshold, px.x(), px.y());
    if (!prefix.empty()) {
      Image frame = im;
      vision::DrawLumenOverlay(frame, l, 128, &d.region_mask());
      cv::Mat rgb(128, 128, CV_8UC3, frame.rgb.data()), bgr, big;
      cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
      cv::resize(bgr, big, cv::Size(384, 384), 0, 0, cv::INTER_NEAREST);
      char name[32];
      std::snprintf(name, sizeof(name), "_%03d.png", static_cast<int>(f * 100 + 0.5));
      cv::imwrite(prefix + name, big);
    }
  }
  std::printf("detect128_us: %.1f wall, %.1f thread cpu\ndetected: %d of %d\n", total_us / frames,
              cpu_us / frames, detected, frames);
  return 0;
}
