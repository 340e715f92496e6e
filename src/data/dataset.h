// The dataset file: HDF5 in the layout robomimic users know, readable with h5py.
//
//   /data                  attrs: format ("lookat-dataset-2"), task, num_demos, total,
//                                 image_width, image_height, camera, control_hz, object_labels (JSON),
//                                 visible_labels (JSON), env_args (JSON settings), lookat_version
//   /data/demo_N/obs/qpos     (T, 17) float64   measured configuration c
//   /data/demo_N/obs/object   (T, k)  float64   task object state
//   /data/demo_N/obs/ego_rgb  (T, H, W, 3) uint8, one chunk per frame, deflate; from another
//                             camera obs/wrist_rgb, obs/overview_rgb, ... (image_field)
//   /data/demo_N/obs/visible  (T, 4k) float64  that camera's view of k task keypoints
//                                              (sim/visibility.h), recorded with the images
//   /data/demo_N/actions      (T, 17) float64   commanded configuration
//   /data/demo_N              attrs: seed, num_samples, success, camera, source (expert, teleop or policy)
//   /data/demo_N/policy/chunk_step  (N,) int64            rollouts only: the control step at which
//   /data/demo_N/policy/chunk       (N, H, D) float64     the policy predicted each chunk of H actions
//                                                        in its space (attr space), as it predicted them
//
// Every state-action space is derived from qpos and actions (spaces::encode);
// nothing is stored twice. Format 1 is format 2 without obs/visible and
// visible_labels; it is still read. A file without the camera attributes
// (written before them) has ego images. Object timestamps are off so that the same content
// gives the same bytes.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "data/episode.h"
#include "robot/mjcf.h"

namespace lookat::data {

inline constexpr const char* kFormat = "lookat-dataset-2";
inline constexpr const char* kFormatWithoutVisible = "lookat-dataset-1";

/// \brief A camera's name in file and field names: "ego", "overview" for
/// "static:overview" (the prefix dropped).
std::string camera_file_name(const std::string& camera);
/// \brief Where a camera's images lie in a demo: "obs/ego_rgb" for "ego",
/// "obs/overview_rgb" for "static:overview" (robomimic's obs/<name>_rgb).
std::string image_field(const std::string& camera);

/// What the /data group's attributes hold.
struct DatasetInfo {
  std::string task;
  int num_demos = 0;
  long total_steps = 0;
  int image_width = 0;
  int image_height = 0;
  std::string camera{robot::mjcf::kEgoCamera};  ///< Episode::camera of every demo
  double control_hz = 0;
  std::vector<std::string> object_labels;
  std::vector<std::string> visible_labels;  ///< empty when obs/visible was not recorded
  std::string env_args;  ///< JSON
  std::string version;
};

/// \brief Writes one demonstration as a complete small file (an episode part):
/// written to a temporary name, then renamed, so it exists only when whole.
void write_episode_file(const std::filesystem::path& path, const Episode& episode);

/// \brief Builds a dataset from episode parts, in the order given, without
/// re-encoding images; written to a temporary name and renamed at the end.
void merge_episode_files(const std::filesystem::path& out, const std::vector<std::filesystem::path>& parts,
                         DatasetInfo info);

/// \brief Reads a dataset. Throws std::runtime_error with a clear message for
/// a missing, empty, truncated, non-HDF5 or foreign file.
class DatasetReader {
 public:
  explicit DatasetReader(const std::filesystem::path& path);
  ~DatasetReader();
  DatasetReader(DatasetReader&&) noexcept;

  const DatasetInfo& info() const { return info_; }
  /// \brief Demo i (0-based, the file's demo_i); images only if asked.
  Episode episode(int i, bool images = true) const;
  /// \brief Checks that every number in the file's qpos, actions, object and
  /// visible arrays is finite; throws naming the first bad demo otherwise.
  void check_finite() const;

 private:
  struct File;
  std::filesystem::path path_;
  std::unique_ptr<File> file_;
  DatasetInfo info_;
};

/// \brief A single episode part file (as written by write_episode_file).
Episode read_episode_file(const std::filesystem::path& path);

}  // namespace lookat::data
