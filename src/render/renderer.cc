// The OSMesa renderer: one context per Renderer, drawing straight into its
// own RGBA buffer, which Render flips into the top-row-first RGB Image.
#include "colonsim/render/renderer.h"

#include <GL/osmesa.h>
#include <GL/gl.h>
#include <GL/glext.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "colonsim/common/error.h"
#include "colonsim/render/view.h"
#include "mesh_prep.h"
#include "sensor.h"
#include "shaders.h"

namespace colonsim::render {
namespace {

GLuint CompileShader(GLenum type, const std::string& constants, const char* source) {
  GLuint shader = glCreateShader(type);
  const char* parts[] = {internal::kVersion, constants.c_str(), internal::kNoiseLibrary, source};
  glShaderSource(shader, 4, parts, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetShaderInfoLog(shader, sizeof(log), nullptr, log);
    glDeleteShader(shader);
    throw Error(std::string("render: shader does not compile: ") + log);
  }
  return shader;
}

GLuint LinkProgram(const CameraConfig& config, int width, int height) {
  const std::string constants = internal::ShaderConstants(config, width, height);
  GLuint vs = CompileShader(GL_VERTEX_SHADER, constants, internal::kVertexShader);
  GLuint fs = CompileShader(GL_FRAGMENT_SHADER, constants, internal::kFragmentShader);
  GLuint program = glCreateProgram();
  glAttachShader(program, vs);
  glAttachShader(program, fs);
  glLinkProgram(program);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetProgramInfoLog(program, sizeof(log), nullptr, log);
    glDeleteProgram(program);
    throw Error(std::string("render: shader program does not link: ") + log);
  }
  return program;
}

// OpenGL eye space looks along -z with y up; the body frame looks along +z
// with y down: eye = diag(1, -1, -1) * R^T * (p - c)
Eigen::Matrix4f ViewMatrix(const geometry::Pose& camera) {
  Eigen::Matrix3d r = camera.orientation.normalized().toRotationMatrix().transpose();
  r.row(1) *= -1.0;
  r.row(2) *= -1.0;
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = r;
  m.topRightCorner<3, 1>() = -r * camera.position_mm;
  return m.cast<float>();
}

Eigen::Matrix4f ProjectionMatrix(const CameraConfig& c, int width, int height) {
  const double f = FocalLengthPx(c, width);
  const double n = c.near_mm, fa = c.far_mm;
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
  p(0, 0) = 2.0 * f / width;
  p(1, 1) = 2.0 * f / height;
  p(2, 2) = -(fa + n) / (fa - n);
  p(2, 3) = -2.0 * fa * n / (fa - n);
  p(3, 2) = -1.0;
  return p.cast<float>();
}

}  // namespace

// triangles [first, first + count) of the draw order
struct DrawRange {
  int first = 0, count = 0;
};

struct Renderer::Impl {
  CameraConfig config;
  int width = 0, height = 0;
  OSMesaContext context = nullptr;
  std::vector<uint8_t> rgba;  // OSMesa's colour buffer, bottom row first
  Image image;

  GLuint program = 0, vao = 0, dynamic_vbo = 0, rest_vbo = 0, ebo = 0;
  GLint u_view = -1, u_proj = -1, u_light = -1;
  double light = 1.0;  // the automatic light control's share of the light for the next frame

  std::vector<Eigen::Vector3i> triangles;
  internal::ArcOrder order;
  std::vector<float> interleaved;  // position + normal per vertex
  std::vector<Eigen::AlignedBox3f> chunk_boxes;  // of the wall as it is now (internal::BoundChunks)
  // per-frame scratch, kept so a frame allocates nothing: the runs of
  // triangles to draw, at most one per chunk
  std::vector<DrawRange> ranges;
  std::mt19937_64 noise_rng;
  internal::SensorScratch sensor;
  bool dirty = true;
  int last_drawn = 0;

  // the shader program of `config` (its values are compiled in), in use
  void UseProgram() {
    if (program != 0) glDeleteProgram(program);
    program = LinkProgram(config, width, height);
    glUseProgram(program);
    u_view = glGetUniformLocation(program, "u_view");
    u_proj = glGetUniformLocation(program, "u_proj");
    u_light = glGetUniformLocation(program, "u_light");
    Eigen::Matrix4f proj = ProjectionMatrix(config, width, height);
    glUniformMatrix4fv(u_proj, 1, GL_FALSE, proj.data());  // Eigen is column-major, as GL
  }

  void MakeCurrent() {
    if (OSMesaGetCurrentContext() == context) return;
    if (!OSMesaMakeCurrent(context, rgba.data(), GL_UNSIGNED_BYTE, width, height))
      throw Error("render: OSMesaMakeCurrent failed");
  }
};

Renderer::Renderer(const geometry::Mesh& mesh, const std::vector<float>& vertex_arc_mm, int width,
                   int height, const CameraConfig& config)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  if (width < 8 || height < 8 || width > 8192 || height > 8192)
    throw Error("render: image size " + std::to_string(width) + "x" + std::to_string(height) +
                " is out of range [8, 8192]");
  if (mesh.vertices_mm.empty() || mesh.triangles.empty())
    throw Error("render: the mesh has no vertices or no triangles");
  if (!vertex_arc_mm.empty() && vertex_arc_mm.size() != mesh.vertices_mm.size())
    throw Error("render: vertex_arc_mm has " + std::to_string(vertex_arc_mm.size()) +
                " entries for " + std::to_string(mesh.vertices_mm.size()) + " vertices");
  const int nv = static_cast<int>(mesh.vertices_mm.size());
  for (const auto& t : mesh.triangles)
    if (t.minCoeff() < 0 || t.maxCoeff() >= nv)
      throw Error("render: a triangle indexes a vertex outside the mesh");

  m.config = config;
  m.width = width;
  m.height = height;
  m.rgba.assign(static_cast<size_t>(width) * height * 4, 0);
  m.image.Resize(width, height);
  m.triangles = mesh.triangles;
  const bool have_arcs = !vertex_arc_mm.empty();
  if (have_arcs) {
    m.order = internal::BuildArcOrder(mesh, vertex_arc_mm);
  } else {
    m.order.indices.reserve(mesh.triangles.size() * 3);
    for (const auto& t : mesh.triangles)
      for (int k = 0; k < 3; ++k) m.order.indices.push_back(static_cast<uint32_t>(t[k]));
  }
  const int orientation =
      internal::WallOrientation(mesh, vertex_arc_mm, have_arcs ? &m.order : nullptr);
  internal::InterleavePositionsAndNormals(mesh.vertices_mm, mesh.triangles, &m.interleaved);
  internal::BoundChunks(m.order.indices, m.interleaved, &m.chunk_boxes);
  m.ranges.reserve(m.chunk_boxes.size());

  const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24,
                         OSMESA_STENCIL_BITS, 0, OSMESA_ACCUM_BITS, 0,
                         OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION, 3, OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
  m.context = OSMesaCreateContextAttribs(attribs, nullptr);
  if (m.context == nullptr) throw Error("render: OSMesaCreateContextAttribs failed (libOSMesa)");
  try {
    m.MakeCurrent();
    m.UseProgram();

    glGenVertexArrays(1, &m.vao);
    glBindVertexArray(m.vao);
    glGenBuffers(1, &m.dynamic_vbo);
    glBindBuffer(GL_ARRAY_BUFFER, m.dynamic_vbo);
    glBufferData(GL_ARRAY_BUFFER, m.interleaved.size() * sizeof(float), m.interleaved.data(),
                 GL_DYNAMIC_DRAW);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float),
                          reinterpret_cast<void*>(3 * sizeof(float)));
    glEnableVertexAttribArray(0);
    glEnableVertexAttribArray(1);
    glGenBuffers(1, &m.rest_vbo);
    glBindBuffer(GL_ARRAY_BUFFER, m.rest_vbo);
    glBufferData(GL_ARRAY_BUFFER, mesh.vertices_mm.size() * sizeof(Eigen::Vector3f),
                 mesh.vertices_mm.data(), GL_STATIC_DRAW);
    glVertexAttribPointer(2, 3, GL_FLOAT, GL_FALSE, sizeof(Eigen::Vector3f), nullptr);
    glEnableVertexAttribArray(2);
    glGenBuffers(1, &m.ebo);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, m.ebo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, m.order.indices.size() * sizeof(uint32_t),
                 m.order.indices.data(), GL_STATIC_DRAW);
    m.dirty = false;

    glViewport(0, 0, width, height);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glClearColor(0.f, 0.f, 0.f, 1.f);
    // from inside the colon we see the wall's back faces (outward normals)
    if (orientation != 0) {
      glEnable(GL_CULL_FACE);
      glFrontFace(GL_CCW);
      glCullFace(orientation > 0 ? GL_FRONT : GL_BACK);
    }
    if (glGetError() != GL_NO_ERROR) throw Error("render: OpenGL set-up failed");
  } catch (...) {
    OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
    OSMesaDestroyContext(m.context);
    throw;
  }
  // release, so that another thread may take the renderer over
  OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
}

Renderer::~Renderer() {
  Impl& m = *impl_;
  if (m.context == nullptr) return;
  if (OSMesaMakeCurrent(m.context, m.rgba.data(), GL_UNSIGNED_BYTE, m.width, m.height)) {
    glDeleteBuffers(1, &m.ebo);
    glDeleteBuffers(1, &m.rest_vbo);
    glDeleteBuffers(1, &m.dynamic_vbo);
    glDeleteVertexArrays(1, &m.vao);
    glDeleteProgram(m.program);
  }
  OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
  OSMesaDestroyContext(m.context);
}

void Renderer::SetConfig(const CameraConfig& config, uint64_t noise_seed) {
  Impl& m = *impl_;
  m.noise_rng.seed(noise_seed);
  m.light = 1.0;
  if (config == m.config) return;
  m.config = config;
  m.MakeCurrent();
  m.UseProgram();
  if (glGetError() != GL_NO_ERROR) throw Error("render: OpenGL program change failed");
}

void Renderer::UpdateVertices(const std::vector<Eigen::Vector3f>& vertices_mm) {
  Impl& m = *impl_;
  if (vertices_mm.size() * 6 != m.interleaved.size())
    throw Error("render: UpdateVertices got " + std::to_string(vertices_mm.size()) +
                " vertices for a mesh of " + std::to_string(m.interleaved.size() / 6));
  internal::InterleavePositionsAndNormals(vertices_mm, m.triangles, &m.interleaved);
  internal::BoundChunks(m.order.indices, m.interleaved, &m.chunk_boxes);
  m.dirty = true;
}

namespace {

// the chunks of wall that can show from `camera`: within the cone that holds
// the view and short of the far plane, as runs of consecutive triangles
void VisibleRanges(const std::vector<Eigen::AlignedBox3f>& boxes, int triangles, const geometry::Pose& camera,
                   const CameraConfig& config, int width, int height, std::vector<DrawRange>* ranges) {
  const Eigen::Vector3f eye = camera.position_mm.cast<float>(), forward = camera.Forward().cast<float>();
  const float far2 = static_cast<float>(config.far_mm * config.far_mm);
  // half-angle of the cone through the image corners
  const float cone = static_cast<float>(std::atan(0.5 * std::hypot(width, height) / FocalLengthPx(config, width)));
  ranges->clear();
  for (size_t c = 0; c < boxes.size(); ++c) {
    const Eigen::AlignedBox3f& box = boxes[c];
    if (box.squaredExteriorDistance(eye) > far2) continue;
    const Eigen::Vector3f to = box.center() - eye;
    const float dist = to.norm(), radius = 0.5f * box.diagonal().norm();
    if (dist > radius) {  // the box's bounding sphere, seen from outside
      const float off_axis = std::acos(std::clamp(to.dot(forward) / dist, -1.0f, 1.0f));
      if (off_axis - std::asin(radius / dist) > cone) continue;
    }
    const int first = static_cast<int>(c) * internal::kChunkTriangles;
    const int count = std::min(internal::kChunkTriangles, triangles - first);
    if (!ranges->empty() && ranges->back().first + ranges->back().count == first)
      ranges->back().count += count;
    else
      ranges->push_back({first, count});
  }
}

}  // namespace

const Image& Renderer::Render(const geometry::Pose& camera) {
  Impl& m = *impl_;
  m.MakeCurrent();
  if (m.dirty) {
    glBindBuffer(GL_ARRAY_BUFFER, m.dynamic_vbo);
    glBufferSubData(GL_ARRAY_BUFFER, 0, m.interleaved.size() * sizeof(float),
                    m.interleaved.data());
    m.dirty = false;
  }
  VisibleRanges(m.chunk_boxes, static_cast<int>(m.order.indices.size() / 3), camera, m.config, m.width, m.height, &m.ranges);
  m.last_drawn = 0;
  for (const DrawRange& r : m.ranges) m.last_drawn += r.count;

  Eigen::Matrix4f view = ViewMatrix(camera);
  glUniformMatrix4fv(m.u_view, 1, GL_FALSE, view.data());
  glUniform1f(m.u_light, static_cast<float>(m.light));
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  for (const DrawRange& r : m.ranges)
    glDrawElements(GL_TRIANGLES, r.count * 3, GL_UNSIGNED_INT,
                   reinterpret_cast<void*>(static_cast<size_t>(r.first) * 3 * sizeof(uint32_t)));
  glFinish();

  // RGBA bottom-up -> RGB top-down; 4 pixels (12 bytes) per step so the
  // compiler keeps it in registers (a byte loop costs ~0.8 ms at 1024x1024)
  const int w = m.width, h = m.height;
  for (int y = 0; y < h; ++y) {
    const uint8_t* src = m.rgba.data() + static_cast<size_t>(h - 1 - y) * w * 4;
    uint8_t* dst = m.image.rgb.data() + static_cast<size_t>(y) * w * 3;
    int x = 0;
    for (; x + 4 <= w; x += 4) {
      uint32_t p[4];
      std::memcpy(p, src + 4 * x, sizeof(p));
      // little-endian RGBA words -> RGBRGBRGBRGB
      static_assert(std::endian::native == std::endian::little);
      const uint32_t out[3] = {(p[0] & 0xFFFFFFu) | (p[1] << 24),
                               ((p[1] >> 8) & 0xFFFFu) | (p[2] << 16),
                               ((p[2] >> 16) & 0xFFu) | (p[3] << 8)};
      std::memcpy(dst + 3 * x, out, sizeof(out));
    }
    for (; x < w; ++x) {
      dst[3 * x + 0] = src[4 * x + 0];
      dst[3 * x + 1] = src[4 * x + 1];
      dst[3 * x + 2] = src[4 * x + 2];
    }
  }
  internal::ApplySensor(m.config, &m.noise_rng, &m.sensor, &m.image);
  if (m.config.auto_light_level > 0) m.light = internal::NextAutoLight(m.config, m.light, m.image);
  return m.image;
}

int Renderer::width() const { return impl_->width; }
int Renderer::height() const { return impl_->height; }
const CameraConfig& Renderer::config() const { return impl_->config; }
int Renderer::last_triangles_drawn() const { return impl_->last_drawn; }
double Renderer::auto_light() const { return impl_->light; }

}  // namespace colonsim::render
