// The endoscope camera's optics and the look of the mucosa: what the renderer
// needs besides the mesh. Defaults are the shipped configs/camera.yaml.
#ifndef COLONSIM_RENDER_CAMERA_CONFIG_H_
#define COLONSIM_RENDER_CAMERA_CONFIG_H_

#include "colonsim/common/config.h"

namespace colonsim::render {

struct CameraConfig {
  // ---------------------------------- optics ---------------------------------
  double fov_deg = 90.5;   // full field of view across the image width (authors' Unity scene)
  double near_mm = 0.4;    // near clip plane
  double far_mm = 300.0;   // far clip plane; farther wall is not drawn at all
  // ------------------------------ light at the tip ---------------------------
  double light_ref_mm = 25.0;      // distance at which a wall facing the tip is lit at full strength
  double light_gain = 1.0;         // exposure multiplier on the whole light (auto light dims it further)
  double ambient = 0.01;           // light reaching every surface, relative to the tip light
  double specular = 0.50;          // strength of the wet-mucosa highlight
  double shininess = 60.0;         // Blinn-Phong exponent of the highlight
  double display_curve = 0.2;      // 0 = linear output (steep falloff), 1 = gamma 2 (sqrt)
  double highlight_knee = 0.7;     // linear level above which brightness is compressed, not clipped
  // ---------------------------------- mucosa ---------------------------------
  double mucosa_r = 0.85, mucosa_g = 0.25, mucosa_b = 0.17;  // base albedo, linear RGB
  double vessel_r = 0.50, vessel_g = 0.05, vessel_b = 0.06;  // vessel albedo, linear RGB
  double vessel_scale_mm = 9.0;    // typical spacing of the larger vessels
  double vessel_width = 0.06;      // line width of a vessel, fraction of its spacing
  double vessel_strength = 0.6;    // 0 = no vessels, 1 = full vessel colour on the lines
  double mottle_strength = 0.25;   // low-frequency brightness variation of the mucosa
  // --------------------------------- vignette --------------------------------
  double vignette_start = 0.75;    // radius (fraction of half the width) where darkening begins
  double vignette_end = 1.45;      // radius where it reaches full strength (corners are 1.41)
  double vignette_strength = 0.85; // darkening at vignette_end (0 = none)
  // --------------------------------- sensor ----------------------------------
  double sensor_gain = 1.0;        // output levels x this, clipped (exposure of the sensor)
  double blur_deg = 0.0;           // Gaussian blur sigma, degrees of view (defocus, motion)
  double noise_levels = 0.0;       // std of Gaussian pixel noise, 8-bit levels
  // ------------------------- automatic light control -------------------------
  // as an endoscope's video processor dims its light source when the wall
  // comes close: from each frame it sets the next frame's light so that the
  // brightest 5% of the view lie at or below this level; 0 = off
  double auto_light_level = 0.0;   // fraction of full scale (0-1)
  double auto_light_min = 0.001;   // the dimmest light it sets, fraction of the configured light
  bool operator==(const CameraConfig&) const = default;
};

// reads a camera section (keys as in configs/camera.yaml); absent keys keep
// their defaults, out-of-range values throw Error naming the key
CameraConfig FromConfig(const Config& section);

}  // namespace colonsim::render

#endif  // COLONSIM_RENDER_CAMERA_CONFIG_H_
