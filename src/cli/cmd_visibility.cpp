// `lookat visibility`: how often a camera sees the task's target in a
// dataset's demonstrations (issue: a task where the viewpoint decides).
#include <filesystem>
#include <iomanip>
#include <iostream>

#include "analysis/target_view.h"
#include "cli/commands.h"
#include "cli/progress.h"
#include "base/atomic_file.h"
#include "robot/mjcf.h"

namespace lookat::cli {

void add_visibility_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "visibility",
      "How often a camera sees the task's target (the cube, the handle) in a dataset's demonstrations.\n"
      "Each recorded state is posed again and, per control step, the target's visible pixels are divided by\n"
      "the pixels it would cover in the image with nothing else in the scene (0 when it is outside the\n"
      "image). A frame counts as visible when that share is at least 0.2. 'parked' is the ego camera with\n"
      "the viewpoint arm held where each episode started.");
  auto data = std::make_shared<std::string>();
  auto camera = std::make_shared<std::string>(robot::mjcf::kEgoCamera);
  auto json = std::make_shared<bool>(false);
  auto out = std::make_shared<std::string>();
  auto force = std::make_shared<bool>(false);
  cmd->add_option("dataset", *data, "dataset from lookat collect")->required();
  cmd->add_option("--camera", *camera, choices(analysis::replay_camera_names()))->capture_default_str();
  cmd->add_flag("--json", *json, "print the summary as JSON (per episode too) instead of a table");
  cmd->add_option("--out", *out, "also write the JSON summary to this file");
  cmd->add_flag("--force", *force, "replace an existing --out file");
  cmd->callback([&action, data, camera, json, out, force] {
    action = [=] {
      const analysis::ReplayCamera which = analysis::parse_replay_camera(*camera);
      if (!out->empty()) base::refuse_to_overwrite(*out, *force, "replace it");
      std::unique_ptr<Progress> progress;
      const analysis::DatasetVisibility v = analysis::measure_visibility(
          *data, which, robot::default_model(), [&progress](long done, long total) {
            if (!progress) progress = std::make_unique<Progress>("visibility", total);
            progress->update(done);
          });
      if (progress) progress->finish(v.frames());
      const std::string text = v.to_json();
      if (!out->empty()) base::write_file_atomically(*out, text + "\n", *force);
      if (*json) {
        std::cout << text << "\n";
        return 0;
      }
      std::cout << v.task << " through " << v.camera << ": " << v.episodes.size() << " demos, " << v.frames()
                << " frames\n"
                << std::fixed << std::setprecision(3) << "target in view (>= 20 % of its pixels visible): "
                << v.visible_fraction() << " of the frames\n"
                << "in view in the first frame: " << v.first_frame_visible_fraction() << " of the demos\n";
      return 0;
    };
  });
}

}  // namespace lookat::cli
