#include "colonsim/app/video.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "colonsim/common/error.h"

namespace colonsim::app {
namespace {

// RGB Image -> BGR Mat with the detector's overlay and a caption
cv::Mat Overlay(const Image& view, const vision::Lumen& lumen, int lumen_image_size, const std::string& caption) {
  Image drawn = view;
  vision::DrawLumenOverlay(drawn, lumen, lumen_image_size);
  cv::Mat rgb(drawn.height, drawn.width, CV_8UC3, drawn.rgb.data());
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  if (!caption.empty()) {
    const double font = view.width / 1100.0;
    cv::putText(bgr, caption, cv::Point(view.width / 40, view.height / 24),
                cv::FONT_HERSHEY_SIMPLEX, font, cv::Scalar(255, 255, 255), std::max(1, view.width / 400),
                cv::LINE_AA);
  }
  return bgr;
}

}  // namespace

struct VideoWriter::Impl {
  cv::VideoWriter writer;
};

VideoWriter::VideoWriter(const std::string& path_stem, int size, double fps) : impl_(std::make_unique<Impl>()) {
  path_ = path_stem + ".mp4";
  if (!impl_->writer.open(path_, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), fps, cv::Size(size, size))) {
    path_ = path_stem + ".avi";
    if (!impl_->writer.open(path_, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps, cv::Size(size, size)))
      throw Error("video " + path_ + ": cannot open a video writer (is the folder writable?)");
  }
}

VideoWriter::~VideoWriter() { impl_->writer.release(); }

void VideoWriter::Write(const Image& view, const vision::Lumen& lumen, int lumen_image_size,
                        const std::string& caption) {
  impl_->writer.write(Overlay(view, lumen, lumen_image_size, caption));
}

void WriteOverlayPng(const std::string& path, const Image& view, const vision::Lumen& lumen,
                     int lumen_image_size, const std::string& caption) {
  if (!cv::imwrite(path, Overlay(view, lumen, lumen_image_size, caption)))
    throw Error("image " + path + ": cannot write it (is the folder writable?)");
}

}  // namespace colonsim::app
