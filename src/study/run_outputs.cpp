// What the study reads back from its children's files (run_outputs.h).
#include "study/run_outputs.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>

#include "base/json_file.h"
#include "base/statistics.h"
#include "data/rollout_table.h"

namespace lookat::study {
namespace fs = std::filesystem;

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

long count_lines(const fs::path& path) {
  std::ifstream in(path);
  return std::count(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>(), '\n');
}

std::vector<double> per_epoch(const fs::path& metrics, const std::string& field) {
  std::ifstream in(metrics);
  std::vector<double> values;
  for (std::string line; std::getline(in, line);) {  // a torn last line is skipped
    const nlohmann::json m = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (m.is_object() && m.contains(field) && m[field].is_number()) values.push_back(m[field].get<double>());
  }
  return values;
}

double seconds_trained(const fs::path& metrics) {
  const std::vector<double> seconds = per_epoch(metrics, "epoch_s");
  return std::accumulate(seconds.begin(), seconds.end(), 0.0);
}

std::string last_line(const fs::path& path) {
  std::istringstream in(read_text(path));
  std::string line, last;
  while (std::getline(in, line)) {
    const size_t cr = line.find_last_of('\r');  // progress bars redraw with \r
    if (cr != std::string::npos) line = line.substr(cr + 1);
    if (!line.empty()) last = line;
  }
  return last;
}

analysis::EvalPoint eval_point(const fs::path& file) {
  const nlohmann::json s = base::read_json_file(file, "delete its eval folder and rerun the study");
  const auto number = [](const nlohmann::json& v) { return v.is_null() ? NAN : v.get<double>(); };  // null: no success
  analysis::EvalPoint e{s.at("epoch"), s.at("episodes"), s.at("success_rate"), s.at("success_ci95")[0],
                        s.at("success_ci95")[1], number(s.at("duration_mean_steps")), number(s.at("duration_std_steps"))};
  if (s.contains("success_rate_within_paper_limit")) e.success_paper_limit = s.at("success_rate_within_paper_limit");
  if (s.contains("visible_fraction")) e.target_in_view = number(s.at("visible_fraction"));  // newer evaluations
  // Each rollout's outcome, for comparisons on the same seeds.
  // The durations' mean and sample SD from the rollouts themselves: summaries
  // written before 2026-12-25 hold the population SD. One read of the table for both.
  const std::uint64_t first = s.at("first_seed").get<std::uint64_t>();
  std::vector<double> durations;
  for (const data::RolloutOutcome& r : data::read_rollout_table(file.parent_path() / data::kRolloutTableFile)) {
    e.outcomes[r.seed] = r.success;
    if (r.success && r.seed >= first && r.seed < first + static_cast<std::uint64_t>(e.episodes)) {
      durations.push_back(r.steps);
    }
  }
  if (!durations.empty()) {
    const base::MeanSd d = base::mean_and_sample_sd(durations);
    e.duration_mean = d.mean;
    e.duration_std = d.sd;
  }
  return e;
}

std::vector<analysis::RolloutVideo> rollout_videos(const fs::path& summary, const fs::path& study) {
  const fs::path videos = summary.parent_path() / "videos";
  std::map<std::uint64_t, analysis::RolloutVideo> found;
  if (!fs::is_directory(videos)) return {};
  for (const auto& f : fs::directory_iterator(videos)) {
    const std::string name = f.path().filename().string();
    if (name.rfind("seed_", 0) != 0 || f.path().extension() != ".mp4") continue;
    analysis::RolloutVideo v;
    try {
      v.seed = std::stoull(name.substr(5));
    } catch (const std::exception&) {
      continue;
    }
    v.path = fs::relative(f.path(), study).string();
    found[v.seed] = v;
  }
  for (const data::RolloutOutcome& r : data::read_rollout_table(summary.parent_path() / data::kRolloutTableFile)) {
    const auto at = found.find(r.seed);
    if (at == found.end()) continue;
    at->second.success = r.success;
    at->second.steps = r.steps;
    at->second.target_in_view = r.target_in_view;
  }
  std::vector<analysis::RolloutVideo> out;
  for (const auto& [seed, v] : found) out.push_back(v);
  return out;
}

std::string loss_difference(const std::vector<double>& recorded, const std::vector<double>& again) {
  if (recorded.size() != again.size()) {
    return std::to_string(again.size()) + " epochs against the study's " + std::to_string(recorded.size());
  }
  for (size_t e = 0; e < recorded.size(); ++e) {
    if (std::abs(again[e] - recorded[e]) > kRetrainLossTolerance * std::abs(recorded[e])) {
      return "epoch " + std::to_string(e + 1) + " loss " + std::to_string(again[e]) + " against the study's " +
             std::to_string(recorded[e]);
    }
  }
  return {};
}

}  // namespace lookat::study
