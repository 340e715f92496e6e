// Collecting a dataset of expert demonstrations: episodes run in parallel
// (one World and Expert per worker thread), each finished episode is kept as
// its own part file next to the output, so a collection stopped at any moment
// resumes without redoing finished episodes; at the end the parts are merged
// into the dataset file (written under a temporary name, then renamed).
//
// Attempt a uses seed + a. Failed expert episodes are not stored, only
// counted; the dataset holds the first `episodes` successes in attempt order,
// so its content does not depend on the number of workers.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include "data/dataset.h"
#include "robot/robot_model.h"
#include "sim/world.h"

namespace lookat::expert {

struct CollectOptions {
  std::string task;
  const robot::RobotModel* model = nullptr;  ///< required: the robot that demonstrates
  int episodes = 100;
  std::uint64_t seed = 0;
  std::filesystem::path out;
  int image_width = 96;
  int image_height = 96;
  /// The camera whose images (and visible keypoints) are recorded. Any camera
  /// but the ego one is a fixed-camera baseline's: the expert then keeps the
  /// viewpoint arm parked.
  sim::View camera = sim::View::ego;
  int workers = 1;
  bool force = false;   ///< overwrite an existing output, discard an interrupted collection
  bool resume = false;  ///< continue an interrupted collection
};

struct CollectProgress {
  int successes = 0;  ///< finished successful episodes (of those that will be kept or before)
  int failures = 0;   ///< expert episodes that failed
  int target = 0;
  long steps = 0;     ///< control steps simulated
};

struct CollectResult {
  bool interrupted = false;
  int attempts = 0;
  int failures = 0;
  int kept = 0;
  long steps = 0;
};

/// \brief Throws std::runtime_error (with what to do) on bad options or an
/// output that exists without force. `stop` is polled; when it returns true the
/// workers finish their episodes and return with interrupted = true.
CollectResult collect(const CollectOptions& options, const std::function<void(const CollectProgress&)>& on_progress,
                      const std::function<bool()>& stop);

/// \brief The /data attributes of a dataset of `task` with these images;
/// env_args holds what remakes its episodes (`seed`: the first one's).
data::DatasetInfo dataset_info(const std::string& task, const robot::RobotModel& model, int image_width,
                               int image_height, const std::string& camera, std::uint64_t seed, int episodes);

/// The folder of part files of an interrupted collection of `out`.
std::filesystem::path parts_folder(const std::filesystem::path& out);

}  // namespace lookat::expert
