#include "sim/viewer.h"

#include <GLFW/glfw3.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <utility>

#include "sim/gl_context.h"
#include "sim/world_internals.h"

namespace lookat::sim {
namespace {

std::string& last_glfw_error() {
  static std::string error;
  return error;
}

void on_glfw_error(int, const char* description) { last_glfw_error() = description ? description : "unknown error"; }

}  // namespace

struct Viewer::Impl {
  World& world;
  Mode mode;
  int width, height;
  GLFWwindow* window = nullptr;
  std::unique_ptr<GlContext> offscreen;
  mjvScene scene;
  mjvOption option;
  mjvCamera free_camera, fixed_camera;
  mjrContext context;
  std::vector<int> presses;
  bool left = false, right = false, middle = false;
  double last_x = 0, last_y = 0;

  Impl(World& w, Mode m, int width_px, int height_px) : world(w), mode(m), width(width_px), height(height_px) {}

  const mjModel* model() const { return WorldInternals::model(world); }

  void make_current() {
    if (window) {
      glfwMakeContextCurrent(window);
    } else {
      offscreen->make_current();
    }
  }

  void open_window(const std::string& title) {
    glfwSetErrorCallback(on_glfw_error);
    if (!glfwInit()) {
      throw std::runtime_error("cannot open a window (GLFW: " + last_glfw_error() +
                               "); on a machine without a display run the command under xvfb-run -a, or draw "
                               "headless (lookat view --screenshot, lookat teleop --headless)");
    }
    // EGL, as the worlds' offscreen contexts: one API on the thread, so that
    // switching between the window and a world's rendering is eglMakeCurrent.
    glfwWindowHint(GLFW_CONTEXT_CREATION_API, GLFW_EGL_CONTEXT_API);
    glfwWindowHint(GLFW_SAMPLES, 0);
    window = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
    if (!window) {
      glfwTerminate();
      throw std::runtime_error("cannot open a window (GLFW: " + last_glfw_error() + ")");
    }
    glfwSetWindowUserPointer(window, this);
    glfwSetKeyCallback(window, [](GLFWwindow* w, int key, int, int action, int) {
      if (action != GLFW_RELEASE) static_cast<Impl*>(glfwGetWindowUserPointer(w))->presses.push_back(key);
    });
    glfwSetMouseButtonCallback(window, [](GLFWwindow* w, int, int, int) {
      auto* self = static_cast<Impl*>(glfwGetWindowUserPointer(w));
      self->left = glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
      self->right = glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS;
      self->middle = glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_MIDDLE) == GLFW_PRESS;
      glfwGetCursorPos(w, &self->last_x, &self->last_y);
    });
    glfwSetCursorPosCallback(window, [](GLFWwindow* w, double x, double y) {
      static_cast<Impl*>(glfwGetWindowUserPointer(w))->on_cursor(x, y);
    });
    glfwSetScrollCallback(window, [](GLFWwindow* w, double, double dy) {
      auto* self = static_cast<Impl*>(glfwGetWindowUserPointer(w));
      mjv_moveCamera(self->model(), mjMOUSE_ZOOM, 0, -0.05 * dy, &self->scene, &self->free_camera);
    });
  }

  // MuJoCo's viewer: left rotates, right moves, middle zooms; Shift makes
  // the drags horizontal. Moves are in units of the window's height.
  void on_cursor(double x, double y) {
    const double dx = x - last_x, dy = y - last_y;
    last_x = x;
    last_y = y;
    if (!left && !right && !middle) return;
    const bool shift = glfwGetKey(window, GLFW_KEY_LEFT_SHIFT) == GLFW_PRESS ||
                       glfwGetKey(window, GLFW_KEY_RIGHT_SHIFT) == GLFW_PRESS;
    const int action = right ? (shift ? mjMOUSE_MOVE_H : mjMOUSE_MOVE_V)
                       : left ? (shift ? mjMOUSE_ROTATE_H : mjMOUSE_ROTATE_V)
                              : mjMOUSE_ZOOM;
    int w = 0, h = 0;
    glfwGetWindowSize(window, &w, &h);
    if (h > 0) mjv_moveCamera(model(), action, dx / h, dy / h, &scene, &free_camera);
  }

  mjrRect viewport() const {
    mjrRect r = {0, 0, width, height};
    if (window) glfwGetFramebufferSize(window, &r.width, &r.height);
    return r;
  }

  void add_markers(const std::vector<Marker>& markers) {
    const mjtNum identity[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    for (const Marker& marker : markers) {
      if (scene.ngeom >= scene.maxgeom) break;
      const mjtNum size[3] = {marker.radius_m, marker.radius_m, marker.radius_m};
      const mjtNum pos[3] = {marker.p_world.x(), marker.p_world.y(), marker.p_world.z()};
      mjv_initGeom(&scene.geoms[scene.ngeom++], mjGEOM_SPHERE, size, pos, identity, marker.rgba);
    }
  }

  void render(const ViewerFrame& frame) {
    const mjModel* m = model();
    mjData* d = WorldInternals::data(world);
    const mjrRect full = viewport();
    mjvCamera* camera = &free_camera;
    if (frame.main) {
      fixed_camera.type = mjCAMERA_FIXED;
      fixed_camera.fixedcamid = WorldInternals::camera_id(world, *frame.main);
      camera = &fixed_camera;
    }
    mjv_updateScene(m, d, &option, nullptr, camera, mjCAT_ALL, &scene);
    add_markers(frame.markers);
    mjr_render(full, &scene, &context);
    if (frame.inset) {
      // A third of the height, at the world's image aspect, framed in white.
      const WorldSettings& s = world.settings();
      const int h = full.height / 3, w = h * s.image_width / std::max(1, s.image_height), margin = 10;
      const mjrRect inset = {full.width - w - margin, margin, w, h};
      mjr_rectangle({inset.left - 2, inset.bottom - 2, inset.width + 4, inset.height + 4}, 1, 1, 1, 0.9f);
      fixed_camera.type = mjCAMERA_FIXED;
      fixed_camera.fixedcamid = WorldInternals::camera_id(world, *frame.inset);
      mjv_updateScene(m, d, &option, nullptr, &fixed_camera, mjCAT_ALL, &scene);
      mjr_render(inset, &scene, &context);
      const std::string label = view_name(*frame.inset);
      mjr_overlay(mjFONT_NORMAL, mjGRID_TOPRIGHT, inset, label.c_str(), nullptr, &context);
    }
    if (!frame.help_keys.empty()) {
      mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, full, frame.help_keys.c_str(), frame.help_actions.c_str(), &context);
    }
    if (!frame.status_names.empty()) {
      mjr_overlay(mjFONT_NORMAL, mjGRID_BOTTOMLEFT, full, frame.status_names.c_str(), frame.status_values.c_str(),
                  &context);
    }
  }
};

Viewer::Viewer(World& world, Mode mode, const std::string& title, int width, int height)
    : impl_(std::make_unique<Impl>(world, mode, width, height)) {
  if (width < 64 || height < 64) throw std::invalid_argument("a viewer needs at least 64 x 64 pixels");
  Impl& s = *impl_;
  const auto lock = lock_gl();
  if (mode == Mode::window) {
    s.open_window(title);
  } else {
    s.offscreen = GlContext::create();
  }
  s.make_current();
  const mjModel* m = s.model();
  mjv_defaultScene(&s.scene);
  mjv_defaultOption(&s.option);
  mjv_defaultCamera(&s.fixed_camera);
  mjv_defaultFreeCamera(m, &s.free_camera);
  // From in front of the table (the overview camera's side, looking along
  // +y), above it; the origin is the table top's centre.
  s.free_camera.lookat[0] = 0;
  s.free_camera.lookat[1] = 0;
  s.free_camera.lookat[2] = 0.15;
  s.free_camera.azimuth = 90;
  s.free_camera.elevation = -28;
  s.free_camera.distance = 1.9;
  mjr_defaultContext(&s.context);
  mjv_makeScene(m, &s.scene, 2000);
  mjr_makeContext(m, &s.context, mjFONTSCALE_100);
  // Effects the scene does not use; each costs a pass on a software rasteriser.
  s.scene.flags[mjRND_SKYBOX] = 0;
  s.scene.flags[mjRND_HAZE] = 0;
  s.scene.flags[mjRND_REFLECTION] = 0;
  s.scene.flags[mjRND_SHADOW] = 0;
  mjr_setBuffer(s.window ? mjFB_WINDOW : mjFB_OFFSCREEN, &s.context);
  if (!s.window && (width > s.context.offWidth || height > s.context.offHeight)) {
    const std::string limit = std::to_string(s.context.offWidth) + " x " + std::to_string(s.context.offHeight);
    mjr_freeContext(&s.context);
    mjv_freeScene(&s.scene);
    s.offscreen.reset();
    throw std::invalid_argument("a screenshot of " + std::to_string(width) + " x " + std::to_string(height) +
                                " pixels is larger than the offscreen buffer, " + limit);
  }
  if (s.window) glfwSwapInterval(0);  // the caller paces the frames
}

Viewer::~Viewer() {
  Impl& s = *impl_;
  const auto lock = lock_gl();
  s.make_current();
  mjr_freeContext(&s.context);
  mjv_freeScene(&s.scene);
  if (s.window) {
    glfwMakeContextCurrent(nullptr);
    glfwDestroyWindow(s.window);
    glfwTerminate();
  }
  s.offscreen.reset();
}

bool Viewer::poll() {
  if (!impl_->window) return true;
  glfwPollEvents();
  return !glfwWindowShouldClose(impl_->window);
}

std::vector<int> Viewer::take_key_presses() { return std::exchange(impl_->presses, {}); }

bool Viewer::key_held(int key) const { return impl_->window && glfwGetKey(impl_->window, key) == GLFW_PRESS; }

bool Viewer::shift_held() const { return key_held(GLFW_KEY_LEFT_SHIFT) || key_held(GLFW_KEY_RIGHT_SHIFT); }

void Viewer::draw(const ViewerFrame& frame) {
  const auto lock = lock_gl();
  impl_->make_current();
  impl_->render(frame);
  if (impl_->window) glfwSwapBuffers(impl_->window);
}

Image Viewer::capture(const ViewerFrame& frame) {
  const auto lock = lock_gl();
  impl_->make_current();
  impl_->render(frame);
  const mjrRect r = impl_->viewport();
  std::vector<std::uint8_t> flipped(static_cast<size_t>(r.width) * r.height * 3);
  mjr_readPixels(flipped.data(), nullptr, r, &impl_->context);
  return Image::from_gl_rows(flipped.data(), r.width, r.height);
}

}  // namespace lookat::sim
