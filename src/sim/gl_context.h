// A headless OpenGL context for MuJoCo's offscreen rendering: EGL's
// surfaceless platform first (needs no display and no environment variables),
// OSMesa as the fallback. LOOKAT_GL=egl|osmesa forces one; LOOKAT_GL=none
// pretends neither exists (to test the error path).
#pragma once

#include <memory>
#include <mutex>
#include <string_view>

namespace lookat::sim {

/// \brief The process-wide lock that every OpenGL call holds, from a context's
/// creation to its destruction, drawing and reading pixels included. All
/// contexts of a process share one Mesa screen (EGL gives one display), whose
/// llvmpipe state spans them (one rasteriser, one list of contexts), and two
/// threads drawing at once crashed it, rarely: a study's collect, both workers
/// in mjr_readPixels (a core dump, 2026-12-17). setenv in create() also races the
/// getenv of another thread's EGL start-up. Workers still overlap the rest of
/// a control step (physics, IK, the policy); frames are drawn one at a time.
std::unique_lock<std::mutex> lock_gl();

class GlContext {
 public:
  /// \brief Creates a context and makes it current on this thread (the caller
  /// holds lock_gl()). Throws std::runtime_error saying what failed and what to
  /// install when no GL exists.
  static std::unique_ptr<GlContext> create();
  virtual ~GlContext() = default;  ///< the caller holds lock_gl()
  /// \brief Makes the context current on the calling thread.
  virtual void make_current() = 0;
  /// \brief Leaves it current on no thread, so that the next frame may be
  /// drawn from another (EGL refuses a context current elsewhere).
  virtual void release() = 0;
  virtual std::string_view backend() const = 0;  ///< "egl" or "osmesa"
};

}  // namespace lookat::sim
