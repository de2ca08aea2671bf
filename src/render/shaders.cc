// GLSL sources of the endoscope view: a point light at the tip with
// inverse-square falloff (the far lumen goes dark, as in a real colonoscope),
// Lambert + Blinn-Phong on the inside of the wall, a procedural mucosa
// texture (vessels as contour lines of value noise, anchored to the rest
// position so they move with the tissue), vignette and display gamma.
#include "shaders.h"

namespace colonsim::render::internal {

const char* const kVertexShader = R"GLSL(
#version 330 core
layout(location = 0) in vec3 a_position_mm;
layout(location = 1) in vec3 a_normal;   // unnormalised, area weighted
layout(location = 2) in vec3 a_rest_mm;  // texture anchor
uniform mat4 u_view;  // world -> eye (GL eye: x right, y up, looks along -z)
uniform mat4 u_proj;
out vec3 v_eye;
out vec3 v_normal;
out vec3 v_rest;
void main() {
  vec4 eye = u_view * vec4(a_position_mm, 1.0);
  v_eye = eye.xyz;
  v_normal = mat3(u_view) * a_normal;
  v_rest = a_rest_mm;
  gl_Position = u_proj * eye;
}
)GLSL";

const char* const kFragmentShader = R"GLSL(
#version 330 core
in vec3 v_eye;
in vec3 v_normal;
in vec3 v_rest;
out vec4 frag_colour;

uniform float u_light_ref2;   // light_ref_mm^2
uniform float u_gain;
uniform float u_ambient;
uniform float u_specular;
uniform float u_shininess;
uniform vec3 u_mucosa;
uniform vec3 u_vessel;
uniform float u_inv_vessel_scale;
uniform float u_vessel_width;
uniform float u_vessel_strength;
uniform float u_mottle;
uniform float u_display_curve;
uniform float u_knee;        // linear level where highlight compression starts
uniform vec2 u_centre_px;
uniform float u_inv_half_width;
uniform vec3 u_vignette;      // start, end, strength

// integer hash of a lattice point -> [0, 1)
float Hash(ivec3 p) {
  uvec3 v = uvec3(p) * uvec3(1597334673u, 3812015801u, 2798796415u);
  uint h = (v.x ^ v.y ^ v.z) * 1597334673u;
  h ^= h >> 16u;
  h *= 2246822519u;
  h ^= h >> 13u;
  return float(h) * (1.0 / 4294967296.0);
}

// value noise in [-1, 1] with quintic interpolation (C2: smooth contours)
float Noise(vec3 x) {
  vec3 fl = floor(x);
  ivec3 i = ivec3(fl);
  vec3 f = x - fl;
  vec3 u = f * f * f * (f * (f * 6.0 - 15.0) + 10.0);
  float n000 = Hash(i);
  float n100 = Hash(i + ivec3(1, 0, 0));
  float n010 = Hash(i + ivec3(0, 1, 0));
  float n110 = Hash(i + ivec3(1, 1, 0));
  float n001 = Hash(i + ivec3(0, 0, 1));
  float n101 = Hash(i + ivec3(1, 0, 1));
  float n011 = Hash(i + ivec3(0, 1, 1));
  float n111 = Hash(i + ivec3(1, 1, 1));
  float nx00 = mix(n000, n100, u.x);
  float nx10 = mix(n010, n110, u.x);
  float nx01 = mix(n001, n101, u.x);
  float nx11 = mix(n011, n111, u.x);
  return 2.0 * mix(mix(nx00, nx10, u.y), mix(nx01, nx11, u.y), u.z) - 1.0;
}

// a thin line where `n` crosses zero; widened and faded where it would alias
float Line(float n, float width) {
  float w = max(width, fwidth(n));
  return (1.0 - smoothstep(0.0, w, abs(n))) * (width / w);
}

void main() {
  float d2 = dot(v_eye, v_eye);
  vec3 l = -v_eye * inversesqrt(d2);          // towards the light at the tip
  vec3 n = normalize(v_normal);
  n = dot(n, l) < 0.0 ? -n : n;               // we see the wall from inside
  float ndl = max(dot(n, l), 0.0);

  vec3 p = v_rest * u_inv_vessel_scale;
  float big = Noise(p) + 0.5 * Noise(p * 2.03 + 11.0);
  float small = Noise(p * 2.7 + 37.0);
  float vessel = max(Line(big, u_vessel_width), 0.6 * Line(small, u_vessel_width * 0.7));
  float mottle = 1.0 + u_mottle * Noise(p * 0.4 + 71.0);
  vec3 albedo = mix(u_mucosa * mottle, u_vessel, vessel * u_vessel_strength);

  float falloff = u_light_ref2 / (d2 + 1.0);
  float r = length(gl_FragCoord.xy - u_centre_px) * u_inv_half_width;
  float vignette = 1.0 - u_vignette.z * smoothstep(u_vignette.x, u_vignette.y, r);
  float light = u_gain * falloff * vignette;
  // diffuse: soft knee on the brightest channel instead of a hard clip, so
  // walls close to the light saturate gradually and stay pink (no
  // auto-exposure is modelled)
  vec3 x = light * albedo * (ndl + u_ambient);
  float m = max(max(x.r, x.g), max(x.b, 1e-6));
  float t = max(m - u_knee, 0.0) / (1.0 - u_knee);
  float mc = min(m, u_knee) + (1.0 - u_knee) * t / (1.0 + t);
  // half vector = l (light at the eye); Schlick's cheap stand-in for
  // pow(ndl, shininess), since pow is costly on llvmpipe. White, on top.
  float spec = u_specular * light * ndl / (u_shininess - u_shininess * ndl + ndl);
  // display curve: 0 keeps the linear falloff (steep, dark far lumen), 1 is
  // a gamma of 2 (sqrt); in between a blend, since pow is costly here
  vec3 lin_out = min(x * (mc / m) + vec3(spec), 1.0);
  vec3 c = mix(lin_out, sqrt(lin_out), u_display_curve);
  frag_colour = vec4(c, 1.0);
}
)GLSL";

}  // namespace colonsim::render::internal
