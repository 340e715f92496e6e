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

#include "data/json_file.h"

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
  const nlohmann::json s = data::read_json_file(file, "delete its eval folder and rerun the study");
  const auto number = [](const nlohmann::json& v) { return v.is_null() ? NAN : v.get<double>(); };  // null: no success
  analysis::EvalPoint e{s.at("epoch"), s.at("episodes"), s.at("success_rate"), s.at("success_ci95")[0],
                        s.at("success_ci95")[1], number(s.at("duration_mean_steps")), number(s.at("duration_std_steps"))};
  if (s.contains("success_rate_within_paper_limit")) e.success_paper_limit = s.at("success_rate_within_paper_limit");
  if (s.contains("visible_fraction")) e.target_in_view = number(s.at("visible_fraction"));  // newer evaluations
  // Each rollout's outcome, for comparisons on the same seeds (eval writes
  // rollouts.csv as seed,success,...; a row it cannot read is left out).
  std::istringstream rows(read_text(file.parent_path() / "rollouts.csv"));
  std::string row;
  std::getline(rows, row);  // the header
  while (std::getline(rows, row)) {
    std::uint64_t seed = 0;
    int success = 0;
    char comma = 0;
    std::istringstream fields(row);
    if (fields >> seed >> comma >> success && comma == ',') e.outcomes[seed] = success != 0;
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
  // rollouts.csv: seed,success,steps,ik_failures,target_in_view (empty when not measured)
  std::istringstream rows(read_text(summary.parent_path() / "rollouts.csv"));
  std::string row;
  std::getline(rows, row);
  while (std::getline(rows, row)) {
    std::vector<std::string> fields;
    std::istringstream cells(row);
    for (std::string cell; std::getline(cells, cell, ',');) fields.push_back(cell);
    if (fields.size() < 3) continue;
    try {
      const auto at = found.find(std::stoull(fields[0]));
      if (at == found.end()) continue;
      at->second.success = fields[1] == "1";
      at->second.steps = std::stoi(fields[2]);
      if (fields.size() >= 5 && !fields[4].empty()) at->second.target_in_view = std::stod(fields[4]);
    } catch (const std::exception&) {
      continue;  // a torn row
    }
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
