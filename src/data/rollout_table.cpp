// rollouts.csv (rollout_table.h).
#include "data/rollout_table.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace lookat::data {

std::string rollout_table_header() { return "seed,success,steps,ik_failures,target_in_view\n"; }

std::string rollout_table_row(const RolloutOutcome& r) {
  char in_view[32] = "";
  if (std::isfinite(r.target_in_view)) std::snprintf(in_view, sizeof in_view, "%.17g", r.target_in_view);
  return std::to_string(r.seed) + "," + (r.success ? "1" : "0") + "," + std::to_string(r.steps) + "," +
         std::to_string(r.ik_failures) + "," + in_view + "\n";
}

std::vector<RolloutOutcome> read_rollout_table(const std::filesystem::path& csv) {
  std::vector<RolloutOutcome> rows;
  std::ifstream in(csv);
  std::stringstream text;
  text << in.rdbuf();
  std::string line;
  std::getline(text, line);  // header
  while (std::getline(text, line)) {
    if (text.eof()) break;  // no newline after it: torn
    RolloutOutcome r;
    int success = 0;
    std::istringstream row(line);
    char c1 = 0, c2 = 0, c3 = 0;
    if (!(row >> r.seed >> c1 >> success >> c2 >> r.steps >> c3 >> r.ik_failures) || c1 != ',' || c2 != ',' ||
        c3 != ',' || (success != 0 && success != 1) || r.steps < 0) {
      continue;
    }
    if (row.peek() == ',') {
      row.get();
      double in_view = 0;
      if (row >> in_view) r.target_in_view = in_view;
      row.clear();
    }
    if (!(row >> std::ws).eof()) continue;
    r.success = success != 0;
    rows.push_back(r);
  }
  return rows;
}

std::map<std::uint64_t, bool> read_success_by_seed(const std::filesystem::path& csv) {
  std::map<std::uint64_t, bool> success;
  for (const RolloutOutcome& r : read_rollout_table(csv)) success[r.seed] = r.success;
  return success;
}

}  // namespace lookat::data
