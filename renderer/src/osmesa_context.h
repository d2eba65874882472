// Private: an off-screen OpenGL context on OSMesa, shared by the OSMesa renderer and previews.
//
// Every GL entry point is fetched with OSMesaGetProcAddress, so the calls reach OSMesa's
// dispatch even when some other library of the process brings libGL (whose own gl* symbols
// would silently do nothing without a GLX context).
//
// Rendering goes to a framebuffer object with an RGBA8 colour buffer and a 32-bit float depth
// buffer used as "reversed z": the projection maps camera-frame z to depth near/z, the depth
// test keeps the greater value and the far plane is at infinity. Float reversed z resolves
// surfaces to about 1e-7 of their distance whatever the near plane.
#pragma once

// prototypes are declared only to name their types; every call goes through GlApi
#ifndef GL_GLEXT_PROTOTYPES
#define GL_GLEXT_PROTOTYPES 1
#endif
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "posecast/core/camera.h"
#include "posecast/core/status.h"

namespace posecast {
namespace osmesa {

/// The GL functions posecast uses, resolved through OSMesa.
struct GlApi {
// one function per line; clang-format re-indents X-macro lists differently on every run
// clang-format off
#define POSECAST_GL_FUNCTIONS(X) \
  X(glGetString)                 \
  X(glGetError)                  \
  X(glViewport)                  \
  X(glClearColor)                \
  X(glClearDepth)                \
  X(glClear)                     \
  X(glEnable)                    \
  X(glDisable)                   \
  X(glDepthFunc)                 \
  X(glDepthMask)                 \
  X(glShadeModel)                \
  X(glMatrixMode)                \
  X(glLoadMatrixd)               \
  X(glLoadIdentity)              \
  X(glEnableClientState)         \
  X(glDisableClientState)        \
  X(glVertexPointer)             \
  X(glColorPointer)              \
  X(glDrawArrays)                \
  X(glReadPixels)                \
  X(glPixelStorei)               \
  X(glFinish)                    \
  X(glPointSize)                 \
  X(glLineWidth)                 \
  X(glGenFramebuffers)           \
  X(glBindFramebuffer)           \
  X(glDeleteFramebuffers)        \
  X(glGenRenderbuffers)          \
  X(glBindRenderbuffer)          \
  X(glDeleteRenderbuffers)       \
  X(glRenderbufferStorage)       \
  X(glFramebufferRenderbuffer)   \
  X(glCheckFramebufferStatus)    \
  X(glClipControl)               \
  X(glReadBuffer)                \
  X(glDrawBuffer)
// clang-format on
#define POSECAST_GL_DECLARE(name) decltype(&::name) name = nullptr;
  POSECAST_GL_FUNCTIONS(POSECAST_GL_DECLARE)
#undef POSECAST_GL_DECLARE
};

/// One OSMesa context with its off-screen framebuffer. Not thread-safe: one thread at a time;
/// Begin() makes the context current on the calling thread and End() releases it.
class OffscreenContext {
 public:
  /// Creates the context; fails with a Status naming what OSMesa refused.
  static StatusOr<std::unique_ptr<OffscreenContext>> Create();
  ~OffscreenContext();
  OffscreenContext(const OffscreenContext&) = delete;
  OffscreenContext& operator=(const OffscreenContext&) = delete;

  /// Makes the context current, sizes the framebuffer to width x height pixels, binds it,
  /// sets the viewport and the reversed-z depth state, and clears colour (to `clear_rgba`) and
  /// depth.
  Status Begin(int width, int height, const std::array<float, 4>& clear_rgba);
  /// Releases the context from the calling thread.
  void End();

  const GlApi& gl() const { return gl_; }
  /// GL_VERSION of the context, e.g. "4.5 (Compatibility Profile) Mesa 22.3.6".
  const std::string& version() const { return version_; }

  /// Reads the colour buffer as RGBA bytes, row 0 at the top (GL's rows are flipped).
  std::vector<uint8_t> ReadRgbaTopDown() const;

 private:
  OffscreenContext() = default;
  Status CheckGl(const char* what) const;

  OSMesaContext context_ = nullptr;
  GlApi gl_;
  std::string version_;
  std::vector<uint8_t> default_buffer_;  // the 1x1 window-system buffer OSMesa binds
  unsigned framebuffer_ = 0, colour_ = 0, depth_ = 0;
  int width_ = 0, height_ = 0;
};

/// The column-major 4x4 GL projection of the pinhole K (Eq. 2.8, with skew) for camera-frame
/// vertices, window x = u + 0.5 and window y = height - 0.5 - v, clip-space depth near_m with
/// w = z so that depth = near_m / z in [0, 1] (reversed z, infinite far plane). Points with
/// z < near_m are clipped.
std::array<double, 16> ReversedZProjection(const CameraIntrinsics& k, double near_m);

}  // namespace osmesa
}  // namespace posecast
