#include "expert/collect.h"


#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <thread>

#include "base/atomic_file.h"
#include "data/provenance.h"
#include "data/dataset.h"
#include "base/test_seam.h"
#include "expert/expert.h"
#include "sim/world.h"

namespace lookat::expert {
namespace fs = std::filesystem;
namespace {

std::string attempt_name(int attempt, const char* extension) {
  char name[64];
  std::snprintf(name, sizeof name, "attempt_%06d%s", attempt, extension);
  return name;
}

nlohmann::json manifest_of(const CollectOptions& o) {
  nlohmann::json m = {{"task", o.task},
                      {"seed", o.seed},
                      {"episodes", o.episodes},
                      {"image_width", o.image_width},
                      {"image_height", o.image_height},
                      {"robot_model_hash", data::robot_model_hash(*o.model)}};
  if (o.camera != sim::View::ego) m["camera"] = sim::view_name(o.camera);  // older manifests have ego images
  return m;
}

// Which attempts an interrupted collection already finished.
void scan_parts(const fs::path& folder, std::set<int>& succeeded, std::set<int>& failed) {
  for (const auto& entry : fs::directory_iterator(folder)) {
    const std::string name = entry.path().filename().string();
    int attempt = -1;
    char extension[16] = "";
    if (std::sscanf(name.c_str(), "attempt_%d.%15s", &attempt, extension) == 2 && attempt >= 0) {
      if (std::string(extension) == "h5") succeeded.insert(attempt);
      if (std::string(extension) == "failed") failed.insert(attempt);
    }
  }
}

void validate(const CollectOptions& o) {
  robot::required(o.model, "lookat collect");
  const auto& tasks = sim::task_names();
  if (std::find(tasks.begin(), tasks.end(), o.task) == tasks.end()) {
    std::string names;
    for (const auto& t : tasks) names += (names.empty() ? "" : ", ") + t;
    throw std::invalid_argument("unknown task '" + o.task + "'; choose one of " + names);
  }
  if (o.episodes <= 0) throw std::invalid_argument("--episodes must be at least 1, got " + std::to_string(o.episodes));
  if (o.workers <= 0) throw std::invalid_argument("--workers must be at least 1, got " + std::to_string(o.workers));
  if (o.image_width <= 0 || o.image_height <= 0) {
    throw std::invalid_argument("--image must be WxH with positive sizes, got " + std::to_string(o.image_width) + "x" +
                                std::to_string(o.image_height));
  }
  if (o.out.empty()) throw std::invalid_argument("--out is required");
  const fs::path folder = o.out.has_parent_path() ? o.out.parent_path() : fs::path(".");
  if (!fs::is_directory(folder)) {
    throw std::invalid_argument("cannot write " + o.out.string() + ": folder " + folder.string() + " does not exist");
  }
}

}  // namespace

fs::path parts_folder(const fs::path& out) { return fs::path(out.string() + ".parts"); }

data::DatasetInfo dataset_info(const std::string& task, const robot::RobotModel& model, int image_width,
                               int image_height, const std::string& camera, std::uint64_t seed, int episodes) {
  data::DatasetInfo info;
  info.task = task;
  info.image_width = image_width;
  info.image_height = image_height;
  info.camera = camera;
  info.control_hz = sim::kControlHz;
  const sim::World labels_of(task, model);
  info.object_labels = labels_of.object_labels();
  info.visible_labels = labels_of.visible_labels();
  info.env_args = nlohmann::json{{"env_name", task},
                                 {"type", "lookat"},
                                 {"env_kwargs",
                                  {{"image_width", image_width},
                                   {"image_height", image_height},
                                   {"camera", camera},
                                   {"control_hz", sim::kControlHz},
                                   {"substeps", sim::kSubsteps},
                                   {"seed", seed},
                                   {"episodes", episodes},
                                   {"robot_model_hash", data::robot_model_hash(model)}}}}
                      .dump();
  info.version = LOOKAT_VERSION;
  return info;
}

CollectResult collect(const CollectOptions& o, const std::function<void(const CollectProgress&)>& on_progress,
                      const std::function<bool()>& stop) {
  validate(o);
  base::refuse_to_overwrite(o.out, o.force);
  const fs::path parts = parts_folder(o.out);
  const fs::path manifest_path = parts / "manifest.json";
  if (fs::exists(parts)) {
    if (o.resume) {
      nlohmann::json found;
      try {
        std::ifstream in(manifest_path);
        found = nlohmann::json::parse(in);
      } catch (const std::exception&) {
        throw std::runtime_error(parts.string() + " has no readable manifest.json; remove the folder to start over");
      }
      if (found != manifest_of(o)) {
        throw std::runtime_error("the interrupted collection in " + parts.string() + " was made with " + found.dump() +
                                 "; rerun with those options, or pass --force without --resume to start over");
      }
    } else if (o.force) {
      fs::remove_all(parts);
    } else {
      throw std::runtime_error(parts.string() +
                               " holds an interrupted collection; pass --resume to continue it or --force to start over");
    }
  }
  if (!fs::exists(parts)) {
    fs::create_directories(parts);
    base::write_file_atomically(manifest_path, manifest_of(o).dump(2), true);
  }

  std::set<int> succeeded, failed;
  scan_parts(parts, succeeded, failed);
  std::mutex mutex;
  std::atomic<int> next_attempt{0};
  std::atomic<long> steps{0};
  std::atomic<bool> interrupted{false};
  const int max_attempts = o.episodes * 2 + 20;
  // The collection is complete once the first `episodes` successes in attempt
  // order are all known, i.e. every attempt before the episodes-th success is done.
  const auto complete = [&] {
    int successes = 0;
    for (int a = 0; a < max_attempts; ++a) {
      if (succeeded.count(a)) {
        if (++successes == o.episodes) return true;
      } else if (!failed.count(a)) {
        return false;
      }
    }
    return true;
  };
  const auto report = [&] {
    CollectProgress p{static_cast<int>(succeeded.size()), static_cast<int>(failed.size()), o.episodes, steps.load()};
    p.successes = std::min(p.successes, o.episodes);
    on_progress(p);
  };
  {
    std::lock_guard lock(mutex);
    report();
  }
  std::exception_ptr worker_error;
  const auto work = [&] {
    try {
      sim::World world(o.task, *o.model, sim::WorldSettings{o.image_width, o.image_height, false});
      const sim::View camera = o.camera;
      Settings settings;
      settings.park_viewpoint = camera != sim::View::ego;
      Expert expert(world.model(), settings);
      for (;;) {
        int attempt;
        {
          std::lock_guard lock(mutex);
          if (complete() || worker_error) return;
          do {
            attempt = next_attempt++;
          } while (succeeded.count(attempt) || failed.count(attempt));
          if (attempt >= max_attempts) return;
        }
        if (stop()) {
          interrupted = true;
          return;
        }
        const data::Episode episode = record_episode(world, expert, o.seed + attempt, true, camera);
        steps += episode.length();
        if (episode.success) {
          data::write_episode_file(parts / attempt_name(attempt, ".h5"), episode);
          base::test_seam::kill_point("collect-episode");
        } else {
          base::write_file_atomically(parts / attempt_name(attempt, ".failed"), "expert failed\n", true);
        }
        std::lock_guard lock(mutex);
        (episode.success ? succeeded : failed).insert(attempt);
        report();
      }
    } catch (...) {
      std::lock_guard lock(mutex);
      if (!worker_error) worker_error = std::current_exception();
    }
  };
  std::vector<std::thread> threads;
  for (int i = 0; i < o.workers; ++i) threads.emplace_back(work);
  for (auto& t : threads) t.join();
  if (worker_error) std::rethrow_exception(worker_error);

  CollectResult result;
  result.failures = static_cast<int>(failed.size());
  result.steps = steps;
  result.attempts = static_cast<int>(succeeded.size() + failed.size());
  if (interrupted || !complete()) {
    result.interrupted = interrupted;
    result.kept = static_cast<int>(succeeded.size());
    if (!interrupted) {
      throw std::runtime_error("the expert succeeded in only " + std::to_string(succeeded.size()) + " of " +
                               std::to_string(result.attempts) + " attempts; the parts are kept in " + parts.string());
    }
    return result;
  }
  std::vector<fs::path> files;
  for (int a : succeeded) {
    if (static_cast<int>(files.size()) == o.episodes) break;
    files.push_back(parts / attempt_name(a, ".h5"));
  }
  const data::DatasetInfo info =
      dataset_info(o.task, *o.model, o.image_width, o.image_height, sim::view_name(o.camera), o.seed,
                   o.episodes);
  // The merge writes a temporary file and renames it over any old one.
  data::merge_episode_files(o.out, files, info);
  fs::remove_all(parts);
  result.kept = static_cast<int>(files.size());
  return result;
}

}  // namespace lookat::expert
