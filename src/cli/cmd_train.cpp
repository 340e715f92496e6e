// `lookat train`: a diffusion policy in one state-action space.
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "cli/commands.h"
#include "cli/interrupt.h"
#include "cli/progress.h"
#include "policy/policy.h"
#include "spaces/spaces.h"

namespace lookat::cli {

void add_train_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "train",
      "Train a diffusion policy on a dataset in one state-action space. The run directory gets\n"
      "config.yaml, run.json (space, normalisers, dataset fingerprint), metrics.jsonl and\n"
      "checkpoints/ (every checkpoint_every epochs, and latest.pt). Ctrl-C keeps the last\n"
      "finished epoch; --resume continues exactly where it stopped.");
  auto o = std::make_shared<policy::TrainOptions>();
  auto preset = std::make_shared<std::string>("cpu");
  auto epochs = std::make_shared<int>(0);
  auto out = std::make_shared<std::string>();
  auto overrides = std::make_shared<std::vector<std::string>>();
  cmd->add_option("--data", o->data, "dataset from lookat collect")->required();
  cmd->add_option("--space", o->space, "state-action space: " + spaces::names_joined())->capture_default_str();
  cmd->add_option("--preset", *preset, "cpu, paper, tiny or a .yaml file")->capture_default_str();
  cmd->add_option("--epochs", *epochs, "epochs (default: the preset's)");
  cmd->add_option("--out", *out, "run directory (default: runs/<dataset>_<space>_<preset>)");
  cmd->add_flag("--resume", o->resume, "continue the run in --out from its latest checkpoint");
  cmd->add_flag("--force", o->force, "replace an existing run directory");
  cmd->add_option("overrides", *overrides, "settings as key=value, e.g. batch_size=32 obs=state");
  cmd->callback([&action, o, preset, epochs, out, overrides] {
    action = [=] {
      spaces::by_name(o->space);  // a clear error before any work
      o->config = policy::load_config(*preset);
      for (const auto& assignment : *overrides) policy::apply_override(o->config, assignment);
      if (*epochs < 0) throw std::invalid_argument("--epochs must be positive");
      if (*epochs > 0) o->config.epochs = *epochs;
      const std::string preset_stem = std::filesystem::path(*preset).stem().string();
      o->out = out->empty() ? std::filesystem::path("runs") / (o->data.stem().string() + "_" + o->space + "_" + preset_stem)
                            : std::filesystem::path(*out);
      install_interrupt_handler();
      // Epochs a resumed run already has: one line each in its metrics.
      long done_before = 0;
      if (o->resume) {
        std::ifstream metrics(o->out / "metrics.jsonl");
        for (std::string line; std::getline(metrics, line);) done_before += !line.empty();
      }
      const auto bar = std::make_unique<Progress>("train " + o->space + " (epochs)", o->config.epochs, done_before);
      const policy::TrainResult r = policy::train(
          *o,
          [&](const policy::EpochReport& e) {
            std::ostringstream note;
            note << "loss " << std::setprecision(4) << e.loss << "  " << std::lround(e.samples_per_s) << " samples/s";
            bar->update(e.epoch, note.str());
            if (e.epoch == e.epochs) bar->finish(e.epoch, note.str());
          },
          interrupt_requested);
      if (r.interrupted) {
        std::cerr << "\nstopped after epoch " << r.epochs_done << "; its checkpoint is in " << o->out.string()
                  << "/checkpoints; rerun with --resume --out " << o->out.string() << " to continue\n";
        return 130;
      }
      std::cerr << "trained " << r.epochs_done << " epochs, final loss " << r.final_loss << "; run in "
                << o->out.string() << "\n";
      return 0;
    };
  });
}

}  // namespace lookat::cli
