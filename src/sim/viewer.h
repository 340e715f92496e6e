// A window onto a World, with the mouse conventions of MuJoCo's own viewer
// (left drag rotates the free camera, right drag moves it, the wheel or a
// middle drag zooms; with Shift the drags turn about and move in the
// horizontal plane). It shows one camera large (the free one, or a scene
// camera), another as an inset, text in two corners and marker spheres.
//
// The same picture can be drawn offscreen (Mode::offscreen), without a
// display, for screenshots. The window is GLFW's, on an EGL context so that
// it and the worlds' offscreen contexts (EGL too) switch cleanly on one thread.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "robot/robot_model.h"
#include "sim/image.h"
#include "sim/world.h"

namespace lookat::sim {

/// Keys as the window reports them: GLFW's key codes, in which a letter or
/// digit is its upper-case ASCII code.
namespace key {
inline constexpr int space = 32, escape = 256, enter = 257, tab = 258, backspace = 259, right = 262, left = 263,
                     down = 264, up = 265, page_up = 266, page_down = 267, home = 268, end = 269,
                     f1 = 290, left_bracket = 91, right_bracket = 93, comma = 44, period = 46, minus = 45, equal = 61;
}  // namespace key

/// A marker sphere in the world frame (an action chunk's targets, say).
struct Marker {
  robot::Vec3 p_world;
  float rgba[4] = {0.2f, 0.9f, 0.3f, 0.8f};
  double radius_m = 0.008;
};

/// What one frame shows.
struct ViewerFrame {
  std::optional<View> main;     ///< the large picture's camera; nothing: the free camera
  std::optional<View> inset = View::ego;  ///< the inset's (bottom right), if any
  std::string help_keys;        ///< top left, two columns: keys ...
  std::string help_actions;     ///< ... and what they do, line for line
  std::string status_names;     ///< bottom left, two columns: names ...
  std::string status_values;    ///< ... and their values, line for line
  std::vector<Marker> markers;
};

class Viewer {
 public:
  enum class Mode { window, offscreen };
  /// \brief Opens a window of width x height pixels (Mode::window), or
  /// prepares to draw offscreen at that size (at most the scene's offscreen
  /// buffer, 1280 x 960). Throws std::runtime_error saying what is missing
  /// when no display or no GL exists. Keeps a reference to `world`.
  Viewer(World& world, Mode mode, const std::string& title, int width = 1280, int height = 800);
  ~Viewer();
  Viewer(const Viewer&) = delete;
  Viewer& operator=(const Viewer&) = delete;

  /// \brief Handles the window's events (the mouse moves the free camera);
  /// false once the user has closed it. Always true offscreen.
  bool poll();
  /// \brief Keys pressed since the last call, in order (auto-repeat included).
  std::vector<int> take_key_presses();
  /// \brief Whether a key is held now.
  bool key_held(int key) const;
  bool shift_held() const;

  /// \brief Draws the frame into the window and shows it.
  void draw(const ViewerFrame& frame);
  /// \brief Draws the frame and returns its pixels (rows top to bottom).
  Image capture(const ViewerFrame& frame);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lookat::sim
