// When the demonstrator's camera reaches its first view: the T of the study's
// viewpoint ablation (lookat eval --viewpoint hold-after:T), measured from the
// demonstrations rather than assumed.
#pragma once

#include <filesystem>

#include "robot/robot_model.h"

namespace lookat::analysis {

/// \brief The median over a dataset's demonstrations of the time (s) at which
/// the camera first comes to rest after leaving its start: its speed first
/// falls below a tenth of that demonstration's peak camera speed once it has
/// moved 5 cm (`model`: the robot it was recorded on). Rounded to 0.1 s. Throws when no demonstration's camera moves.
double first_view_time_s(const std::filesystem::path& dataset, const robot::RobotModel& model);

}  // namespace lookat::analysis
