#include "eval/evaluate.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "base/atomic_file.h"
#include "data/dataset.h"
#include "base/test_seam.h"
#include "data/provenance.h"
#include "eval/policy_actor.h"
#include "policy/policy.h"
#include "sim/media.h"

namespace lookat::eval {
namespace fs = std::filesystem;

namespace {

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
                                                 {"frame_stride", net.config().frame_stride},
                                                 {"viewpoint", to_string(o.ablation.viewpoint)},
                                                 {"image", to_string(o.ablation.image)}}}}
                      .dump();
  info.version = data::lookat_commit();
  data::merge_episode_files(out / "rollouts.h5", parts, info);
  fs::remove_all(out / "rollouts.parts");
}

}  // namespace

Summary evaluate(const EvalOptions& o, const std::function<void(const EvalProgress&)>& on_rollout,
                 const std::function<bool()>& stop, bool* interrupted) {
  if (o.episodes <= 0) throw std::invalid_argument("--episodes must be at least 1");
  if (o.workers <= 0) throw std::invalid_argument("--workers must be at least 1");
  const robot::RobotModel& model = robot::required(o.model, "lookat eval");
  policy::Policy net(o.run_dir, o.checkpoint);
  std::vector<std::uint64_t> seeds;
  for (int i = 0; i < o.episodes; ++i) seeds.push_back(o.first_seed + i);
  const Actor actor = actor_of(net, model, seeds, o.run_dir.string());  // refuses another robot's, and training seeds
  if (o.ablation.image == ImageContent::other_rollout && o.donor.empty()) {
    throw std::invalid_argument("--image other-rollout shows another rollout's images: name the evaluation that saved "
                                "them with --donor DIR (lookat eval RUN --save-rollouts --out DIR)");
  }
  if (o.ablation.image != ImageContent::other_rollout && !o.donor.empty()) {
    throw std::invalid_argument("--donor gives the images of --image other-rollout; drop it or pass --image other-rollout");
  }
  const DonorRollouts donors =
      o.donor.empty() ? DonorRollouts{} : load_donor_rollouts(o.donor, net.task());
  const std::string checkpoint_name = o.checkpoint == "latest" ? "latest" : "epoch_" + o.checkpoint;
  const fs::path out = o.out.empty() ? o.run_dir / "eval" / eval_folder_name(checkpoint_name, o.ablation) : o.out;
  const fs::path csv = out / data::kRolloutTableFile;
  base::refuse_to_overwrite(out / "summary.json", o.force, "evaluate again");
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
    std::string kept = data::rollout_table_header();
    if (o.resume) {
      for (const Rollout& r : data::read_rollout_table(csv)) {
        if (finished.emplace(r.seed, r).second) kept += data::rollout_table_row(r);
      }
    }
    base::write_file_atomically(csv, kept, /*force=*/true);
  }
  std::ofstream csv_out(csv, std::ios::app);
  EvalProgress progress;
  progress.resumed = progress.done = static_cast<int>(finished.size());
  for (const auto& [seed, r] : finished) progress.successes += r.success;

  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::uint64_t> pending;
  for (std::uint64_t seed : seeds) {
    if (!finished.count(seed)) pending.push_back(seed);
  }
  const auto recording = [&](std::uint64_t seed) {
    Recording r;
    if (seed - o.first_seed < static_cast<std::uint64_t>(o.videos)) {
      fs::create_directories(out / "videos");
      r.video = std::make_unique<sim::Mp4Writer>(out / "videos" / ("seed_" + std::to_string(seed) + ".mp4"),
                                                 sim::kControlHz);
    }
    r.keep_episode = o.save_rollouts;
    r.episode.seed = seed;
    r.episode.source = "policy";
    r.episode.camera = net.camera();
    return r;
  };
  const auto on_finished = [&](const Rollout& r, Recording& record) {
    if (o.save_rollouts) {
      record.episode.success = r.success;
      data::write_episode_file(rollout_part(out, r.seed), record.episode);  // before its row: a kept row has its part
    }
    finished[r.seed] = r;
    csv_out << data::rollout_table_row(r) << std::flush;
    if (!csv_out) throw std::runtime_error("cannot write " + csv.string() + " (disk full?); finished rows are kept");
    base::test_seam::kill_point("eval-rollout");
    progress.last = r;
    ++progress.done;
    progress.successes += r.success;
    on_rollout(progress);
  };
  const bool complete = run_rollouts(actor, model, pending, o.workers, o.ablation, &donors, recording, on_finished, stop);
  if (interrupted) *interrupted = !complete;
  Summary s;
  s.task = net.task();
  s.space = std::string(net.space().name);
  s.checkpoint = checkpoint_name;
  s.first_seed = o.first_seed;
  s.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!complete) return s;
  // Finished: the rows in seed order, whatever order the workers ended in.
  std::string rows = data::rollout_table_header();
  for (const auto& [seed, r] : finished) rows += data::rollout_table_row(r);
  csv_out.close();
  base::write_file_atomically(csv, rows, /*force=*/true);
  if (o.save_rollouts) save_rollouts_dataset(out, finished, net, o);
  std::vector<Rollout> all;
  for (int i = 0; i < o.episodes; ++i) all.push_back(finished.at(o.first_seed + i));
  static_cast<Outcome&>(s) = outcome_of(all);
  const int successes = s.successes;
  const bool measured = std::isfinite(s.visible_fraction);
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
                                  {"viewpoint", to_string(o.ablation.viewpoint)},
                                  {"image", to_string(o.ablation.image)},
                                  {"donor", o.donor.empty() ? nlohmann::json() : nlohmann::json(o.donor.string())},
                                  {"commit", data::lookat_commit()}};
  base::write_file_atomically(out / "summary.json", summary.dump(2) + "\n", true);
  return s;
}

}  // namespace lookat::eval
