// `lookat train`: a diffusion policy in one state-action space, in one process
// or as the ranks of a data-parallel training (--nproc, or a launcher's
// environment: policy/ranks.h).
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "cli/commands.h"
#include "cli/interrupt.h"
#include "cli/progress.h"
#include "policy/policy.h"
#include "spaces/spaces.h"
#include "study/child_process.h"

namespace lookat::cli {
namespace {

// A port the kernel says is free on the loopback now; rank 0 binds it a moment
// later (another program taking it in between makes rank 0 say so).
std::uint16_t free_loopback_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t length = sizeof address;
  if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) != 0) {
    if (fd >= 0) ::close(fd);
    throw std::runtime_error("cannot find a free port on 127.0.0.1 for the ranks' rendezvous");
  }
  ::close(fd);
  return ntohs(address.sin_port);
}

// What each local rank runs: this command line as given, less --nproc.
std::vector<std::string> command_line_without_nproc() {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  std::vector<std::string> given;
  for (std::string arg; std::getline(in, arg, '\0');) given.push_back(arg);
  std::vector<std::string> args;
  for (size_t i = 1; i < given.size(); ++i) {  // [0] is the program
    if (given[i] == "--nproc") {
      ++i;  // and its value
    } else if (given[i].rfind("--nproc=", 0) != 0) {
      args.push_back(given[i]);
    }
  }
  return args;
}

// --nproc N: this process starts N ranks of itself on this machine and waits.
int launch_local_ranks(int nproc, const std::vector<std::string>& rank_args) {
  if (policy::ranks_from_environment().distributed()) {
    throw std::invalid_argument("--nproc starts its own ranks; under a launcher that sets WORLD_SIZE or "
                                "SLURM_NTASKS, leave --nproc out");
  }
  const std::string port = std::to_string(free_loopback_port());
  std::vector<study::ChildSpec> ranks;
  for (int r = 0; r < nproc; ++r) {
    ranks.push_back({rank_args,
                     {"RANK=" + std::to_string(r), "LOCAL_RANK=" + std::to_string(r),
                      "WORLD_SIZE=" + std::to_string(nproc), "MASTER_ADDR=127.0.0.1", "MASTER_PORT=" + port},
                     {},
                     false});
  }
  install_interrupt_handler();
  const std::vector<int> statuses = study::run_children("/proc/self/exe", ranks, interrupt_requested, [] {});
  for (int s : statuses) {
    if (s != 0 && s != study::kInterrupted) return s;
  }
  for (int s : statuses) {
    if (s == study::kInterrupted) return s;
  }
  return 0;
}

}  // namespace

void add_train_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "train",
      "Train a diffusion policy on a dataset in one state-action space. The run directory gets\n"
      "config.yaml, run.json (space, normalisers, dataset fingerprint), metrics.jsonl and\n"
      "checkpoints/ (every checkpoint_every epochs, and latest.pt). Ctrl-C keeps the last\n"
      "finished epoch; --resume continues exactly where it stopped.\n"
      "Data-parallel: --nproc N trains as N local ranks; under torchrun-style launchers (RANK,\n"
      "WORLD_SIZE, LOCAL_RANK, MASTER_ADDR, MASTER_PORT) or srun (SLURM_PROCID, SLURM_NTASKS,\n"
      "SLURM_LOCALID) each process is one rank. batch_size stays the global batch and `threads`\n"
      "is per rank; any number of ranks trains the same model (docs/policy.md \"Data-parallel training\").");
  auto o = std::make_shared<policy::TrainOptions>();
  o->model = &robot::default_model();
  auto preset = std::make_shared<std::string>("cpu");
  auto epochs = std::make_shared<int>(0);
  auto nproc = std::make_shared<int>(1);
  auto out = std::make_shared<std::string>();
  auto space = std::make_shared<std::string>("L_E");
  auto overrides = std::make_shared<std::vector<std::string>>();
  auto frame = std::make_shared<std::string>(spaces::rotation_frame_name(spaces::kDefaultRotationFrame));
  cmd->add_option("--data", o->data, "dataset from lookat collect")->required();
  cmd->add_option("--space", *space, "state-action space: " + spaces::names_joined())->capture_default_str();
  cmd->add_option("--rotation-frame", *frame,
                  "the frame of the space's rotations: arm_mount (each arm's mount frame) or world (the first cpu "
                  "study's, in which the camera's rotation wraps)")
      ->capture_default_str();
  cmd->add_option("--preset", *preset, "cpu, paper, tiny or a .yaml file")->capture_default_str();
  cmd->add_option("--epochs", *epochs, "epochs (default: the preset's)");
  cmd->add_option("--out", *out, "run directory (default: runs/<dataset>_<space>_<preset>)");
  cmd->add_option("--nproc", *nproc, "ranks to start on this machine (data-parallel training)")
      ->capture_default_str()
      ->check(CLI::Range(1, 256));
  cmd->add_flag("--resume", o->resume, "continue the run in --out from its latest checkpoint");
  cmd->add_flag("--force", o->force, "replace an existing run directory");
  cmd->add_option("overrides", *overrides, "settings as key=value, e.g. batch_size=32 obs=state");
  cmd->callback([&action, o, preset, epochs, nproc, out, space, overrides, frame] {
    action = [=] {
      o->space = &spaces::by_name(*space);  // a clear error before any work
      o->rotation_frame = spaces::parse_rotation_frame(*frame);
      o->config = policy::load_config(*preset);
      for (const auto& assignment : *overrides) policy::apply_override(o->config, assignment);
      if (*epochs < 0) throw std::invalid_argument("--epochs must be positive");
      if (*epochs > 0) o->config.epochs = *epochs;
      const std::string preset_stem = std::filesystem::path(*preset).stem().string();
      o->out = out->empty() ? std::filesystem::path("runs") / (o->data.stem().string() + "_" + *space + "_" + preset_stem)
                            : std::filesystem::path(*out);
      if (*nproc > 1) return launch_local_ranks(*nproc, command_line_without_nproc());
      o->ranks = policy::ranks_from_environment();
      const bool leader = o->ranks.rank == 0;  // only rank 0 speaks of progress
      install_interrupt_handler();
      // Progress in gradient steps, so that it moves within an epoch. The bar
      // starts at the first step, when the run's total is known; a resumed
      // run's earlier steps are not counted in the rate.
      std::unique_ptr<Progress> bar;
      int epoch_now = 1;  // the epoch in progress
      std::string last_epoch;  // loss and rate of the last finished epoch
      const auto note = [&] { return "epoch " + std::to_string(epoch_now) + "/" + std::to_string(o->config.epochs) + last_epoch; };
      const policy::TrainResult r = policy::train(
          *o,
          [&](const policy::EpochReport& e) {
            std::ostringstream text;
            text << "  loss " << std::setprecision(4) << e.loss << "  " << std::lround(e.samples_per_s) << " samples/s";
            last_epoch = text.str();
            if (bar && e.epoch == e.epochs) bar->finish(bar->total(), note());
          },
          interrupt_requested,
          [&](long steps_done, long total_steps) {
            if (!leader) return;
            if (!bar) bar = std::make_unique<Progress>("train " + *space + " steps", total_steps, steps_done - 1);
            epoch_now = static_cast<int>((steps_done - 1) * o->config.epochs / total_steps + 1);
            bar->update(steps_done, note());
          });
      if (r.interrupted) {
        if (leader) {
          std::cerr << "\nstopped " << (r.mid_epoch ? "in epoch " + std::to_string(r.epochs_done + 1) + ", its steps so far kept in "
                                                   : "after epoch " + std::to_string(r.epochs_done) + ", kept in ")
                    << (r.mid_epoch ? policy::interrupted_checkpoint(o->out) : policy::latest_checkpoint(o->out)).string()
                    << "; rerun with --resume --out " << o->out.string() << " to continue\n";
        }
        return 130;
      }
      if (leader) {
        std::cerr << "trained " << r.epochs_done << " epochs, final loss " << r.final_loss << "; run in "
                  << o->out.string() << (o->ranks.distributed() ? " (" + std::to_string(o->ranks.world_size) + " ranks)" : "")
                  << "\n";
      }
      return 0;
    };
  });
}

}  // namespace lookat::cli
