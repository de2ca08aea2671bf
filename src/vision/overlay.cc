// The lumen overlay for people: drawn with OpenCV onto the RGB frame.
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "colonsim/vision/lumen.h"

namespace colonsim::vision {

void DrawLumenOverlay(Image& frame, const Lumen& lumen, int detect_width,
                      const std::vector<uint8_t>* region_mask) {
  if (frame.width <= 0 || detect_width <= 0) return;
  cv::Mat im(frame.height, frame.width, CV_8UC3, frame.rgb.data());
  const double scale = static_cast<double>(frame.width) / detect_width;
  const int detect_height = static_cast<int>(std::lround(frame.height / scale));
  if (region_mask != nullptr &&
      region_mask->size() == static_cast<size_t>(detect_width) * detect_height) {
    // blend green over the region (nearest-neighbour upscale)
    for (int y = 0; y < frame.height; ++y) {
      const int sy = std::min(detect_height - 1, static_cast<int>(y / scale));
      uint8_t* row = im.ptr<uint8_t>(y);
      for (int x = 0; x < frame.width; ++x) {
        const int sx = std::min(detect_width - 1, static_cast<int>(x / scale));
        if (!(*region_mask)[static_cast<size_t>(sy) * detect_width + sx]) continue;
        row[3 * x + 0] = static_cast<uint8_t>(row[3 * x + 0] / 2);
        row[3 * x + 1] = static_cast<uint8_t>(row[3 * x + 1] / 2 + 100);
        row[3 * x + 2] = static_cast<uint8_t>(row[3 * x + 2] / 2);
      }
    }
  }
  const int thick = std::max(1, frame.width / 256);
  // pixel-centre coordinates of the detection image -> frame pixels
  auto to_frame = [&](const Eigen::Vector2d& p) {
    return cv::Point(static_cast<int>(std::lround((p.x() + 0.5) * scale - 0.5)),
                     static_cast<int>(std::lround((p.y() + 0.5) * scale - 0.5)));
  };
  const cv::Point centre = to_frame(Eigen::Vector2d((detect_width - 1) / 2.0,
                                                    (detect_height - 1) / 2.0));
  const cv::Scalar white(255, 255, 255), green(40, 230, 60), red(240, 40, 40);
  cv::circle(im, centre, frame.width / 2, cv::Scalar(160, 160, 160), thick, cv::LINE_AA);
  const int arm = std::max(3, frame.width / 40);
  cv::line(im, centre - cv::Point(arm, 0), centre + cv::Point(arm, 0), white, thick, cv::LINE_AA);
  cv::line(im, centre - cv::Point(0, arm), centre + cv::Point(0, arm), white, thick, cv::LINE_AA);
  char text[64];
  if (lumen.detected) {
    const cv::Point pl = to_frame(lumen.center_px);
    cv::line(im, centre, pl, green, thick, cv::LINE_AA);
    cv::circle(im, pl, std::max(3, frame.width / 60), green, cv::FILLED, cv::LINE_AA);
    std::snprintf(text, sizeof(text), "LD %.2f", lumen.ld);
  } else {
    std::snprintf(text, sizeof(text), "no lumen");
  }
  const double font = frame.width / 600.0;
  cv::putText(im, text, cv::Point(frame.width / 40, frame.height - frame.height / 30),
              cv::FONT_HERSHEY_SIMPLEX, font, lumen.detected ? green : red,
              std::max(1, thick), cv::LINE_AA);
}

}  // namespace colonsim::vision
