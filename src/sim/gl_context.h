// A headless OpenGL context for MuJoCo's offscreen rendering: EGL's
// surfaceless platform first (needs no display and no environment variables),
// OSMesa as the fallback. LOOKAT_GL=egl|osmesa forces one; LOOKAT_GL=none
// pretends neither exists (to test the error path).
#pragma once

#include <memory>
#include <string_view>

namespace lookat::sim {

class GlContext {
 public:
  /// \brief Creates a context and makes it current on this thread. Throws
  /// std::runtime_error saying what failed and what to install when no GL exists.
  static std::unique_ptr<GlContext> create();
  virtual ~GlContext() = default;
  /// \brief Makes the context current on the calling thread.
  virtual void make_current() = 0;
  virtual std::string_view backend() const = 0;  ///< "egl" or "osmesa"
};

}  // namespace lookat::sim
