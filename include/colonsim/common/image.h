// An 8-bit RGB image, rows top to bottom: what the camera gives and the
// detector, the learner and the video writer take.
#ifndef COLONSIM_COMMON_IMAGE_H_
#define COLONSIM_COMMON_IMAGE_H_

#include <cstdint>
#include <vector>

namespace colonsim {

struct Image {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgb;  // width * height * 3, row-major, top row first

  void Resize(int w, int h) {
    width = w;
    height = h;
    rgb.resize(static_cast<size_t>(w) * h * 3);
  }
  const uint8_t* Pixel(int x, int y) const { return &rgb[(static_cast<size_t>(y) * width + x) * 3]; }
};

}  // namespace colonsim

#endif  // COLONSIM_COMMON_IMAGE_H_
