// colonsim render --colon C1 --at 0.3 --size 1024 --out frame.png [--overlay]
#include <algorithm>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "colonsim/app/commands.h"
#include "colonsim/app/evaluation.h"
#include "colonsim/app/video.h"
#include "colonsim/common/error.h"
#include "colonsim/geometry/io.h"
#include "colonsim/metrics/report.h"
#include "colonsim/render/renderer.h"
#include "colonsim/render/view.h"
#include "colonsim/vision/lumen.h"

namespace colonsim::app {

void AddRenderCommand(CLI::App& app) {
  struct Args {
    std::string colon = "C1", centerline, out = "frame.png", config;
    double at = 0.3;
    int size = 1024;
    bool overlay = false;
    std::string trajectory;
    int row = -1;
  };
  auto a = std::make_shared<Args>();
  auto* r = app.add_subcommand("render", "Draw the camera's view from a point along the centreline");
  r->add_option("--colon", a->colon, "C0..C3 or a mesh path")->capture_default_str();
  r->add_option("--centerline", a->centerline, "centreline CSV for a mesh path");
  r->add_option("--at", a->at, "fraction of the centreline length, 0 = rectum, 1 = caecum")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  r->add_option("--size", a->size, "image size in px")->check(CLI::Range(16, 4096))->capture_default_str();
  r->add_option("--out", a->out, "PNG file")->capture_default_str();
  r->add_option("--config", a->config, "YAML config with camera and lumen sections");
  r->add_flag("--overlay", a->overlay, "draw the detected lumen and LD over the view");
  r->add_option("--trajectory", a->trajectory, "take the pose from an eval trajectory CSV (with --row)");
  r->add_option("--row", a->row, "step of --trajectory (0 = first)");
  r->callback([a] {
    const Config root = a->config.empty() ? Config() : Config::LoadFile(a->config);
    const auto model = geometry::LoadNamedColon(a->colon, a->centerline, geometry::FromConfig(root.Section("colon")));
    const auto camera = render::FromConfig(root.Section("camera"));
    const auto lumen_config = vision::FromConfig(root.Section("lumen"));
    ReadWholeConfig(root);
    root.CheckAllUsed();
    render::Renderer renderer(model.mesh, model.vertex_arc_mm, a->size, a->size, camera);
    double arc = a->at * model.centerline.length_mm();
    geometry::Pose pose = render::CenterlineView(model.centerline, arc);
    if (!a->trajectory.empty()) {
      // the rest wall, seen from where the tip was at that step
      const auto steps = metrics::ReadTrajectoryCsv(a->trajectory);
      if (a->row < 0 || a->row >= static_cast<int>(steps.size()))
        throw Error("render --row " + std::to_string(a->row) + ": " + a->trajectory + " has rows 0.." +
                    std::to_string(steps.size() - 1));
      pose.position_mm = steps[a->row].tip_mm;
      pose.orientation = steps[a->row].tip_orientation;
      // the env's own projection, tracked along the way: the nearest point of a
      // CT centreline can lie on another loop
      arc = steps[a->row].progress * model.centerline.length_mm();
    }
    const Image& img = renderer.Render(pose);
    // the detector sees what the agent sees: the view at 128 px
    render::Renderer small(model.mesh, model.vertex_arc_mm, 128, 128, camera);
    vision::LumenDetector detector(lumen_config);
    const Image& small_img = small.Render(pose);
    const vision::Lumen lumen = detector.Detect(small_img);
    if (a->overlay) {
      char where[64];  // the fraction of the centreline the view is at
      std::snprintf(where, sizeof where, " at %.2f", arc / std::max(1e-9, model.centerline.length_mm()));
      const std::string title = model.name + where +
                                (a->trajectory.empty() ? "" : " (step " + std::to_string(a->row) + ")");
      WriteOverlayPng(a->out, img, lumen, 128, title);
    } else {
      cv::Mat rgb(img.height, img.width, CV_8UC3, const_cast<uint8_t*>(img.rgb.data())), bgr;
      cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
      if (!cv::imwrite(a->out, bgr)) throw Error("render --out " + a->out + ": cannot write it (is the folder writable?)");
    }
    std::printf("out: %s\nlumen_detected: %s\nld: %.3f\narea_px: %.0f\nmean_grey: %.1f\nthreshold: %.1f\n",
                a->out.c_str(), lumen.detected ? "true" : "false", lumen.ld, lumen.area_px, lumen.mean_grey,
                lumen.threshold);
  });
}

}  // namespace colonsim::app
