// The detector: greyscale (OpenCV), box blur, circular crop, a threshold
// between the crop's darkest grey levels and its mean (clamped to an
// absolute darkness range),
// connected regions by flood fill over preallocated buffers, and the darkest
// region that is big enough and distinct from the rest of the crop.
#include "colonsim/vision/lumen.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "colonsim/common/error.h"

namespace colonsim::vision {

LumenConfig FromConfig(const Config& cfg) {
  LumenConfig c;
  c.crop_diameter = cfg.GetDouble("crop_diameter", c.crop_diameter, 0.1, 1.5);
  c.blur_px_at_128 = cfg.GetDouble("blur_px_at_128", c.blur_px_at_128, 0.0, 31.0);
  c.dark_percentile = cfg.GetDouble("dark_percentile", c.dark_percentile, 0.0, 0.5);
  c.threshold_rel = cfg.GetDouble("threshold_rel", c.threshold_rel, 0.0, 1.0);
  c.threshold_min = cfg.GetDouble("threshold_min", c.threshold_min, 0.0, 255.0);
  c.threshold_max = cfg.GetDouble("threshold_max", c.threshold_max, 0.0, 255.0);
  if (c.threshold_max < c.threshold_min)
    throw Error("config " + cfg.where() + ": threshold_max must be >= threshold_min");
  c.min_area = cfg.GetDouble("min_area", c.min_area, 0.0, 1.0);
  c.max_contrast = cfg.GetDouble("max_contrast", c.max_contrast, 0.0, 1.0);
  return c;
}

struct LumenDetector::Impl {
  LumenConfig config;
  int width = 0, height = 0;
  cv::Mat grey, blurred, sums;  // sums: integral image (cv::blur allocates on every call)
  std::vector<uint8_t> crop;     // 1 inside the circular crop
  int crop_pixels = 0;
  int blur = 1;
  std::vector<int32_t> label;    // -1 unvisited dark, -2 not dark, >= 0 region
  std::vector<int32_t> stack;
  std::vector<uint8_t> region;
  struct Region {
    int area = 0;
    double sum_x = 0, sum_y = 0, sum_grey = 0;
  };
  std::vector<Region> regions;

  void Prepare(int w, int h);
  // the grey image, box-blurred when blur > 1; w * h pixels, row-major
  const uint8_t* Grey(const Image& rgb);
  // the dark threshold from the crop's grey levels; `crop_sum` gets their sum
  double Threshold(const uint8_t* px, double* crop_sum) const;
  // fills `label` and `regions` with the 4-connected regions of crop pixels
  // at most `threshold`
  void LabelDarkRegions(const uint8_t* px, double threshold);
  // the index of the darkest region large enough and distinct from the rest
  // of the crop (whose grey levels sum to `crop_sum`), or -1
  int DarkestDistinctRegion(double crop_sum) const;
};

void LumenDetector::Impl::Prepare(int w, int h) {
  if (w == width && h == height) return;
  width = w;
  height = h;
  const size_t n = static_cast<size_t>(w) * h;
  crop.assign(n, 0);
  crop_pixels = 0;
  const double cx = (w - 1) / 2.0, cy = (h - 1) / 2.0;
  const double r = 0.5 * config.crop_diameter * w;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if ((x - cx) * (x - cx) + (y - cy) * (y - cy) <= r * r) {
        crop[static_cast<size_t>(y) * w + x] = 1;
        ++crop_pixels;
      }
  blur = static_cast<int>(std::lround(config.blur_px_at_128 * w / 128.0));
  if (blur > 1 && blur % 2 == 0) ++blur;
  label.assign(n, 0);
  stack.assign(n, 0);
  region.assign(n, 0);
  regions.reserve(256);
}

LumenDetector::LumenDetector(const LumenConfig& config) : impl_(std::make_unique<Impl>()) {
  impl_->config = config;
}
LumenDetector::~LumenDetector() = default;

const uint8_t* LumenDetector::Impl::Grey(const Image& rgb) {
  const int w = width, h = height;
  const cv::Mat in(h, w, CV_8UC3, const_cast<uint8_t*>(rgb.rgb.data()));
  cv::cvtColor(in, grey, cv::COLOR_RGB2GRAY);
  if (blur <= 1) return grey.ptr<uint8_t>(0);  // continuous: created by OpenCV at w x h
  // box mean from the integral image, the window clipped at the border
  // (as cv::blur with BORDER_REPLICATE is not: clipping keeps dark edges dark)
  cv::integral(grey, sums, CV_32S);
  blurred.create(h, w, CV_8U);
  const int half = blur / 2;
  for (int y = 0; y < h; ++y) {
    const int y0 = std::max(0, y - half), y1 = std::min(h, y + half + 1);
    const int32_t* top = sums.ptr<int32_t>(y0);
    const int32_t* bottom = sums.ptr<int32_t>(y1);
    uint8_t* out = blurred.ptr<uint8_t>(y);
    for (int x = 0; x < w; ++x) {
      const int x0 = std::max(0, x - half), x1 = std::min(w, x + half + 1);
      const int32_t s = bottom[x1] - bottom[x0] - top[x1] + top[x0];
      const int area = (y1 - y0) * (x1 - x0);
      out[x] = static_cast<uint8_t>((s + area / 2) / area);
    }
  }
  return blurred.ptr<uint8_t>(0);
}

double LumenDetector::Impl::Threshold(const uint8_t* px, double* crop_sum) const {
  // a fraction of the way from the crop's dark end (a low percentile) up to its mean
  const size_t n = static_cast<size_t>(width) * height;
  int hist[256] = {0};
  for (size_t i = 0; i < n; ++i) hist[px[i]] += crop[i];
  double sum = 0;
  for (int v = 0; v < 256; ++v) sum += static_cast<double>(v) * hist[v];
  *crop_sum = sum;
  const double mean = crop_pixels > 0 ? sum / crop_pixels : 0;
  int dark = 0;
  for (int acc = 0; dark < 255; ++dark) {
    acc += hist[dark];
    if (acc > config.dark_percentile * crop_pixels) break;
  }
  return std::clamp(dark + config.threshold_rel * (mean - dark), config.threshold_min, config.threshold_max);
}

void LumenDetector::Impl::LabelDarkRegions(const uint8_t* px, double threshold) {
  const int w = width, h = height;
  const size_t n = static_cast<size_t>(w) * h;
  for (size_t i = 0; i < n; ++i) label[i] = (crop[i] && px[i] <= threshold) ? -1 : -2;
  regions.clear();
  for (size_t seed = 0; seed < n; ++seed) {
    if (label[seed] != -1) continue;
    const int id = static_cast<int>(regions.size());
    regions.emplace_back();
    Region& reg = regions.back();
    int top = 0;
    stack[top++] = static_cast<int32_t>(seed);
    label[seed] = id;
    while (top > 0) {
      const int i = stack[--top];
      const int x = i % w, y = i / w;
      ++reg.area;
      reg.sum_x += x;
      reg.sum_y += y;
      reg.sum_grey += px[i];
      // each pixel is pushed once (labelled on push), so the stack holds <= n
      if (x > 0 && label[i - 1] == -1) label[i - 1] = id, stack[top++] = i - 1;
      if (x + 1 < w && label[i + 1] == -1) label[i + 1] = id, stack[top++] = i + 1;
      if (y > 0 && label[i - w] == -1) label[i - w] = id, stack[top++] = i - w;
      if (y + 1 < h && label[i + w] == -1) label[i + w] = id, stack[top++] = i + w;
    }
  }
}

int LumenDetector::Impl::DarkestDistinctRegion(double crop_sum) const {
  const double min_area = std::max(1.0, config.min_area * crop_pixels);
  int best = -1;
  double best_mean = 1e9;
  for (int r = 0; r < static_cast<int>(regions.size()); ++r) {
    const Region& reg = regions[r];
    if (reg.area < min_area) continue;
    const double region_mean = reg.sum_grey / reg.area;
    const int rest = crop_pixels - reg.area;
    const double rest_mean = rest > 0 ? (crop_sum - reg.sum_grey) / rest : 0;
    if (rest > 0 && region_mean > config.max_contrast * rest_mean) continue;
    if (region_mean < best_mean) best_mean = region_mean, best = r;
  }
  return best;
}

Lumen LumenDetector::Detect(const Image& rgb) {
  Impl& m = *impl_;
  if (rgb.width <= 0 || rgb.height <= 0 ||
      rgb.rgb.size() != static_cast<size_t>(rgb.width) * rgb.height * 3)
    throw Error("lumen: image of " + std::to_string(rgb.width) + "x" +
                std::to_string(rgb.height) + " has " + std::to_string(rgb.rgb.size()) + " bytes");
  m.Prepare(rgb.width, rgb.height);
  const uint8_t* px = m.Grey(rgb);
  double crop_sum = 0;
  Lumen out;
  out.threshold = m.Threshold(px, &crop_sum);
  m.LabelDarkRegions(px, out.threshold);
  const int best = m.DarkestDistinctRegion(crop_sum);
  std::fill(m.region.begin(), m.region.end(), 0);
  if (best < 0) return out;
  const Impl::Region& reg = m.regions[best];
  for (size_t i = 0; i < m.region.size(); ++i) m.region[i] = m.label[i] == best;
  out.detected = true;
  out.center_px = Eigen::Vector2d(reg.sum_x / reg.area, reg.sum_y / reg.area);
  out.area_px = reg.area;
  out.mean_grey = reg.sum_grey / reg.area;
  const int w = m.width, h = m.height;
  const Eigen::Vector2d centre((w - 1) / 2.0, (h - 1) / 2.0);
  out.ld = std::min(1.0, (out.center_px - centre).norm() / (0.5 * w));
  return out;
}

const std::vector<uint8_t>& LumenDetector::region_mask() const { return impl_->region; }
const LumenConfig& LumenDetector::config() const { return impl_->config; }

}  // namespace colonsim::vision
