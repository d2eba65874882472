#include "osmesa_context.h"

#include <algorithm>
#include <cstdio>
#include <string>

namespace posecast {
namespace osmesa {

StatusOr<std::unique_ptr<OffscreenContext>> OffscreenContext::Create() {
  std::unique_ptr<OffscreenContext> self(new OffscreenContext());
  // the window-system buffer stays 1x1: everything is drawn into a framebuffer object
  const int attributes[] = {OSMESA_FORMAT,
                            OSMESA_RGBA,
                            OSMESA_DEPTH_BITS,
                            0,
                            OSMESA_STENCIL_BITS,
                            0,
                            OSMESA_ACCUM_BITS,
                            0,
                            OSMESA_PROFILE,
                            OSMESA_COMPAT_PROFILE,
                            0};
  self->context_ = OSMesaCreateContextAttribs(attributes, nullptr);
  if (self->context_ == nullptr) {
    return InternalError(
        "OSMesa: OSMesaCreateContextAttribs failed to create an RGBA "
        "compatibility-profile context");
  }
  self->default_buffer_.assign(4, 0);
  if (!OSMesaMakeCurrent(self->context_, self->default_buffer_.data(), GL_UNSIGNED_BYTE, 1, 1)) {
    return InternalError("OSMesa: OSMesaMakeCurrent failed on a new context");
  }
  GlApi& gl = self->gl_;
  std::string missing;
#define POSECAST_GL_LOAD(name)                                                \
  gl.name = reinterpret_cast<decltype(gl.name)>(OSMesaGetProcAddress(#name)); \
  if (gl.name == nullptr) missing += std::string(missing.empty() ? "" : ", ") + #name;
  POSECAST_GL_FUNCTIONS(POSECAST_GL_LOAD)
#undef POSECAST_GL_LOAD
  if (!missing.empty()) {
    self->End();
    return UnsupportedError("OSMesa: missing GL entry points: " + missing);
  }
  const GLubyte* version = gl.glGetString(GL_VERSION);
  self->version_ = version ? reinterpret_cast<const char*>(version) : "";
  // framebuffer objects and glClipControl (reversed z) need OpenGL 4.5
  const int major = self->version_.empty() ? 0 : self->version_[0] - '0';
  const int minor = self->version_.size() > 2 ? self->version_[2] - '0' : 0;
  if (major < 4 || (major == 4 && minor < 5)) {
    self->End();
    return UnsupportedError(
        "OSMesa: OpenGL 4.5 is required (framebuffer objects and "
        "glClipControl), the context reports '" +
        self->version_ + "'");
  }
  self->End();
  return self;
}

OffscreenContext::~OffscreenContext() {
  if (context_ == nullptr) return;
  if (framebuffer_ != 0 &&
      OSMesaMakeCurrent(context_, default_buffer_.data(), GL_UNSIGNED_BYTE, 1, 1)) {
    gl_.glBindFramebuffer(GL_FRAMEBUFFER, 0);
    gl_.glDeleteFramebuffers(1, &framebuffer_);
    gl_.glDeleteRenderbuffers(1, &colour_);
    gl_.glDeleteRenderbuffers(1, &depth_);
    End();
  }
  OSMesaDestroyContext(context_);
}

Status OffscreenContext::CheckGl(const char* what) const {
  const GLenum error = gl_.glGetError();
  if (error == GL_NO_ERROR) return Status::Ok();
  return InternalError(std::string("OSMesa: ") + what + " raised GL error 0x" + [error] {
    char hex[16];
    std::snprintf(hex, sizeof(hex), "%04x", static_cast<unsigned>(error));
    return std::string(hex);
  }());
}

Status OffscreenContext::Begin(int width, int height, const std::array<float, 4>& clear_rgba) {
  if (width <= 0 || height <= 0 || width > 16384 || height > 16384) {
    return InvalidArgumentError("OSMesa: framebuffer size must be in [1, 16384] pixels, got " +
                                std::to_string(width) + "x" + std::to_string(height));
  }
  if (!OSMesaMakeCurrent(context_, default_buffer_.data(), GL_UNSIGNED_BYTE, 1, 1)) {
    return InternalError("OSMesa: OSMesaMakeCurrent failed");
  }
  const GlApi& gl = gl_;
  while (gl.glGetError() != GL_NO_ERROR) {
  }
  if (framebuffer_ == 0) {
    gl.glGenFramebuffers(1, &framebuffer_);
    gl.glGenRenderbuffers(1, &colour_);
    gl.glGenRenderbuffers(1, &depth_);
  }
  gl.glBindFramebuffer(GL_FRAMEBUFFER, framebuffer_);
  if (width != width_ || height != height_) {
    gl.glBindRenderbuffer(GL_RENDERBUFFER, colour_);
    gl.glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
    gl.glBindRenderbuffer(GL_RENDERBUFFER, depth_);
    gl.glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT32F, width, height);
    gl.glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour_);
    gl.glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_);
    width_ = width;
    height_ = height;
  }
  const GLenum complete = gl.glCheckFramebufferStatus(GL_FRAMEBUFFER);
  if (complete != GL_FRAMEBUFFER_COMPLETE) {
    width_ = height_ = 0;
    End();
    return InternalError("OSMesa: the " + std::to_string(width) + "x" + std::to_string(height) +
                         " framebuffer is incomplete");
  }
  gl.glDrawBuffer(GL_COLOR_ATTACHMENT0);
  gl.glReadBuffer(GL_COLOR_ATTACHMENT0);
  gl.glViewport(0, 0, width, height);
  // exact flat colours: no blending, dithering, lighting, smoothing or multisampling
  gl.glDisable(GL_BLEND);
  gl.glDisable(GL_DITHER);
  gl.glDisable(GL_LIGHTING);
  gl.glDisable(GL_CULL_FACE);
  gl.glDisable(GL_MULTISAMPLE);
  gl.glDisable(GL_POINT_SMOOTH);
  gl.glDisable(GL_LINE_SMOOTH);
  gl.glDisable(GL_POLYGON_SMOOTH);
  gl.glShadeModel(GL_FLAT);
  // reversed z: depth = near / z, larger is closer, far plane at infinity
  gl.glClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE);
  gl.glEnable(GL_DEPTH_TEST);
  gl.glDepthMask(GL_TRUE);
  gl.glDepthFunc(GL_GREATER);
  gl.glClearDepth(0.0);
  gl.glClearColor(clear_rgba[0], clear_rgba[1], clear_rgba[2], clear_rgba[3]);
  gl.glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  gl.glMatrixMode(GL_MODELVIEW);
  gl.glLoadIdentity();
  const Status status = CheckGl("setting up the framebuffer");
  if (!status.ok()) End();
  return status;
}

void OffscreenContext::End() { OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0); }

std::vector<uint8_t> OffscreenContext::ReadRgbaTopDown() const {
  const GlApi& gl = gl_;
  gl.glFinish();
  const size_t row_bytes = 4 * static_cast<size_t>(width_);
  std::vector<uint8_t> bottom_up(row_bytes * height_);
  gl.glPixelStorei(GL_PACK_ALIGNMENT, 1);
  gl.glReadPixels(0, 0, width_, height_, GL_RGBA, GL_UNSIGNED_BYTE, bottom_up.data());
  std::vector<uint8_t> top_down(bottom_up.size());
  for (int r = 0; r < height_; ++r) {
    std::copy_n(bottom_up.data() + (height_ - 1 - r) * row_bytes, row_bytes,
                top_down.data() + r * row_bytes);
  }
  return top_down;
}

std::array<double, 16> ReversedZProjection(const CameraIntrinsics& k, double near_m) {
  const double w = k.width, h = k.height;
  // row-major rows of the clip transform, applied to camera-frame (x, y, z, 1):
  //   x_ndc = 2 (u + 0.5) / W - 1,  y_ndc = 2 (H - 0.5 - v) / H - 1,  z_ndc = near / z
  const double rows[4][4] = {
      {2 * k.fx / w, 2 * k.skew / w, (2 * k.cx + 1) / w - 1, 0},
      {0, -2 * k.fy / h, 1 - (2 * k.cy + 1) / h, 0},
      {0, 0, 0, near_m},
      {0, 0, 1, 0},
  };
  std::array<double, 16> column_major;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) column_major[c * 4 + r] = rows[r][c];
  }
  return column_major;
}

}  // namespace osmesa
}  // namespace posecast

// gcc says __SANITIZE_ADDRESS__, clang (before 17) only __has_feature(address_sanitizer)
#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define POSECAST_ADDRESS_SANITIZER 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__) || defined(POSECAST_ADDRESS_SANITIZER)
// OSMesa (Mesa 22) never frees a few hundred bytes of its per-context and per-process state,
// even for a context that is destroyed properly; LeakSanitizer would fail every sanitizer run
// that draws. Only allocations made inside OSMesa and the LLVM it uses are exempted.
extern "C" const char* __lsan_default_suppressions() {
  return "leak:libOSMesa.so\nleak:libLLVM\nleak:libgallium\n";
}
#endif
