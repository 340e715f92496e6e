// `lookat freq`: the frequency analysis of a dataset in each space (Fig. 4).
#include <iomanip>
#include <iostream>
#include <sstream>

#include "analysis/frequency.h"
#include <charconv>

#include "cli/commands.h"
#include "sim/world.h"
#include "spaces/spaces.h"

namespace lookat::cli {

CLI::Option* add_seed_option(CLI::App* cmd, const std::string& name, std::uint64_t& seed, const std::string& help) {
  const std::string range = "[0, " + std::to_string(sim::kMaxSeed) + "]";
  return cmd
      ->add_option_function<std::string>(
          name,
          [&seed, name, range](const std::string& text) {
            std::uint64_t value = 0;
            const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
            if (error != std::errc() || end != text.data() + text.size() || value > sim::kMaxSeed) {
              throw CLI::ValidationError(name, "a seed must be an integer in " + range + ", got '" + text + "'");
            }
            seed = value;
          },
          help + " (an integer in " + range + ", default " + std::to_string(seed) + ")");
}

std::string choices(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : "|") + n;
  return out;
}

std::vector<std::string> parse_space_list(const std::string& text) {
  std::vector<std::string> names;
  if (text == "all") {
    for (const spaces::Space& s : spaces::all()) names.emplace_back(s.name);
    return names;
  }
  std::stringstream in(text);
  for (std::string name; std::getline(in, name, ',');) {
    spaces::by_name(name);  // throws naming the spaces there are
    names.push_back(name);
  }
  if (names.empty()) throw std::invalid_argument("--spaces is empty; give 'all' or names such as L_E,E_E,C");
  return names;
}

void add_freq_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "freq",
      "Frequency analysis of a dataset (paper Fig. 4): for each space, X_k = (1/M) sum_m log(1 + |FFT(x_m)|_k)\n"
      "over the normalised state and action columns of all demonstrations. Writes spectrum.csv (one row per\n"
      "space, one column per bin, lowest first), hfc.json (high-frequency content: mean X_k over the upper\n"
      "half of the bins) and heatmap.png.");
  auto data = std::make_shared<std::string>();
  auto space_list = std::make_shared<std::string>("all");
  auto out = std::make_shared<std::string>();
  auto force = std::make_shared<bool>(false);
  auto frame = std::make_shared<std::string>(spaces::rotation_frame_name(spaces::kDefaultRotationFrame));
  cmd->add_option("dataset", *data, "dataset from lookat collect")->required();
  cmd->add_option("--rotation-frame", *frame, "the frame of the spaces' rotations: arm_mount or world")
      ->capture_default_str();
  cmd->add_option("--spaces", *space_list, "'all' or a comma-separated list, e.g. L_E,E_E,C")->capture_default_str();
  cmd->add_option("--out", *out, "output folder (default: <dataset>_freq next to the dataset)");
  cmd->add_flag("--force", *force, "replace existing outputs");
  cmd->callback([&action, data, space_list, out, force, frame] {
    action = [=] {
      const std::vector<std::string> names = parse_space_list(*space_list);
      const spaces::RotationFrame rotation_frame = spaces::parse_rotation_frame(*frame);
      const std::filesystem::path dataset(*data);
      const std::filesystem::path dir =
          out->empty() ? dataset.parent_path() / (dataset.stem().string() + "_freq") : std::filesystem::path(*out);
      const analysis::FrequencyAnalysis a = analysis::analyse_dataset(dataset, names, robot::default_model(), rotation_frame);
      const analysis::FrequencyFiles files = analysis::write_frequency_outputs(a, dir, *force);
      std::cout << a.task << ": " << a.num_demos << " demos, " << a.samples << " samples, "
                << a.spaces.front().spectrum.size() << " bins\n"
                << std::left << std::setw(6) << "space" << std::right << std::setw(5) << "dim" << std::setw(9) << "HFC"
                << "\n";
      for (const auto& s : a.spaces) {
        std::cout << std::left << std::setw(6) << s.space << std::right << std::setw(5) << s.dim << std::setw(9)
                  << std::fixed << std::setprecision(4) << s.hfc << "\n";
      }
      std::cout << "wrote " << files.csv.string() << ", " << files.json.string() << ", " << files.heatmap.string()
                << "\n";
      return 0;
    };
  });
}

}  // namespace lookat::cli
