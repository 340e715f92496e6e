#include "eval/evaluate.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <atomic>
#include <deque>
#include <exception>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "data/atomic_file.h"
#include "data/dataset.h"
#include "data/kill_point.h"
#include "data/provenance.h"
#include "observation/observation.h"
#include "policy/clock.h"
#include "policy/policy.h"
#include "sim/media.h"

namespace lookat::eval {
namespace fs = std::filesystem;

std::pair<double, double> wilson_interval(int k, int n, double z) {
  if (n <= 0) return {0.0, 1.0};
  const double p = static_cast<double>(k) / n, z2 = z * z;
  const double denominator = 1.0 + z2 / n;
  const double centre = (p + z2 / (2.0 * n)) / denominator;
  const double half = z * std::sqrt(p * (1.0 - p) / n + z2 / (4.0 * n * n)) / denominator;
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

namespace {

constexpr const char* kRolloutsHeader = "seed,success,steps,ik_failures,target_in_view\n";

std::string rollout_row(const Rollout& r) {
  char in_view[32] = "";
  if (std::isfinite(r.target_in_view)) std::snprintf(in_view, sizeof in_view, "%.17g", r.target_in_view);  // exact: a resume reads it back
  return std::to_string(r.seed) + "," + (r.success ? "1" : "0") + "," + std::to_string(r.steps) + "," +
         std::to_string(r.ik_failures) + "," + in_view + "\n";
}

// The finished rollouts of an interrupted evaluation. A process killed while
// writing leaves a torn last row: only complete, well-formed rows count.
std::vector<Rollout> read_rollouts(const fs::path& csv) {
  std::vector<Rollout> done;
  std::ifstream in(csv);
  std::stringstream text;
  text << in.rdbuf();
  std::string line;
  std::getline(text, line);  // header
  while (std::getline(text, line)) {
    if (text.eof()) break;  // no newline after it: torn
    Rollout r;
    int success = 0;
    std::istringstream row(line);
    char c1 = 0, c2 = 0, c3 = 0;
    if (!(row >> r.seed >> c1 >> success >> c2 >> r.steps >> c3 >> r.ik_failures) || c1 != ',' || c2 != ',' ||
        c3 != ',' || (success != 0 && success != 1) || r.steps < 0) {
      continue;
    }
    // target_in_view: absent in rows of older versions, empty when not measured.
    if (row.peek() == ',') {
      row.get();
      double in_view = 0;
      if (row >> in_view) r.target_in_view = in_view;
      row.clear();
    }
    if (!(row >> std::ws).eof()) continue;
    r.success = success != 0;
    done.push_back(r);
  }
  return done;
}

fs::path rollout_part(const fs::path& out, std::uint64_t seed) {
  return out / "rollouts.parts" / ("seed_" + std::to_string(seed) + ".h5");
}

// The finished rollouts' parts merged in seed order into rollouts.h5. A
// rollout finished by an earlier invocation without --save-rollouts has no
// part; then the dataset lacks it, and a message says so.
void save_rollouts_dataset(const fs::path& out, const std::map<std::uint64_t, Rollout>& finished,
                           const policy::Policy& net, const EvalOptions& o) {
  std::vector<fs::path> parts;
  for (const auto& [seed, r] : finished) {
    if (fs::exists(rollout_part(out, seed))) parts.push_back(rollout_part(out, seed));
  }
  if (parts.size() < finished.size()) {
    throw std::runtime_error(std::to_string(finished.size() - parts.size()) + " finished rollouts in " + out.string() +
                             " were not saved (run before --save-rollouts); evaluate again with --force "
                             "--save-rollouts");
  }
  data::DatasetInfo info;
  info.task = net.task();
  info.camera = net.camera();
  info.control_hz = sim::kControlHz;
  info.object_labels = sim::World(net.task(), *o.model).object_labels();
  info.env_args = nlohmann::json{{"env_name", net.task()},
                                 {"type", "lookat-eval"},
                                 {"env_kwargs", {{"policy", o.run_dir.string()}, {"space", std::string(net.space().name)},
                                                 {"first_seed", o.first_seed}, {"episodes", o.episodes},
                                                 {"viewpoint", to_string(o.viewpoint)}}}}
                      .dump();
  info.version = data::lookat_commit();
  data::merge_episode_files(out / "rollouts.h5", parts, info);
  fs::remove_all(out / "rollouts.parts");
}

// A rollout's record keeps each chunk as the policy predicted it.
void keep_chunk(data::PredictedChunks& kept, const spaces::Space& space, long step,
                const std::vector<Eigen::VectorXd>& chunk) {
  if (kept.empty()) {
    kept.space = std::string(space.name);
    kept.horizon = static_cast<int>(chunk.size());
    kept.dim = chunk.empty() ? 0 : static_cast<int>(chunk.front().size());
  }
  kept.steps.push_back(step);
  for (const Eigen::VectorXd& action : chunk) kept.actions.insert(kept.actions.end(), action.begin(), action.end());
}

// One rollout in closed loop: observe every `stride` control steps (every
// step into the video), ask the network when the chunk has run out, reach
// each action over `stride` steps. Returns nothing when stopped.
std::optional<Rollout> run_rollout(policy::Policy& net, const spaces::Space& space, const robot::RobotModel& model,
                                   sim::World& world,
                                   ik::Solver& solver, std::uint64_t seed, const Viewpoint& viewpoint,
                                   sim::Mp4Writer* video, const std::function<bool()>& stop,
                                   data::Episode* record) {
  // The control step from which the viewpoint arm holds its pose.
  const long hold_from = viewpoint.hold ? std::lround(viewpoint.hold_after_s * sim::kControlHz)
                                        : std::numeric_limits<long>::max();
  const policy::ObsMode mode = net.config().obs;
  const bool image_mode = observation::uses_image(mode);
  const sim::View camera = sim::parse_view(net.camera());  // the policy's: ego, or a fixed-camera baseline's
  const bool sees_through_camera = policy::through_camera(mode);
  const policy::PolicyClock clock(net.config());
  Rollout rollout{seed, false, 0, 0};
  std::vector<double> target_fractions;  // at each policy frame
  policy::ObservationHistory<policy::Observation> history(clock);
  std::deque<Eigen::VectorXd> queued;  // actions of the current chunk still to execute
  std::deque<robot::Config> commands;  // control steps of the current action still to send
  world.reset(seed);
  const auto observe = [&] {
    const bool policy_frame = clock.is_policy_frame(rollout.steps);
    if (!policy_frame && !video) return;
    // One render of the policy's camera serves the policy and the video.
    sim::Image seen;
    if ((image_mode && policy_frame) || video) seen = world.render(camera);
    if (video) video->add(sim::video_frame(seen, world.render(sim::View::overview, sim::kOverviewWidth, sim::kVideoHeight)));
    if (!policy_frame) return;
    // Only where the policy sees through the camera: privileged rollouts render nothing (and need no GL).
    if (sees_through_camera) target_fractions.push_back(world.target_visible_fraction(camera));
    const std::vector<double> objects = world.object_state();
    const std::vector<double> visible = observation::uses_visible(mode) ? world.visible_state(camera) : std::vector<double>();
    const std::span<const std::uint8_t> image = image_mode ? std::span<const std::uint8_t>(seen.rgb) : std::span<const std::uint8_t>();
    history.push(observation::observe(mode, space, model, {world.configuration(), objects, image, visible}));
  };
  observe();
  for (int chunk = 0;; ) {
    if (stop()) return std::nullopt;
    if (queued.empty() && commands.empty()) {
      const std::uint64_t noise_seed = seed * 1000003ULL + static_cast<std::uint64_t>(chunk++);
      const auto chunks = net.act({history.frames()}, {noise_seed});
      queued.assign(chunks[0].begin(), chunks[0].end());
      if (record) keep_chunk(record->chunks, space, rollout.steps, chunks[0]);
    }
    if (commands.empty()) {
      const Move m = plan_move(space, solver, queued.front(), world.command(), clock.stride(), rollout.steps >= hold_from);
      queued.pop_front();
      rollout.ik_failures += !m.converged;
      commands.assign(m.commands.begin(), m.commands.end());
    }
    if (record) {
      record->qpos.push_back(world.configuration());
      record->object.push_back(world.object_state());
      record->actions.push_back(commands.front());
    }
    world.step(commands.front());
    commands.pop_front();
    ++rollout.steps;
    if (world.success() || rollout.steps >= world.episode_limit()) {
      rollout.success = world.success();
      if (sees_through_camera) rollout.target_in_view = sim::summarise_target_in_view(target_fractions).in_view_share();
      return rollout;
    }
    observe();
  }
}

}  // namespace

Summary evaluate(const EvalOptions& o, const std::function<void(const EvalProgress&)>& on_rollout,
                 const std::function<bool()>& stop, bool* interrupted) {
  if (o.episodes <= 0) throw std::invalid_argument("--episodes must be at least 1");
  if (o.workers <= 0) throw std::invalid_argument("--workers must be at least 1");
  const robot::RobotModel& model = robot::required(o.model, "lookat eval");
  policy::Policy net(o.run_dir, o.checkpoint);
  if (const std::string trained_for = net.robot_model_hash();
      !trained_for.empty() && trained_for != data::robot_model_hash(model)) {
    throw std::invalid_argument(o.run_dir.string() + " was trained for another robot (robot_model_hash " + trained_for +
                                ", this robot's is " + data::robot_model_hash(model) +
                                "); evaluate it with the robot it was trained for, or train it again on this one");
  }
  const spaces::Space& space = net.space();
  const std::string checkpoint_name = o.checkpoint == "latest" ? "latest" : "epoch_" + o.checkpoint;
  for (std::uint64_t seed : net.train_seeds()) {
    if (seed >= o.first_seed && seed < o.first_seed + o.episodes) {
      throw std::invalid_argument("seed " + std::to_string(seed) + " was used to collect the training data; choose "
                                  "--seed so that the evaluation seeds are held out");
    }
  }
  const fs::path out = o.out.empty() ? o.run_dir / "eval" / eval_folder_name(checkpoint_name, o.viewpoint) : o.out;
  const fs::path csv = out / "rollouts.csv";
  data::refuse_to_overwrite(out / "summary.json", o.force, "evaluate again");
  if (fs::exists(csv) && !o.resume) {
    if (!o.force) {
      throw std::runtime_error(csv.string() + " holds an interrupted evaluation; pass --resume to continue it or "
                               "--force to start over");
    }
    fs::remove_all(out);
  }
  fs::create_directories(out);
  if (o.save_rollouts) fs::create_directories(out / "rollouts.parts");
  std::map<std::uint64_t, Rollout> finished;
  {
    // Start from a clean file holding exactly the finished rows.
    std::string kept = kRolloutsHeader;
    if (o.resume) {
      for (const Rollout& r : read_rollouts(csv)) {
        if (finished.emplace(r.seed, r).second) kept += rollout_row(r);
      }
    }
    data::write_file_atomically(csv, kept, /*force=*/true);
  }
  std::ofstream csv_out(csv, std::ios::app);
  EvalProgress progress;
  progress.resumed = progress.done = static_cast<int>(finished.size());
  for (const auto& [seed, r] : finished) progress.successes += r.success;

  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::uint64_t> pending;
  for (int i = 0; i < o.episodes; ++i) {
    if (!finished.count(o.first_seed + i)) pending.push_back(o.first_seed + i);
  }
  std::reverse(pending.begin(), pending.end());  // pop_back gives them in order
  sim::WorldSettings settings;
  if (observation::uses_image(net.config().obs)) settings = {net.image_width(), net.image_height(), false};

  // Workers take the next seed until none is left; each has its own world and
  // solver and one libtorch thread, and the network is only read, so a
  // rollout's result does not depend on the number of workers.
  std::mutex mutex;  // guards pending, finished, csv_out, progress, on_rollout, failure
  std::exception_ptr failure;
  std::atomic<bool> stopped = false, failed = false;  // read by every worker at each step, without the lock
  const auto work = [&] {
    try {
      policy::set_thread_count(1);
      sim::World world(net.task(), model, settings);
      ik::Solver solver(model);
      for (;;) {
        std::uint64_t seed = 0;
        {
          const std::lock_guard lock(mutex);
          if (pending.empty() || failed || stopped) return;
          seed = pending.back();
          pending.pop_back();
        }
        std::unique_ptr<sim::Mp4Writer> video;
        if (seed - o.first_seed < static_cast<std::uint64_t>(o.videos)) {
          fs::create_directories(out / "videos");
          video = std::make_unique<sim::Mp4Writer>(out / "videos" / ("seed_" + std::to_string(seed) + ".mp4"),
                                                   sim::kControlHz);
        }
        const auto stop_now = [&] { return stopped || failed || stop(); };
        data::Episode record;
        record.seed = seed;
        record.source = "policy";
        record.camera = net.camera();
        const std::optional<Rollout> r = run_rollout(net, space, model, world, solver, seed, o.viewpoint,
                                                     video.get(), stop_now, o.save_rollouts ? &record : nullptr);
        if (!r) {
          stopped = true;
          return;
        }
        if (video) video->finish();
        if (o.save_rollouts) {
          record.success = r->success;
          data::write_episode_file(rollout_part(out, seed), record);  // before its row: a kept row has its part
        }
        const std::lock_guard lock(mutex);
        finished[seed] = *r;
        csv_out << rollout_row(*r) << std::flush;
        if (!csv_out) throw std::runtime_error("cannot write " + csv.string() + " (disk full?); finished rows are kept");
        data::kill_point("eval-rollout");
        progress.last = *r;
        ++progress.done;
        progress.successes += r->success;
        on_rollout(progress);
      }
    } catch (...) {
      const std::lock_guard lock(mutex);
      if (!failure) failure = std::current_exception();
      failed = true;
    }
  };
  {
    std::vector<std::jthread> workers;
    for (int i = 1; i < std::min<int>(o.workers, static_cast<int>(pending.size())); ++i) workers.emplace_back(work);
    work();
  }
  if (failure) std::rethrow_exception(failure);
  if (interrupted) *interrupted = stopped;
  Summary s;
  s.task = net.task();
  s.space = std::string(net.space().name);
  s.checkpoint = checkpoint_name;
  s.first_seed = o.first_seed;
  s.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (stopped) return s;
  // Finished: the rows in seed order, whatever order the workers ended in.
  std::string rows = kRolloutsHeader;
  for (const auto& [seed, r] : finished) rows += rollout_row(r);
  csv_out.close();
  data::write_file_atomically(csv, rows, /*force=*/true);
  if (o.save_rollouts) save_rollouts_dataset(out, finished, net, o);
  int successes = 0, early_successes = 0, measured = 0;
  double sum = 0, sum_sq = 0, in_view = 0;
  for (int i = 0; i < o.episodes; ++i) {
    const Rollout& r = finished.at(o.first_seed + i);
    if (std::isfinite(r.target_in_view)) {
      ++measured;
      in_view += r.target_in_view;
    }
    if (r.success) {
      ++successes;
      early_successes += r.steps <= kPaperEpisodeLimit;
      sum += r.steps;
      sum_sq += static_cast<double>(r.steps) * r.steps;
    }
  }
  s.episodes = o.episodes;
  s.success_rate = static_cast<double>(successes) / o.episodes;
  s.success_ci95 = wilson_interval(successes, o.episodes);
  s.success_rate_paper_limit = static_cast<double>(early_successes) / o.episodes;
  s.visible_fraction = measured ? in_view / measured : std::numeric_limits<double>::quiet_NaN();
  if (successes > 0) {
    s.duration_mean_steps = sum / successes;
    s.duration_std_steps = std::sqrt(std::max(0.0, sum_sq / successes - s.duration_mean_steps * s.duration_mean_steps));
  }
  const nlohmann::json summary = {{"task", s.task},
                                  {"space", s.space},
                                  {"checkpoint", s.checkpoint},
                                  {"epoch", net.epoch()},
                                  {"episodes", s.episodes},
                                  {"first_seed", s.first_seed},
                                  {"success_rate", s.success_rate},
                                  {"success_ci95", {s.success_ci95.first, s.success_ci95.second}},
                                  {"paper_episode_limit", kPaperEpisodeLimit},
                                  {"success_rate_within_paper_limit", s.success_rate_paper_limit},
                                  {"duration_mean_steps", successes ? nlohmann::json(s.duration_mean_steps) : nlohmann::json()},
                                  {"duration_std_steps", successes ? nlohmann::json(s.duration_std_steps) : nlohmann::json()},
                                  {"visible_fraction", measured ? nlohmann::json(s.visible_fraction) : nlohmann::json()},
                                  {"visible_fraction_camera", net.camera()},
                                  {"camera", net.camera()},
                                  {"wall_s", s.wall_s},
                                  {"obs", policy::to_string(net.config().obs)},
                                  {"viewpoint", to_string(o.viewpoint)},
                                  {"commit", data::lookat_commit()}};
  data::write_file_atomically(out / "summary.json", summary.dump(2) + "\n", true);
  return s;
}

}  // namespace lookat::eval
