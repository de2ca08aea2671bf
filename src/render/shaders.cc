// GLSL sources of the endoscope view: a point light at the tip with
// inverse-square falloff (the far lumen goes dark, as in a real colonoscope),
// Lambert + Blinn-Phong on the inside of the wall, a procedural mucosa
// texture (vessels as contour lines of value noise, anchored to the rest
// position so they move with the tissue), vignette and display gamma.
//
// Cost (llvmpipe, one core): the fragment shader is nearly all of a 1024 px
// frame, and every vector op per pixel counts. A texture fetch costs more
// than a hashed noise octave (bilinear RGBA8 2D ~1.3 octaves, trilinear R32F
// 3D ~2), so the noise stays procedural instead of baked; the camera config
// is compiled in as constants (see ShaderConstants), quotients share
// divisions, and the low-frequency mottle is evaluated per vertex.
#include "shaders.h"

#include <cstdio>

namespace colonsim::render::internal {

const char* const kVersion = "#version 330 core\n";

std::string ShaderConstants(const CameraConfig& c, int width, int height) {
  std::string out;
  char line[160];
  auto scalar = [&](const char* name, double v) {
    std::snprintf(line, sizeof(line), "const float %s = %.9g;\n", name, v);
    out += line;
  };
  auto vec = [&](const char* name, int n, double x, double y, double z) {
    if (n == 2)
      std::snprintf(line, sizeof(line), "const vec2 %s = vec2(%.9g, %.9g);\n", name, x, y);
    else
      std::snprintf(line, sizeof(line), "const vec3 %s = vec3(%.9g, %.9g, %.9g);\n", name, x, y, z);
    out += line;
  };
  scalar("kLight", c.light_gain * c.light_ref_mm * c.light_ref_mm);
  scalar("kAmbient", c.ambient);
  scalar("kSpecular", c.specular);
  scalar("kShininess", c.shininess);
  vec("kMucosa", 3, c.mucosa_r, c.mucosa_g, c.mucosa_b);
  vec("kVessel", 3, c.vessel_r, c.vessel_g, c.vessel_b);
  scalar("kInvVesselScale", 1.0 / c.vessel_scale_mm);
  scalar("kVesselWidth", c.vessel_width);
  scalar("kVesselStrength", c.vessel_strength);
  scalar("kMottle", c.mottle_strength);
  scalar("kKnee", c.highlight_knee);
  scalar("kInvKneeRange", 1.0 / (1.0 - c.highlight_knee));  // the config keeps knee < 1
  scalar("kDisplayCurve", c.display_curve);
  vec("kCentrePx", 2, width * 0.5, height * 0.5, 0);
  // smoothstep(start, end, |px - centre| / half_width) = s(|px - centre| * x - y);
  // the config guarantees end > start
  const double span = c.vignette_end - c.vignette_start;
  vec("kVignette", 3, 2.0 / width / span, c.vignette_start / span, c.vignette_strength);
  return out;
}

// value noise shared by both stages; the per-axis products of the lattice
// hash are formed once per cell (bit-identical to hashing each corner)
const char* const kNoiseLibrary = R"GLSL(
const uvec3 kAxis = uvec3(1597334673u, 3812015801u, 2798796415u);

// finishes the hash of a lattice point from its xor-ed axis products;
// float(h) / 2^32 is the value in [0, 1) (scaled once, in Noise)
float Finish(uint h) {
  h *= 1597334673u;
  h ^= h >> 16u;
  h *= 2246822519u;
  h ^= h >> 13u;
  return float(h);
}

// value noise in [-1, 1] with quintic interpolation (C2: smooth contours)
float Noise(vec3 x) {
  vec3 fl = floor(x);
  uvec3 a = uvec3(ivec3(fl)) * kAxis;
  uvec3 b = a + kAxis;  // products of the +1 corners
  vec3 f = x - fl;
  vec3 u = f * f * f * (f * (f * 6.0 - 15.0) + 10.0);
  uint y00 = a.x ^ a.y, y10 = b.x ^ a.y, y01 = a.x ^ b.y, y11 = b.x ^ b.y;
  float nx00 = mix(Finish(y00 ^ a.z), Finish(y10 ^ a.z), u.x);
  float nx10 = mix(Finish(y01 ^ a.z), Finish(y11 ^ a.z), u.x);
  float nx01 = mix(Finish(y00 ^ b.z), Finish(y10 ^ b.z), u.x);
  float nx11 = mix(Finish(y01 ^ b.z), Finish(y11 ^ b.z), u.x);
  float n = mix(mix(nx00, nx10, u.y), mix(nx01, nx11, u.y), u.z);
  return n * (2.0 / 4294967296.0) - 1.0;
}
)GLSL";

const char* const kVertexShader = R"GLSL(
layout(location = 0) in vec3 a_position_mm;
layout(location = 1) in vec3 a_normal;   // unnormalised, area weighted
layout(location = 2) in vec3 a_rest_mm;  // texture anchor
uniform mat4 u_view;  // world -> eye (GL eye: x right, y up, looks along -z)
uniform mat4 u_proj;
out vec3 v_eye;
out vec3 v_normal;
out vec3 v_lattice;  // rest position in vessel spacings (noise lattice units)
out float v_mottle;
void main() {
  vec4 eye = u_view * vec4(a_position_mm, 1.0);
  v_eye = eye.xyz;
  v_normal = mat3(u_view) * a_normal;
  v_lattice = a_rest_mm * kInvVesselScale;
  // the mottle's wavelength (~2.5 vessel spacings) is several vertex
  // spacings, so interpolating it is close to evaluating it per pixel and
  // saves a quarter of the noise work
  v_mottle = 1.0 + kMottle * Noise(v_lattice * 0.4 + 71.0);
  gl_Position = u_proj * eye;
}
)GLSL";

const char* const kFragmentShader = R"GLSL(
in vec3 v_eye;
in vec3 v_normal;
in vec3 v_lattice;
in float v_mottle;
uniform float u_light;  // the automatic light control's share of the light (1: full)
out vec4 frag_colour;

// a thin line where `n` crosses zero; widened and faded where it would alias
// (1 - smoothstep(0, w, |n|)) * width / w, with one division
float Line(float n, float width) {
  float iw = 1.0 / max(width, fwidth(n));
  float t = min(abs(n) * iw, 1.0);
  return (1.0 - t * t * (3.0 - 2.0 * t)) * (width * iw);
}

void main() {
  // |n . l| with n, l normalised in one inverse square root; the sign flip
  // (we see the wall from inside) is the abs
  float d2 = dot(v_eye, v_eye);
  float ndl = abs(dot(v_normal, v_eye)) * inversesqrt(d2 * dot(v_normal, v_normal));

  vec3 p = v_lattice;
  float big = Noise(p) + 0.5 * Noise(p * 2.03 + 11.0);
  float small = Noise(p * 2.7 + 37.0);
  float vessel = max(Line(big, kVesselWidth), 0.6 * Line(small, kVesselWidth * 0.7));
  vec3 albedo = mix(kMucosa * v_mottle, kVessel, vessel * kVesselStrength);

  vec2 q = gl_FragCoord.xy - kCentrePx;
  float tv = clamp(sqrt(dot(q, q)) * kVignette.x - kVignette.y, 0.0, 1.0);
  float vignette = 1.0 - kVignette.z * (tv * tv * (3.0 - 2.0 * tv));
  float light = kLight * u_light * vignette / (d2 + 1.0);
  // diffuse: soft knee on the brightest channel instead of a hard clip, so
  // walls close to the light saturate gradually and stay pink: scaled by mc / m with
  // mc = min(m, knee) + (1 - knee) t / (1 + t), t = max(m - knee, 0) / (1 - knee)
  vec3 x = light * albedo * (ndl + kAmbient);
  float m = max(max(x.r, x.g), max(x.b, 1e-6));
  float t = max(m - kKnee, 0.0) * kInvKneeRange;
  float knee_num = min(m, kKnee) * (1.0 + t) + (1.0 - kKnee) * t;
  float knee_den = m * (1.0 + t);
  // half vector = l (light at the eye); Schlick's cheap stand-in for
  // pow(ndl, shininess), since pow is costly on llvmpipe. White, on top:
  // spec = specular * light * ndl / spec_den
  float spec_den = kShininess + (1.0 - kShininess) * ndl;
  // both quotients share one division
  float inv = 1.0 / (knee_den * spec_den);
  vec3 lin_out = min((x * (knee_num * spec_den) + vec3(kSpecular * light * ndl * knee_den)) * inv,
                     1.0);
  // display curve: 0 keeps the linear falloff (steep, dark far lumen), 1 is
  // a gamma of 2 (sqrt); in between a blend, since pow is costly here
  vec3 c = mix(lin_out, sqrt(lin_out), kDisplayCurve);
  frag_colour = vec4(c, 1.0);
}
)GLSL";

}  // namespace colonsim::render::internal
