// The camera sensor after the optics: gain (exposure), blur and pixel noise
// on the 8-bit image. Off (gain 1, no blur, no noise) leaves it bitwise as is.
#ifndef COLONSIM_RENDER_SENSOR_H_
#define COLONSIM_RENDER_SENSOR_H_

#include <random>
#include <vector>

#include "colonsim/common/image.h"
#include "colonsim/render/camera_config.h"

namespace colonsim::render::internal {

// scratch reused from frame to frame, so a step allocates nothing
struct SensorScratch {
  std::vector<float> plane, blurred;
  std::vector<float> kernel;
};

bool SensorIsOff(const CameraConfig& c);
// applies config's sensor to `image` in place; noise from `rng`
void ApplySensor(const CameraConfig& c, std::mt19937_64* rng, SensorScratch* scratch, Image* image);

// the automatic light control: the share of the light for the frame after
// `image`, which was lit with `light`. With L the level the brightest 5% of
// the view's disc reach (brightest channel), it scales the light by
// (c.auto_light_level / L)^2, squared since the display curve and the soft
// knee compress brightness, at most halving or doubling it per frame, within
// [c.auto_light_min, 1]
double NextAutoLight(const CameraConfig& c, double light, const Image& image);

}  // namespace colonsim::render::internal

#endif  // COLONSIM_RENDER_SENSOR_H_
