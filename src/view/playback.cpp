#include "view/playback.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <stdexcept>
#include <thread>
#include <vector>

#include "base/atomic_file.h"
#include "data/dataset.h"
#include "base/number_text.h"
#include "ik/ik_solver.h"
#include "robot/kinematics.h"
#include "sim/media.h"
#include "sim/viewer.h"
#include "sim/world.h"
#include "spaces/spaces.h"

namespace lookat::view {
namespace fs = std::filesystem;

namespace {

using base::fixed;

constexpr double kDt = 1.0 / sim::kControlHz;

// The cameras C and V cycle through; nothing is the free camera (C) or no inset (V).
const std::vector<std::optional<sim::View>> kMainCameras = {std::nullopt, sim::View::overview, sim::View::top,
                                                            sim::View::ego, sim::View::wrist};
const std::vector<std::optional<sim::View>> kInsetCameras = {sim::View::ego, sim::View::wrist, sim::View::overview,
                                                             sim::View::top, std::nullopt};

constexpr const char* kHelpKeys =
    "Space\nLeft  Right\nPgUp  PgDn\nHome  End\n[  ]\nC  V\nN  P\nF1  Esc\nmouse left  right  wheel";
constexpr const char* kHelpActions =
    "play / pause (at the end: again)\na frame back / on\na second back / on\nfirst / last frame\nslower / faster\n"
    "large / inset camera\nnext / previous episode\nhide this help / quit\nrotate  move  zoom";

std::optional<sim::View> parse_main_camera(const std::string& name) {
  if (name == "free") return std::nullopt;
  try {
    return sim::parse_view(name);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string(e.what()) + ", or free (the mouse's camera)");
  }
}

// One episode of a dataset, posed frame by frame in a world of its task.
class Player {
 public:
  Player(const fs::path& file, const robot::RobotModel& model)
      : reader_(file), world_(reader_.info().task, model, settings(reader_.info())), solver_(world_.model()) {}

  int episodes() const { return reader_.info().num_demos; }
  const data::DatasetInfo& info() const { return reader_.info(); }
  sim::World& world() { return world_; }
  const data::Episode& episode() const { return episode_; }
  int index() const { return index_; }
  int frames() const { return episode_.length(); }

  void open(int index) {
    episode_ = reader_.episode(index, false);
    index_ = index;
    world_.reset(episode_.seed);
    chunk_targets_.clear();
  }

  int index_of_seed(std::uint64_t seed) const {
    for (int i = 0; i < episodes(); ++i) {
      if (reader_.episode(i, false).seed == seed) return i;
    }
    throw std::invalid_argument("no episode of seed " + std::to_string(seed) + " in this dataset (" +
                                std::to_string(episodes()) + " episodes; lookat inspect lists their seeds)");
  }

  void pose(int frame) { world_.set_pose(episode_.qpos[frame], episode_.object[frame]); }

  /// Where each action of the chunk executing at `frame` puts the gripper.
  std::vector<sim::Marker> chunk_markers(int frame) {
    const data::PredictedChunks& c = episode_.chunks;
    if (c.empty()) return {};
    const auto after = std::upper_bound(c.steps.begin(), c.steps.end(), static_cast<long long>(frame));
    if (after == c.steps.begin()) return {};
    const size_t chunk = static_cast<size_t>(after - c.steps.begin()) - 1;
    auto [it, fresh] = chunk_targets_.try_emplace(chunk);
    if (fresh) {
      const spaces::Space& space = spaces::by_name(c.space);
      robot::Config c_now = episode_.qpos[c.steps[chunk]];
      for (int j = 0; j < c.horizon; ++j) {
        const Eigen::Map<const Eigen::VectorXd> x(c.actions.data() + (chunk * c.horizon + j) * c.dim, c.dim);
        c_now = spaces::decode(space, solver_, x, c_now).q;
        it->second.push_back(robot::forward_kinematics(world_.model(), c_now).tcp.p_world);
      }
    }
    std::vector<sim::Marker> markers;
    const auto& targets = it->second;
    for (size_t j = 0; j < targets.size(); ++j) {
      sim::Marker m;
      m.p_world = targets[j];
      const float along = targets.size() > 1 ? static_cast<float>(j) / (targets.size() - 1) : 0.0f;
      m.rgba[0] = 0.1f;  // green at the chunk's first action, blue at its last
      m.rgba[1] = 0.9f - 0.6f * along;
      m.rgba[2] = 0.2f + 0.7f * along;
      markers.push_back(m);
    }
    return markers;
  }

  std::string status_names() const {
    return std::string("task\n") + (episode_.source == "policy" ? "rollout" : "demo") +
           "\nseed\nsource\nframe\ntime\nsuccess" + (episode_.chunks.empty() ? "" : "\nchunk");
  }
  std::string status_values(int frame, double speed, bool playing, int frames_shown) const {
    std::string values = info().task + "\n" + std::to_string(index_ + 1) + " of " + std::to_string(episodes()) +
                         "\n" + std::to_string(episode_.seed) + "\n" + episode_.source + "\n" +
                         std::to_string(frame) + " of " + std::to_string(frames() - 1) + "\n" +
                         fixed(frame * kDt, 2) + " s  x" + fixed(speed, speed < 1 ? 3 : 0) +
                         (playing ? "" : " (paused)") + "\n" + (episode_.success ? "yes" : "no");
    if (!episode_.chunks.empty()) values += "\n" + std::to_string(frames_shown) + " actions, green first";
    return values;
  }

 private:
  static sim::WorldSettings settings(const data::DatasetInfo& info) {
    sim::WorldSettings s;
    if (info.image_width > 0) {
      s.image_width = info.image_width;
      s.image_height = info.image_height;
    }
    return s;
  }

  data::DatasetReader reader_;
  sim::World world_;
  ik::Solver solver_;
  data::Episode episode_;
  int index_ = 0;
  std::map<size_t, std::vector<robot::Vec3>> chunk_targets_;
};

int first_episode(const Player& player, const ViewOptions& o) {
  if (o.demo && o.rollout) throw std::invalid_argument("give --demo or --rollout, not both");
  if (o.rollout) return player.index_of_seed(*o.rollout);
  const int demo = o.demo.value_or(0);
  if (demo < 0 || demo >= player.episodes()) {
    throw std::invalid_argument("--demo " + std::to_string(demo) + " is not in the dataset: its episodes are 0 to " +
                                std::to_string(player.episodes() - 1));
  }
  return demo;
}

void check_frame(const Player& player, int frame) {
  if (frame < 0 || frame >= player.frames()) {
    throw std::invalid_argument("--frame " + std::to_string(frame) + " is not in the episode: its frames are 0 to " +
                                std::to_string(player.frames() - 1));
  }
}

}  // namespace

fs::path find_dataset(const fs::path& source) {
  std::error_code ec;
  if (!fs::exists(source, ec)) throw std::runtime_error(source.string() + " does not exist");
  if (!fs::is_directory(source, ec)) return source;
  if (fs::exists(source / "rollouts.h5")) return source / "rollouts.h5";
  std::vector<fs::path> found;
  if (fs::is_directory(source / "eval")) {
    for (const auto& entry : fs::directory_iterator(source / "eval")) {
      if (fs::exists(entry.path() / "rollouts.h5")) found.push_back(entry.path());
    }
  }
  std::sort(found.begin(), found.end());
  if (found.size() == 1) return found.front() / "rollouts.h5";
  if (found.empty()) {
    throw std::runtime_error(source.string() + " holds no saved rollouts (rollouts.h5): evaluate with lookat eval " +
                             source.string() + " --save-rollouts, or pass a dataset file");
  }
  std::string names;
  for (const auto& f : found) names += "\n  " + f.string();
  throw std::runtime_error(source.string() + " has saved rollouts of several evaluations; pass one of them:" + names);
}

void screenshot(const ViewOptions& o) {
  base::refuse_to_overwrite(o.screenshot, o.force);
  const std::optional<sim::View> main = parse_main_camera(o.camera);
  Player player(find_dataset(o.source), robot::required(o.model, "lookat view"));
  player.open(first_episode(player, o));
  check_frame(player, o.frame);
  player.pose(o.frame);
  sim::Viewer viewer(player.world(), sim::Viewer::Mode::offscreen, "", o.width, o.height);
  sim::ViewerFrame frame;
  frame.main = main;
  frame.markers = player.chunk_markers(o.frame);
  frame.status_names = player.status_names();
  frame.status_values = player.status_values(o.frame, 1.0, false, static_cast<int>(frame.markers.size()));
  sim::write_png(o.screenshot, viewer.capture(frame));
}

void play(const ViewOptions& o, const std::function<bool()>& stop) {
  Player player(find_dataset(o.source), robot::required(o.model, "lookat view"));
  player.open(first_episode(player, o));
  check_frame(player, o.frame);
  sim::Viewer viewer(player.world(), sim::Viewer::Mode::window, "lookat view: " + o.source.string(), o.width, o.height);
  const std::optional<sim::View> first_main = parse_main_camera(o.camera);
  size_t main = std::find(kMainCameras.begin(), kMainCameras.end(), first_main) - kMainCameras.begin();
  size_t inset = 0;
  bool playing = true, help = true;
  double speed = 1.0, t = o.frame * kDt;  // t: the episode's time shown
  auto last = std::chrono::steady_clock::now();
  while (viewer.poll() && !(stop && stop())) {
    const int last_frame = player.frames() - 1;
    for (int key : viewer.take_key_presses()) {
      const int at = static_cast<int>(t / kDt + 1e-6);
      switch (key) {
        case sim::key::escape: return;
        case sim::key::space:
          if (!playing && at >= last_frame) t = 0;  // at the end: from the start again
          playing = !playing;
          break;
        case sim::key::right: playing = false; t = std::min(at + 1, last_frame) * kDt; break;
        case sim::key::left: playing = false; t = std::max(at - 1, 0) * kDt; break;
        case sim::key::page_down: t = std::min(t + 1.0, last_frame * kDt); break;
        case sim::key::page_up: t = std::max(t - 1.0, 0.0); break;
        case sim::key::home: t = 0; break;
        case sim::key::end: t = last_frame * kDt; break;
        case sim::key::left_bracket: speed = std::max(speed / 2, 0.125); break;
        case sim::key::right_bracket: speed = std::min(speed * 2, 8.0); break;
        case 'C': main = (main + 1) % kMainCameras.size(); break;
        case 'V': inset = (inset + 1) % kInsetCameras.size(); break;
        case sim::key::f1: help = !help; break;
        case 'N':
        case 'P':
          player.open((player.index() + (key == 'N' ? 1 : player.episodes() - 1)) % player.episodes());
          t = 0;
          break;
        default: break;
      }
    }
    const auto now = std::chrono::steady_clock::now();
    const double elapsed = std::chrono::duration<double>(now - last).count();
    last = now;
    if (playing) {
      t += elapsed * speed;
      if (t >= (player.frames() - 1) * kDt) {
        t = (player.frames() - 1) * kDt;
        playing = false;  // stops at the end; Space plays it again from there, Home from the start
      }
    }
    const int frame_index = std::clamp(static_cast<int>(t / kDt + 1e-6), 0, player.frames() - 1);
    player.pose(frame_index);
    sim::ViewerFrame frame;
    frame.main = kMainCameras[main];
    frame.inset = kInsetCameras[inset];
    frame.help_keys = help ? kHelpKeys : "";
    frame.help_actions = help ? kHelpActions : "";
    frame.markers = player.chunk_markers(frame_index);
    frame.status_names = player.status_names();
    frame.status_values = player.status_values(frame_index, speed, playing, static_cast<int>(frame.markers.size()));
    viewer.draw(frame);
    std::this_thread::sleep_until(now + std::chrono::milliseconds(30));
  }
}

}  // namespace lookat::view
