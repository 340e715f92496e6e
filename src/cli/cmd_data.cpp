// Datasets: `lookat collect`, `lookat inspect`, `lookat video`, `lookat convert`.
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <limits>
#include <regex>

#include "cli/commands.h"
#include "cli/interrupt.h"
#include "cli/progress.h"
#include "base/atomic_file.h"
#include "data/dataset.h"
#include "data/zarr.h"
#include "expert/collect.h"
#include "sim/media.h"
#include "spaces/spaces.h"
#include "view/episode_frames.h"

namespace lookat::cli {
namespace {

std::pair<int, int> parse_image_size(const std::string& text) {
  static const std::regex pattern(R"((\d+)x(\d+))");
  std::smatch m;
  if (!std::regex_match(text, m, pattern)) {
    throw std::invalid_argument("--image must look like 96x96 (width x height), got '" + text + "'");
  }
  const int w = std::stoi(m[1]), h = std::stoi(m[2]);
  if (w <= 0 || h <= 0 || w > 1280 || h > 960) {
    throw std::invalid_argument("--image sizes must be between 1 and 1280x960, got " + text);
  }
  return {w, h};
}

void add_collect(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("collect",
                                 "Record expert demonstrations into an HDF5 dataset (robomimic layout). Stop it at any\n"
                                 "time (Ctrl-C) and continue with --resume: finished episodes are kept.");
  auto o = std::make_shared<expert::CollectOptions>();
  o->model = &robot::default_model();
  auto image = std::make_shared<std::string>("96x96");
  auto camera = std::make_shared<std::string>(sim::view_name(sim::View::ego));
  cmd->add_option("--task", o->task, "task: " + choices(sim::task_names()))->required();
  cmd->add_option("--episodes", o->episodes, "successful demonstrations to keep")->capture_default_str();
  add_seed_option(cmd, "--seed", o->seed, "seed of the first episode (episode i uses seed + i)");
  cmd->add_option("--out", o->out, "dataset file to write (.h5)")->required();
  cmd->add_option("--image", *image, "image size WxH (the paper used 256x192)")->capture_default_str();
  cmd->add_option("--camera", *camera,
                  "the camera whose images are recorded: " + choices(sim::view_names()) +
                      "; any but ego is for a fixed-camera baseline, and the expert then keeps the viewpoint arm parked")
      ->capture_default_str();
  cmd->add_option("--workers", o->workers, "episodes simulated in parallel")->capture_default_str();
  cmd->add_flag("--force", o->force, "overwrite an existing dataset, discard an interrupted collection");
  cmd->add_flag("--resume", o->resume, "continue an interrupted collection of the same options");
  cmd->callback([&action, o, image, camera] {
    action = [o, image, camera] {
      std::tie(o->image_width, o->image_height) = parse_image_size(*image);
      o->camera = sim::parse_view(*camera);  // throws naming the cameras
      install_interrupt_handler();
      std::unique_ptr<Progress> bar;
      const expert::CollectResult r = expert::collect(
          *o,
          [&](const expert::CollectProgress& p) {
            if (!bar) bar = std::make_unique<Progress>("collect " + o->task, p.target, p.successes);
            bar->update(p.successes, "expert failures " + std::to_string(p.failures));
          },
          interrupt_requested);
      if (r.interrupted) {
        if (bar) bar->finish(r.kept, "interrupted");
        std::cerr << "stopped: " << r.kept << " finished episodes are kept in " << expert::parts_folder(o->out).string()
                  << "; run the same command with --resume to continue\n";
        return 130;
      }
      if (bar) bar->finish(r.kept, "expert failures " + std::to_string(r.failures));
      std::cerr << "wrote " << o->out.string() << ": " << r.kept << " demonstrations; the expert succeeded in "
                << r.attempts - r.failures << " of " << r.attempts << " attempts ("
                << std::fixed << std::setprecision(1) << 100.0 * (r.attempts - r.failures) / std::max(1, r.attempts)
                << " %)\n";
      return 0;
    };
  });
}

void add_inspect(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("inspect", "Summarise a dataset: task, demos, lengths, image size, value ranges");
  auto file = std::make_shared<std::string>();
  auto space = std::make_shared<std::string>("C");
  cmd->add_option("file", *file, "dataset file")->required();
  cmd->add_option("--space", *space, "state-action space for the ranges: " + spaces::names_joined())
      ->capture_default_str();
  cmd->callback([&action, file, space] {
    action = [file, space] {
      const spaces::Space& s = spaces::by_name(*space);
      const data::DatasetReader reader(*file);
      const data::DatasetInfo& info = reader.info();
      reader.check_finite();
      int shortest = std::numeric_limits<int>::max(), longest = 0, successes = 0, teleoperated = 0;
      Eigen::VectorXd lo = Eigen::VectorXd::Constant(s.dim, std::numeric_limits<double>::infinity());
      Eigen::VectorXd hi = -lo;
      for (int i = 0; i < info.num_demos; ++i) {
        const data::Episode e = reader.episode(i, false);
        shortest = std::min(shortest, e.length());
        longest = std::max(longest, e.length());
        successes += e.success;
        teleoperated += e.source == "teleop";
        for (const auto* rows : {&e.qpos, &e.actions}) {
          for (const robot::Config& c : *rows) {
            const Eigen::VectorXd x = spaces::encode(s, robot::default_model(), c);
            lo = lo.cwiseMin(x);
            hi = hi.cwiseMax(x);
          }
        }
      }
      std::cout << *file << "\n  task         " << info.task << "\n  demos        " << info.num_demos
                << " (" << successes << " successful, " << teleoperated << " teleoperated)\n  steps        " << info.total_steps << " at "
                << info.control_hz << " Hz; per demo min " << shortest << ", mean " << std::fixed
                << std::setprecision(1) << static_cast<double>(info.total_steps) / std::max(1, info.num_demos)
                << ", max " << longest << "\n  image        " << info.image_width << "x" << info.image_height
                << " from camera " << info.camera << "\n  object state ";
      for (const auto& l : info.object_labels) std::cout << l << " ";
      std::cout << "\n  visible      ";
      if (info.visible_labels.empty()) std::cout << "not recorded (obs=visible cannot train on it)";
      for (size_t k = 0; k < info.visible_labels.size(); k += 4) {  // one keypoint a 4 columns
        const std::string& l = info.visible_labels[k];
        std::cout << l.substr(0, l.rfind('.')) << " ";
      }
      std::cout << "\n  written by   lookat " << info.version << "\n\n  ranges in " << s.name << " (states and actions):\n";
      const auto labels = spaces::labels(s);
      std::cout << std::setprecision(4);
      for (int d = 0; d < s.dim; ++d) {
        std::cout << "    " << std::left << std::setw(12) << labels[d] << std::right << std::setw(10) << lo[d]
                  << std::setw(10) << hi[d] << "\n";
      }
      return 0;
    };
  });
}

void add_video(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("video",
                                 "Show a demonstration: an MP4 of the ego camera (from the file), the overview camera\n"
                                 "(replayed in the simulator) or both side by side; or one frame as PNG.");
  auto file = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto demo = std::make_shared<int>(0);
  auto camera = std::make_shared<std::string>("both");
  auto png = std::make_shared<bool>(false);
  auto frame = std::make_shared<int>(0);
  auto force = std::make_shared<bool>(false);
  cmd->add_option("file", *file, "dataset file")->required();
  cmd->add_option("--demo", *demo, "demo index")->capture_default_str();
  cmd->add_option("--out", *out, "output .mp4 (or .png with --png)")->required();
  cmd->add_option("--camera", *camera,
                  "ego (the recorded camera's images: the ego one unless collected with --camera; rendered again\n"
                  "from the states where none were recorded), overview or both")
      ->capture_default_str()
      ->check(
      CLI::IsMember({"ego", "overview", "both"}));
  cmd->add_flag("--png", *png, "write one frame (--frame) as PNG instead of a video");
  cmd->add_option("--frame", *frame, "frame for --png")->capture_default_str();
  cmd->add_flag("--force", *force, "overwrite an existing output");
  cmd->callback([&action, file, out, demo, camera, png, frame, force] {
    action = [=] {
      base::refuse_to_overwrite(*out, *force);
      const data::DatasetReader reader(*file);
      const data::Episode e = reader.episode(*demo, true);
      if (*png && (*frame < 0 || *frame >= e.length())) {
        throw std::out_of_range("--frame " + std::to_string(*frame) + " is not in 0.." + std::to_string(e.length() - 1));
      }
      view::EpisodeFrames frames(reader.info().task, reader.info().camera, e, robot::default_model());
      const auto compose = [&](int t) {
        if (*camera == "ego") return sim::video_ego(frames.camera_view(t));
        if (*camera == "overview") return frames.overview(t);
        return frames.side_by_side(t);
      };
      if (*png) {
        sim::write_png(*out, compose(*frame));
        std::cerr << "wrote " << *out << "\n";
        return 0;
      }
      sim::Mp4Writer video(*out, reader.info().control_hz);
      for (int t = 0; t < e.length(); ++t) video.add(sim::pad_to_even(compose(t)));
      video.finish();
      std::cerr << "wrote " << *out << " (" << e.length() << " frames, seed " << e.seed << ")\n";
      return 0;
    };
  });
}

void add_convert(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "convert",
      "Convert a dataset to diffusion_policy's replay buffer, a zarr store (data/qpos, data/action in C-space,\n"
      "data/state in --space, data/object, data/visible, data/img, meta/episode_ends; Blosc chunks), or such a\n"
      "store back to a dataset (.h5), exactly (docs/guide.md \"Interop\").");
  auto in = std::make_shared<std::string>();
  auto to = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto space = std::make_shared<std::string>("L_E");
  auto force = std::make_shared<bool>(false);
  cmd->add_option("input", *in, "a dataset (.h5) or a zarr store of lookat convert")->required();
  cmd->add_option("--to", *to, "zarr or hdf5")->required();
  cmd->add_option("--out", *out, "the store (a folder) or the dataset (.h5) to write")->required();
  cmd->add_option("--space", *space, "the space of data/state: " + spaces::names_joined())->capture_default_str();
  cmd->add_flag("--force", *force, "replace an existing output");
  cmd->callback([&action, in, to, out, space, force] {
    action = [=] {
      if (!std::filesystem::exists(*in)) throw std::invalid_argument(*in + " does not exist");
      if (*to == "zarr") {
        const spaces::Space& s = spaces::by_name(*space);
        const robot::RobotModel& model = robot::default_model();
        data::write_zarr(*in, *out, std::string(s.name), [&](const robot::Config& q) {
          const Eigen::VectorXd v = spaces::encode(s, model, q);
          return std::vector<double>(v.data(), v.data() + v.size());
        }, *force);
      } else if (*to == "hdf5") {
        data::read_zarr(*in, *out, *force);
      } else {
        throw std::invalid_argument("--to must be zarr or hdf5, got '" + *to + "'");
      }
      std::cout << "wrote " << *out << "\n";
      return 0;
    };
  });
}

}  // namespace

void add_data_commands(CLI::App& app, Action& action) {
  add_collect(app, action);
  add_inspect(app, action);
  add_video(app, action);
  add_convert(app, action);
}

}  // namespace lookat::cli
