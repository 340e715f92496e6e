// `lookat export`: a trained run's checkpoint as an inference-only policy.
#include <iomanip>
#include <iostream>

#include "cli/commands.h"
#include "policy/policy.h"

namespace lookat::cli {

void add_export_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "export",
      "Write a run's checkpoint as an inference-only policy (EMA weights, normalisers, settings, space,\n"
      "observation, training seeds, dataset fingerprint, commit; no optimiser state, no paths) that\n"
      "lookat eval accepts like a run directory.");
  struct Options {
    std::string run, checkpoint = "latest", out;
    bool force = false;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("run", o->run, "run directory from lookat train")->required();
  cmd->add_option("--checkpoint", o->checkpoint, "latest or an epoch number")->capture_default_str();
  cmd->add_option("--out", o->out, "folder to write the policy into")->required();
  cmd->add_flag("--force", o->force, "replace an existing policy at --out");
  cmd->callback([&action, o] {
    action = [=] {
      const policy::ExportResult r = policy::export_policy(o->run, o->checkpoint, o->out, o->force);
      std::cout << "wrote " << o->out << ": epoch " << r.epoch << ", weights " << std::fixed << std::setprecision(1)
                << r.weight_bytes / 1e6 << " MB\n";
      return 0;
    };
  });
}

}  // namespace lookat::cli
