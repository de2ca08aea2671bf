#include "colonsim/render/camera_config.h"

#include "colonsim/common/error.h"

namespace colonsim::render {

CameraConfig FromConfig(const Config& cfg) {
  CameraConfig c;
  c.fov_deg = cfg.GetDouble("fov_deg", c.fov_deg, 20.0, 170.0);
  c.near_mm = cfg.GetDouble("near_mm", c.near_mm, 0.05, 50.0);
  c.far_mm = cfg.GetDouble("far_mm", c.far_mm, 10.0, 1e5);
  if (c.far_mm <= c.near_mm) throw Error("config " + cfg.where() + ": far_mm must exceed near_mm");
  c.light_ref_mm = cfg.GetDouble("light_ref_mm", c.light_ref_mm, 1.0, 1000.0);
  c.light_gain = cfg.GetDouble("light_gain", c.light_gain, 0.0, 100.0);
  c.ambient = cfg.GetDouble("ambient", c.ambient, 0.0, 1.0);
  c.specular = cfg.GetDouble("specular", c.specular, 0.0, 10.0);
  c.shininess = cfg.GetDouble("shininess", c.shininess, 1.0, 1000.0);
  c.display_curve = cfg.GetDouble("display_curve", c.display_curve, 0.0, 1.0);
  c.highlight_knee = cfg.GetDouble("highlight_knee", c.highlight_knee, 0.05, 0.99);
  c.mucosa_r = cfg.GetDouble("mucosa_r", c.mucosa_r, 0.0, 1.0);
  c.mucosa_g = cfg.GetDouble("mucosa_g", c.mucosa_g, 0.0, 1.0);
  c.mucosa_b = cfg.GetDouble("mucosa_b", c.mucosa_b, 0.0, 1.0);
  c.vessel_r = cfg.GetDouble("vessel_r", c.vessel_r, 0.0, 1.0);
  c.vessel_g = cfg.GetDouble("vessel_g", c.vessel_g, 0.0, 1.0);
  c.vessel_b = cfg.GetDouble("vessel_b", c.vessel_b, 0.0, 1.0);
  c.vessel_scale_mm = cfg.GetDouble("vessel_scale_mm", c.vessel_scale_mm, 0.5, 200.0);
  c.vessel_width = cfg.GetDouble("vessel_width", c.vessel_width, 0.001, 1.0);
  c.vessel_strength = cfg.GetDouble("vessel_strength", c.vessel_strength, 0.0, 1.0);
  c.mottle_strength = cfg.GetDouble("mottle_strength", c.mottle_strength, 0.0, 1.0);
  c.vignette_start = cfg.GetDouble("vignette_start", c.vignette_start, 0.0, 3.0);
  c.vignette_end = cfg.GetDouble("vignette_end", c.vignette_end, 0.0, 3.0);
  if (c.vignette_end <= c.vignette_start)
    throw Error("config " + cfg.where() + ": vignette_end must exceed vignette_start");
  c.vignette_strength = cfg.GetDouble("vignette_strength", c.vignette_strength, 0.0, 1.0);
  c.sensor_gain = cfg.GetDouble("sensor_gain", c.sensor_gain, 0.05, 20.0);
  c.blur_deg = cfg.GetDouble("blur_deg", c.blur_deg, 0.0, 10.0);
  c.noise_levels = cfg.GetDouble("noise_levels", c.noise_levels, 0.0, 100.0);
  c.auto_light_level = cfg.GetDouble("auto_light_level", c.auto_light_level, 0.0, 1.0);
  c.auto_light_min = cfg.GetDouble("auto_light_min", c.auto_light_min, 1e-4, 1.0);
  return c;
}

}  // namespace colonsim::render
