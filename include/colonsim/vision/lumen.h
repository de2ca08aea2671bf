// Lumen detection as in the paper's reward (after Wang et al. 2014): the
// darkest distinct region of the endoscope image, inside a circular crop
// that removes the vignette, is taken as the distal lumen. Its centroid P_L,
// a detected flag and the lumen distance LD = |P_L - P_c| / (width / 2).
//
// Pixel coordinates: (0, 0) is the centre of the top-left pixel, so the
// image centre P_c is ((width - 1) / 2, (height - 1) / 2).
#ifndef COLONSIM_VISION_LUMEN_H_
#define COLONSIM_VISION_LUMEN_H_

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "colonsim/common/config.h"
#include "colonsim/common/image.h"

namespace colonsim::vision {

// defaults are the shipped configs/lumen.yaml; see it for units and sources
struct LumenConfig {
  double crop_diameter = 1.0;    // circular crop diameter, fraction of the image width (paper: 1)
  double blur_px_at_128 = 3.0;   // box blur before thresholding, px at 128 wide (scaled with width)
  double dark_percentile = 0.02; // the crop's "dark end": this quantile of its grey levels
  double threshold_rel = 0.3;    // grey threshold = dark end + threshold_rel * (crop mean - dark end) ...
  double threshold_min = 8.0;    // ... but at least this (grey levels, 0-255) ...
  double threshold_max = 40.0;   // ... and at most this: a lumen is dark in absolute terms
  double min_area = 0.012;       // smallest region, fraction of the crop's area
  double max_contrast = 0.6;     // region mean grey / mean grey of the rest of the crop must be below
  bool operator==(const LumenConfig&) const = default;
};

// reads a lumen section (keys as in configs/lumen.yaml); throws Error on bad values
LumenConfig FromConfig(const Config& section);

struct Lumen {
  bool detected = false;
  Eigen::Vector2d center_px = Eigen::Vector2d::Zero();  // P_L (meaningful only if detected)
  double ld = 1.0;       // |P_L - P_c| / (width / 2), clamped to [0, 1]; 1 if not detected
  double area_px = 0;    // pixels in the region
  double mean_grey = 0;  // region's mean grey level (0-255)
  double threshold = 0;  // grey threshold used for this image
};

class LumenDetector {
 public:
  // ---------------------------------------------------------------------------
  explicit LumenDetector(const LumenConfig& config);
  ~LumenDetector();
  LumenDetector(const LumenDetector&) = delete;
  LumenDetector& operator=(const LumenDetector&) = delete;

  // detects the lumen in an RGB image (top row first); buffers are kept and
  // reused, so after the first call of a size nothing is allocated
  Lumen Detect(const Image& rgb);
  // 1 on the pixels of the region chosen by the last Detect, else 0
  // (width * height of the last image, row-major; all 0 if none)
  const std::vector<uint8_t>& region_mask() const;
  const LumenConfig& config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// ---------------------------------------------------------------------------
// draws P_c, P_L, the line between them, the crop circle and "LD 0.23" (or
// "no lumen") onto `frame` (any size, e.g. the 1024 view) for a lumen found
// in an image `detect_width` wide (e.g. 128); `region_mask` (optional, that
// image's size) is tinted green as in the paper's figure
void DrawLumenOverlay(Image& frame, const Lumen& lumen, int detect_width,
                      const std::vector<uint8_t>* region_mask = nullptr);

}  // namespace colonsim::vision

#endif  // COLONSIM_VISION_LUMEN_H_
