// What produced a result: the program's version and the commit it was built
// from, recorded in datasets, run directories, evaluations and exports, and
// which robot it was made for.
#pragma once

#include <string>

#include "robot/robot_model.h"

namespace lookat::data {

/// \brief The git commit of the source tree the binary was built from
/// (12 hex digits, "-dirty" with uncommitted changes), or "unknown".
std::string lookat_commit();

/// \brief The robot's fingerprint: FNV-1a-64 (base/fnv1a.h) over every number
/// of the model (DH table, mounts, limits, home, TCP and camera frames, field
/// of view, gripper width) as IEEE-754 doubles, in that order; 16 hex digits.
/// Datasets, run.json and exported policies record it as robot_model_hash.
std::string robot_model_hash(const robot::RobotModel& model);

/// \brief Throws std::invalid_argument when `recorded` (a robot_model_hash, or
/// "" for files older than it, which pass) is not `model`'s. The message is
/// "<what> another robot (robot_model_hash ..., this robot's is ...); <remedy>",
/// e.g. what = "x.hdf5 was recorded with".
void require_same_robot(const std::string& recorded, const robot::RobotModel& model, const std::string& what,
                        const std::string& remedy);

}  // namespace lookat::data
