#include "sensor.h"

#include <algorithm>
#include <cmath>

namespace colonsim::render::internal {
namespace {

// normalised Gaussian taps, radius 3 sigma
void GaussianKernel(double sigma_px, std::vector<float>* kernel) {
  const int radius = std::max(1, static_cast<int>(std::ceil(3.0 * sigma_px)));
  kernel->assign(2 * radius + 1, 0.0f);
  double sum = 0;
  for (int i = -radius; i <= radius; ++i) sum += (*kernel)[i + radius] = std::exp(-0.5 * i * i / (sigma_px * sigma_px));
  for (float& k : *kernel) k = static_cast<float>(k / sum);
}

// one channel, separable: rows then columns, edges clamped
void BlurPlane(int w, int h, const std::vector<float>& kernel, std::vector<float>* plane, std::vector<float>* tmp) {
  const int radius = static_cast<int>(kernel.size() / 2);
  tmp->resize(plane->size());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float acc = 0;
      for (int k = -radius; k <= radius; ++k) acc += kernel[k + radius] * (*plane)[y * w + std::clamp(x + k, 0, w - 1)];
      (*tmp)[y * w + x] = acc;
    }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float acc = 0;
      for (int k = -radius; k <= radius; ++k) acc += kernel[k + radius] * (*tmp)[std::clamp(y + k, 0, h - 1) * w + x];
      (*plane)[y * w + x] = acc;
    }
}

}  // namespace

bool SensorIsOff(const CameraConfig& c) { return c.sensor_gain == 1.0 && c.blur_deg == 0.0 && c.noise_levels == 0.0; }

void ApplySensor(const CameraConfig& c, std::mt19937_64* rng, SensorScratch* s, Image* image) {
  if (SensorIsOff(c)) return;
  const int w = image->width, h = image->height;
  const double sigma_px = c.blur_deg * w / c.fov_deg;
  const bool blur = sigma_px > 0.05;
  if (blur) GaussianKernel(sigma_px, &s->kernel);
  std::normal_distribution<float> noise(0.0f, static_cast<float>(c.noise_levels));
  s->plane.resize(static_cast<size_t>(w) * h);
  for (int ch = 0; ch < 3; ++ch) {
    for (size_t i = 0; i < s->plane.size(); ++i) s->plane[i] = image->rgb[3 * i + ch];
    if (blur) BlurPlane(w, h, s->kernel, &s->plane, &s->blurred);
    for (size_t i = 0; i < s->plane.size(); ++i) {
      float v = static_cast<float>(c.sensor_gain) * s->plane[i];
      if (c.noise_levels > 0) v += noise(*rng);
      image->rgb[3 * i + ch] = static_cast<uint8_t>(std::clamp(std::lround(v), 0L, 255L));
    }
  }
}

double NextAutoLight(const CameraConfig& c, double light, const Image& image) {
  // a histogram of the disc's brightest channel, from about 128 x 128 samples
  const int w = image.width, h = image.height, step = std::max(1, w / 128);
  const double r = 0.5 * std::min(w, h), r2 = r * r;
  int hist[256] = {0}, n = 0;
  for (int y = step / 2; y < h; y += step)
    for (int x = step / 2; x < w; x += step) {
      const double dx = x + 0.5 - 0.5 * w, dy = y + 0.5 - 0.5 * h;
      if (dx * dx + dy * dy > r2) continue;
      const uint8_t* p = &image.rgb[(static_cast<size_t>(y) * w + x) * 3];
      ++hist[std::max({p[0], p[1], p[2]})];
      ++n;
    }
  if (n == 0) return light;
  int top = 255;  // the level the brightest 5% reach
  for (int seen = 0; top > 0 && (seen += hist[top]) < n / 20;) --top;
  const double ratio = c.auto_light_level * 255.0 / std::max(top, 1);
  return std::clamp(light * std::clamp(ratio * ratio, 0.5, 2.0), c.auto_light_min, 1.0);
}

}  // namespace colonsim::render::internal
