// `lookat compare`: two evaluations of the same seeds, side by side, with the
// paired difference of their success rates (the study's own statistic).
#include <filesystem>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "analysis/interval_text.h"
#include "base/statistics.h"
#include "cli/commands.h"
#include "base/number_text.h"
#include "data/rollout_table.h"

namespace lookat::cli {
namespace {

namespace fs = std::filesystem;

// An evaluation folder (eval/<checkpoint>/) or its rollouts.csv, as success by seed.
std::map<std::uint64_t, bool> read_outcomes(const std::string& given) {
  const fs::path csv = fs::is_directory(given) ? fs::path(given) / data::kRolloutTableFile : fs::path(given);
  if (!fs::is_regular_file(csv)) {
    throw std::invalid_argument(given + " holds no " + data::kRolloutTableFile +
                                ": give an evaluation folder (a run's eval/<checkpoint>/, or lookat eval's --out) "
                                "or its rollouts.csv");
  }
  std::map<std::uint64_t, bool> outcomes = data::read_success_by_seed(csv);
  if (outcomes.empty()) throw std::invalid_argument(csv.string() + " has no finished rollout");
  return outcomes;
}

}  // namespace

void add_compare_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "compare",
      "Compare two evaluations rollout by rollout: each one's success with its 95 % Wilson interval, and\n"
      "A minus B over the seeds both ran, with Newcombe's 95 % interval for paired rates (the study's\n"
      "statistic: docs/study.md). Evaluate both on the same --seed and --episodes.");
  auto a = std::make_shared<std::string>(), b = std::make_shared<std::string>();
  auto as_json = std::make_shared<bool>(false);
  cmd->add_option("A", *a, "an evaluation folder (eval/<checkpoint>/ or eval's --out) or its rollouts.csv")->required();
  cmd->add_option("B", *b, "the other, evaluated on the same seeds")->required();
  cmd->add_flag("--json", *as_json, "print JSON");
  cmd->callback([&action, a, b, as_json] {
    action = [=] {
      const std::map<std::uint64_t, bool> outcomes_a = read_outcomes(*a), outcomes_b = read_outcomes(*b);
      std::map<std::uint64_t, bool> shared_a, shared_b;
      int both = 0, only_a = 0, only_b = 0;
      for (const auto& [seed, success] : outcomes_a) {
        const auto it = outcomes_b.find(seed);
        if (it == outcomes_b.end()) continue;
        shared_a[seed] = success;
        shared_b[seed] = it->second;
        both += success && it->second;
        only_a += success && !it->second;
        only_b += !success && it->second;
      }
      if (shared_a.empty()) {
        throw std::invalid_argument(*a + " and " + *b +
                                    " share no seed: evaluate both with the same --seed and --episodes");
      }
      const base::Difference d = base::paired_difference(shared_a, shared_b);
      const int n = static_cast<int>(shared_a.size()), neither = n - both - only_a - only_b;
      const auto rate = [n](int successes) {
        const auto [low, high] = base::wilson_interval(successes, n);
        return std::tuple{static_cast<double>(successes) / n, low, high};
      };
      const auto [rate_a, low_a, high_a] = rate(both + only_a);
      const auto [rate_b, low_b, high_b] = rate(both + only_b);
      if (*as_json) {
        const nlohmann::json j{
            {"a", {{"path", *a}, {"rollouts", outcomes_a.size()}, {"success", rate_a}, {"ci95", {low_a, high_a}}}},
            {"b", {{"path", *b}, {"rollouts", outcomes_b.size()}, {"success", rate_b}, {"ci95", {low_b, high_b}}}},
            {"shared_seeds", n},
            {"pairs", {{"both", both}, {"only_a", only_a}, {"only_b", only_b}, {"neither", neither}}},
            {"a_minus_b", {{"estimate", d.estimate}, {"ci95", {d.low, d.high}}, {"interval", "newcombe_paired"}}}};
        std::cout << j.dump(2) << "\n";
        return 0;
      }
      const auto line = [n](const char* name, const std::string& path, std::size_t all, double r, double lo,
                            double hi) {
        std::cout << name << ": " << base::fixed(r, 2) << " [" << base::fixed(lo, 2) << ", " << base::fixed(hi, 2)
                  << "] over the " << n << " shared seeds (" << all << " rollouts in " << path << ")\n";
      };
      line("A", *a, outcomes_a.size(), rate_a, low_a, high_a);
      line("B", *b, outcomes_b.size(), rate_b, low_b, high_b);
      std::cout << "A - B: " << analysis::signed_interval(d) << " (Newcombe's paired 95 % interval; "
                << (d.low > 0 ? "A is better" : d.high < 0 ? "B is better" : "not shown either way") << ")\n"
                << "pairs: both succeeded " << both << ", only A " << only_a << ", only B " << only_b << ", neither "
                << neither << "\n";
      return 0;
    };
  });
}

}  // namespace lookat::cli
