// The supervision screen as a video: the 1024 view with the detected lumen
// point, the image centre and LD drawn over it (OpenCV drawing, app only).
#ifndef COLONSIM_APP_VIDEO_H_
#define COLONSIM_APP_VIDEO_H_

#include <memory>
#include <string>

#include "colonsim/common/image.h"
#include "colonsim/vision/lumen.h"

namespace colonsim::app {

class VideoWriter {
 public:
  // MPEG-4 (.mp4) where OpenCV's ffmpeg backend has it, else MJPEG (.avi);
  // `path` without extension; throws Error if neither can be opened
  VideoWriter(const std::string& path_stem, int size, double fps);
  ~VideoWriter();
  // one frame: `view` (size x size) with `lumen` found at `lumen_image_size`
  void Write(const Image& view, const vision::Lumen& lumen, int lumen_image_size, const std::string& caption);
  const std::string& path() const { return path_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_;
};

// draws the overlay into a BGR copy and writes it as PNG (for docs and tests)
void WriteOverlayPng(const std::string& path, const Image& view, const vision::Lumen& lumen,
                     int lumen_image_size, const std::string& caption);

}  // namespace colonsim::app

#endif  // COLONSIM_APP_VIDEO_H_
