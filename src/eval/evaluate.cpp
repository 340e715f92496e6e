#include "eval/evaluate.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "data/atomic_file.h"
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

bool execute(const spaces::Space& space, ik::Solver& solver, const Eigen::VectorXd& action, sim::World& world) {
  const spaces::Decoded d = spaces::decode(space, solver, action, world.command());
  world.step(d.q);
  return d.ik.status == ik::Status::converged;
}

namespace {

constexpr const char* kRolloutsHeader = "seed,success,steps,ik_failures\n";

std::string rollout_row(const Rollout& r) {
  return std::to_string(r.seed) + "," + (r.success ? "1" : "0") + "," + std::to_string(r.steps) + "," +
         std::to_string(r.ik_failures) + "\n";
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
    if (row >> r.seed >> c1 >> success >> c2 >> r.steps >> c3 >> r.ik_failures && c1 == ',' && c2 == ',' &&
        c3 == ',' && (success == 0 || success == 1) && r.steps >= 0 && (row >> std::ws).eof()) {
      r.success = success != 0;
      done.push_back(r);
    }
  }
  return done;
}

// One environment being evaluated.
struct Env {
  explicit Env(sim::World w) : world(std::move(w)) {}
  sim::World world;
  std::deque<policy::Observation> history;
  std::deque<Eigen::VectorXd> queued;  // actions of the current chunk still to execute
  ik::Solver solver;                   // one per environment
  Rollout rollout;
  int chunk = 0;
  bool active = false;
  std::unique_ptr<sim::Mp4Writer> video;
};

}  // namespace

Summary evaluate(const EvalOptions& o, const std::function<void(const Rollout&, int)>& on_rollout,
                 const std::function<bool()>& stop, bool* interrupted) {
  if (o.episodes <= 0) throw std::invalid_argument("--episodes must be at least 1");
  if (o.batch <= 0) throw std::invalid_argument("--workers must be at least 1");
  policy::Policy net(o.run_dir, o.checkpoint);
  const spaces::Space& space = spaces::by_name(net.space());
  const std::string checkpoint_name = o.checkpoint == "latest" ? "latest" : "epoch_" + o.checkpoint;
  for (std::uint64_t seed : net.train_seeds()) {
    if (seed >= o.first_seed && seed < o.first_seed + o.episodes) {
      throw std::invalid_argument("seed " + std::to_string(seed) + " was used to collect the training data; choose "
                                  "--seed so that the evaluation seeds are held out");
    }
  }
  const fs::path out = o.run_dir / "eval" / checkpoint_name;
  const fs::path csv = out / "rollouts.csv";
  if (fs::exists(out / "summary.json") && !o.force) {
    throw std::runtime_error((out / "summary.json").string() + " already exists; pass --force to evaluate again");
  }
  if (fs::exists(csv) && !o.resume) {
    if (!o.force) {
      throw std::runtime_error(csv.string() + " holds an interrupted evaluation; pass --resume to continue it or "
                               "--force to start over");
    }
    fs::remove_all(out);
  }
  fs::create_directories(out);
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

  const bool image_mode = net.config().obs == "image";
  const int n_obs = net.config().n_obs_steps;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::uint64_t> pending;
  for (int i = 0; i < o.episodes; ++i) {
    if (!finished.count(o.first_seed + i)) pending.push_back(o.first_seed + i);
  }
  std::reverse(pending.begin(), pending.end());  // pop_back gives them in order
  sim::WorldSettings settings;
  if (image_mode) settings = {net.image_width(), net.image_height(), false};
  std::vector<std::unique_ptr<Env>> envs;
  for (int i = 0; i < std::min<int>(o.batch, static_cast<int>(pending.size())); ++i) {
    envs.push_back(std::make_unique<Env>(sim::World(net.task(), settings)));
  }
  const auto observe = [&](Env& e) {
    policy::Observation obs;
    obs.state = spaces::encode(space, robot::default_model(), e.world.configuration());
    if (!image_mode) {
      const std::vector<double> objects = e.world.object_state();
      Eigen::VectorXd full(obs.state.size() + objects.size());
      full << obs.state, Eigen::Map<const Eigen::VectorXd>(objects.data(), objects.size());
      obs.state = full;
    }
    // One ego render serves the policy and the video.
    sim::Image ego;
    if (image_mode || e.video) ego = e.world.render(sim::View::ego);
    if (image_mode) obs.ego_rgb = ego.rgb;
    if (e.video) {
      e.video->add(sim::video_frame(ego, e.world.render(sim::View::overview, sim::kOverviewWidth, sim::kVideoHeight)));
    }
    e.history.push_back(std::move(obs));
    while (static_cast<int>(e.history.size()) > n_obs) e.history.pop_front();
  };
  const auto start = [&](Env& e) {
    e.rollout = Rollout{pending.back(), false, 0, 0};
    pending.pop_back();
    e.world.reset(e.rollout.seed);
    e.history.clear();
    e.queued.clear();
    e.chunk = 0;
    e.active = true;
    const int index = static_cast<int>(e.rollout.seed - o.first_seed);
    if (index < o.videos) {
      fs::create_directories(out / "videos");
      e.video = std::make_unique<sim::Mp4Writer>(out / "videos" / ("seed_" + std::to_string(e.rollout.seed) + ".mp4"),
                                                 sim::kControlHz);
    }
    observe(e);
    while (static_cast<int>(e.history.size()) < n_obs) e.history.push_front(e.history.front());
  };
  const auto finish = [&](Env& e) {
    e.active = false;
    if (e.video) {
      e.video->finish();
      e.video.reset();
    }
    finished[e.rollout.seed] = e.rollout;
    csv_out << rollout_row(e.rollout) << std::flush;
    if (!csv_out) throw std::runtime_error("cannot write " + csv.string() + " (disk full?); finished rows are kept");
    on_rollout(e.rollout, static_cast<int>(finished.size()));
  };
  for (auto& e : envs) start(*e);
  bool stopped = false;
  while (std::any_of(envs.begin(), envs.end(), [](const auto& e) { return e->active; })) {
    if (stop()) {
      stopped = true;
      break;
    }
    // Batch the environments whose chunk has run out.
    std::vector<Env*> asking;
    for (auto& e : envs) {
      if (e->active && e->queued.empty()) asking.push_back(e.get());
    }
    if (!asking.empty()) {
      std::vector<std::vector<policy::Observation>> histories;
      std::vector<std::uint64_t> noise_seeds;
      for (Env* e : asking) {
        histories.emplace_back(e->history.begin(), e->history.end());
        noise_seeds.push_back(e->rollout.seed * 1000003ULL + static_cast<std::uint64_t>(e->chunk++));
      }
      const auto chunks = net.act(histories, noise_seeds);
      for (size_t i = 0; i < asking.size(); ++i) asking[i]->queued.assign(chunks[i].begin(), chunks[i].end());
    }
    for (auto& e : envs) {
      if (!e->active) continue;
      const Eigen::VectorXd action = e->queued.front();
      e->queued.pop_front();
      e->rollout.ik_failures += !execute(space, e->solver, action, e->world);
      ++e->rollout.steps;
      if (e->world.success() || e->rollout.steps >= e->world.episode_limit()) {
        e->rollout.success = e->world.success();
        finish(*e);
        if (!pending.empty()) start(*e);
      } else {
        observe(*e);
      }
    }
  }
  if (interrupted) *interrupted = stopped;
  Summary s;
  s.task = net.task();
  s.space = net.space();
  s.checkpoint = checkpoint_name;
  s.first_seed = o.first_seed;
  s.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (stopped) return s;
  int successes = 0;
  double sum = 0, sum_sq = 0;
  for (int i = 0; i < o.episodes; ++i) {
    const Rollout& r = finished.at(o.first_seed + i);
    if (r.success) {
      ++successes;
      sum += r.steps;
      sum_sq += static_cast<double>(r.steps) * r.steps;
    }
  }
  s.episodes = o.episodes;
  s.success_rate = static_cast<double>(successes) / o.episodes;
  s.success_ci95 = wilson_interval(successes, o.episodes);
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
                                  {"duration_mean_steps", successes ? nlohmann::json(s.duration_mean_steps) : nlohmann::json()},
                                  {"duration_std_steps", successes ? nlohmann::json(s.duration_std_steps) : nlohmann::json()},
                                  {"wall_s", s.wall_s}};
  data::write_file_atomically(out / "summary.json", summary.dump(2) + "\n", true);
  return s;
}

}  // namespace lookat::eval
