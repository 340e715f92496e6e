#include "sim/gl_context.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/osmesa.h>

#include <cstdlib>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

namespace lookat::sim {
namespace {

class EglContext final : public GlContext {
 public:
  EglContext() {
    auto get_platform_display =
        reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (!get_platform_display) throw std::runtime_error("EGL has no eglGetPlatformDisplayEXT");
    display_ = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (display_ == EGL_NO_DISPLAY || !eglInitialize(display_, nullptr, nullptr)) {
      throw std::runtime_error("EGL surfaceless display unavailable");
    }
    const EGLint attributes[] = {EGL_RED_SIZE,     8, EGL_GREEN_SIZE,      8,
                                 EGL_BLUE_SIZE,    8, EGL_ALPHA_SIZE,      8,
                                 EGL_DEPTH_SIZE,   24, EGL_STENCIL_SIZE,   8,
                                 EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_SURFACE_TYPE, EGL_PBUFFER_BIT,
                                 EGL_NONE};
    EGLConfig config;
    EGLint count = 0;
    if (!eglChooseConfig(display_, attributes, &config, 1, &count) || count < 1) {
      eglTerminate(display_);
      throw std::runtime_error("EGL has no RGBA8/depth24 OpenGL config");
    }
    eglBindAPI(EGL_OPENGL_API);
    context_ = eglCreateContext(display_, config, EGL_NO_CONTEXT, nullptr);
    if (context_ == EGL_NO_CONTEXT) {
      eglTerminate(display_);
      throw std::runtime_error("EGL could not create an OpenGL context");
    }
    make_current();
  }
  ~EglContext() override {
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(display_, context_);
  }
  void make_current() override {
    if (eglGetCurrentContext() != context_ &&
        !eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_)) {
      throw std::runtime_error("EGL could not make its context current");
    }
  }
  void release() override {
    if (eglGetCurrentContext() == context_) eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  }
  std::string_view backend() const override { return "egl"; }

 private:
  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
};

class OsmesaContext final : public GlContext {
 public:
  OsmesaContext() : buffer_(kSize * kSize * 4) {
    context_ = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, nullptr);
    if (!context_) throw std::runtime_error("OSMesa could not create a context");
    make_current();
  }
  ~OsmesaContext() override {
    OSMesaDestroyContext(context_);
  }
  void make_current() override {
    // MuJoCo renders into its own framebuffer object; this buffer only backs the context.
    if (!OSMesaMakeCurrent(context_, buffer_.data(), GL_UNSIGNED_BYTE, kSize, kSize)) {
      throw std::runtime_error("OSMesa could not make its context current");
    }
  }
  void release() override {}  // an OSMesa context is made current on whichever thread asks
  std::string_view backend() const override { return "osmesa"; }

 private:
  static constexpr int kSize = 64;
  OSMesaContext context_ = nullptr;
  std::vector<unsigned char> buffer_;
};

}  // namespace

std::unique_lock<std::mutex> lock_gl() {
  static std::mutex m;
  return std::unique_lock(m);
}

std::unique_ptr<GlContext> GlContext::create() {
  // Mesa's software rasteriser splits each frame over worker threads; for
  // images this small the hand-offs cost more than they save (measured: 1.3 ms
  // a 96x96 frame in the calling thread against 2.1 ms with two threads), and
  // parallel work is better spent on parallel episodes. A user's setting wins.
  ::setenv("LP_NUM_THREADS", "0", /*overwrite=*/0);
  const char* forced = std::getenv("LOOKAT_GL");
  const std::string choice = forced ? forced : "";
  std::string errors;
  if (choice.empty() || choice == "egl") {
    try {
      return std::make_unique<EglContext>();
    } catch (const std::exception& e) {
      errors += std::string("EGL: ") + e.what();
    }
  }
  if (choice.empty() || choice == "osmesa") {
    try {
      return std::make_unique<OsmesaContext>();
    } catch (const std::exception& e) {
      errors += (errors.empty() ? "" : "; ") + std::string("OSMesa: ") + e.what();
    }
  }
  if (errors.empty()) errors = "LOOKAT_GL=" + choice + " disables both";
  throw std::runtime_error("no OpenGL for offscreen rendering (" + errors +
                           "); install libegl-mesa0 or libosmesa6 (scripts/install-deps.sh does)");
}

}  // namespace lookat::sim
