// Renders views of a real colon model down its centreline, writes PNGs and
// prints the render cost; a tool, not a test.
// Usage: render_colon COLON(C0..C3|path) OUT_PREFIX SIZE FRACTION...
//   e.g. render_colon C1 docs/view_c1 1024 0.3 0.6
// LP_NUM_THREADS=0 renders in the calling thread (fastest at 128x128).
#include <chrono>
#include <cstdio>
#include <ctime>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "colonsim/geometry/io.h"
#include "colonsim/render/renderer.h"
#include "colonsim/render/view.h"

using namespace colonsim;

static double ThreadCpuMs() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: render_colon COLON OUT_PREFIX SIZE FRACTION...\n");
    return 2;
  }
  geometry::ColonModel colon = geometry::LoadNamedColon(argv[1]);
  const std::string prefix = argv[2];
  const int size = std::stoi(argv[3]);
  render::Renderer r(colon.mesh, colon.vertex_arc_mm, size, size, render::CameraConfig());
  std::printf("colon %s: %zu triangles, centreline %.0f mm\n", colon.name.c_str(),
              colon.mesh.triangles.size(), colon.centerline.length_mm());
  for (int a = 4; a < argc; ++a) {
    const double f = std::stod(argv[a]);
    const double arc = f * colon.centerline.length_mm();
    geometry::Pose pose = render::CenterlineView(colon.centerline, arc);
    const Image& im = r.Render(pose);
    char name[64];
    std::snprintf(name, sizeof(name), "_%03d.png", static_cast<int>(f * 100 + 0.5));
    cv::Mat rgb(im.height, im.width, CV_8UC3, const_cast<uint8_t*>(im.rgb.data())), bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    cv::imwrite(prefix + name, bgr);
    const int n = size <= 256 ? 300 : 30;
    const double c0 = ThreadCpuMs();
    auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < n; ++i) r.Render(pose);
    const double wall = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    std::printf("at %.2f (arc %.0f mm) %dx%d: %.3f ms/frame wall, %.3f ms thread cpu, %d triangles drawn -> %s%s\n",
                f, arc, size, size, wall / n, (ThreadCpuMs() - c0) / n, r.last_triangles_drawn(),
                prefix.c_str(), name);
  }
  return 0;
}
