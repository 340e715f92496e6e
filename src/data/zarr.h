// A dataset as diffusion_policy's replay buffer: a zarr (format 2) directory
// store that Python's zarr opens, with the episodes end to end along the first
// axis and Blosc-compressed chunks (c-blosc, LZ4, byte shuffle):
//
//   .zattrs            task, camera, control_hz, image size, the labels,
//                      env_args, state_space, and per episode seeds, success
//                      and source: what the HDF5 file holds besides arrays
//   data/qpos          (N, 17) float64   the measured configuration (C-space)
//   data/action        (N, 17) float64   the commanded configuration (C-space)
//   data/state         (N, d)  float64   qpos in the chosen space (derived;
//                                        not read back: encode() gives it)
//   data/object        (N, k)  float64   task object state
//   data/visible       (N, 4m) float64   what the camera sees of its keypoints (if recorded)
//   data/img           (N, H, W, 3) uint8, one chunk per frame (if recorded)
//   meta/episode_ends  (E,) int64        one past each episode's last step
//
// Reading one back gives the dataset's episodes exactly (docs/guide.md "Interop").
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "data/episode.h"

namespace lookat::data {

/// The state of one step in the chosen space, from its measured configuration.
using StateOf = std::function<std::vector<double>(const robot::Config& qpos)>;

/// \brief Writes `dataset` (an HDF5 file of lookat collect) as a zarr store
/// `out`, with data/state in `state_space` given by `state_of`. Written under
/// a temporary name and renamed; an existing `out` is replaced only with force.
void write_zarr(const std::filesystem::path& dataset, const std::filesystem::path& out, const std::string& state_space,
                const StateOf& state_of, bool force);

/// \brief Reads a store written by write_zarr back into the HDF5 layout
/// (written under a temporary name and renamed). Throws naming the array or
/// attribute that is missing or of another shape or type.
void read_zarr(const std::filesystem::path& store, const std::filesystem::path& out, bool force);

}  // namespace lookat::data
