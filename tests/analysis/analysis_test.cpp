#include <gtest/gtest.h>

#include <iomanip>
#include <sstream>
#include <nlohmann/json.hpp>

#include <stb/stb_image.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <iterator>
#include <numbers>
#include <random>

#include "analysis/claims.h"
#include "analysis/frequency.h"
#include "analysis/plot.h"
#include "analysis/pages.h"
#include "analysis/report.h"
#include "analysis/viewpoint.h"
#include "data/dataset.h"
#include "support/dataset_file.h"
#include "support/temp_dir.h"

namespace lookat::analysis {
namespace {
using namespace base;  // the statistics the report quotes
namespace fs = std::filesystem;
using testing::TempDir;

Eigen::Index argmax(const Eigen::VectorXd& v) {
  Eigen::Index k = 0;
  v.maxCoeff(&k);
  return k;
}

TEST(LogSpectrum, PutsASinusoidsPeakInItsBin) {
  const int n = 256, cycles = 12;
  Eigen::MatrixXd x(n, 2);
  for (int t = 0; t < n; ++t) {
    x(t, 0) = std::sin(2 * std::numbers::pi * cycles * t / n);
    x(t, 1) = 0.5 * std::cos(2 * std::numbers::pi * cycles * t / n);
  }
  const Eigen::VectorXd X = log_spectrum(x);
  ASSERT_EQ(X.size(), n / 2 + 1);
  EXPECT_EQ(argmax(X), cycles);
  // |FFT| of a unit sine at its bin is n/2; of the 0.5 cosine n/4; averaged over the two columns.
  EXPECT_NEAR(X[cycles], 0.5 * (std::log1p(n / 2.0) + std::log1p(n / 4.0)), 1e-9);
  EXPECT_LT(X.maxCoeff() - X[cycles], 1e-12);
  EXPECT_LT((X.array() * (Eigen::ArrayXd::LinSpaced(X.size(), 0, X.size() - 1) != cycles).cast<double>()).maxCoeff(),
            1e-9);
}

TEST(LogSpectrum, PutsAConstantOnlyInBinZero) {
  const Eigen::MatrixXd x = Eigen::MatrixXd::Constant(100, 3, 0.7);
  const Eigen::VectorXd X = log_spectrum(x);
  EXPECT_NEAR(X[0], std::log1p(70.0), 1e-9);
  EXPECT_LT(X.tail(X.size() - 1).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT(high_frequency_content(X), 1e-12);
}

TEST(LogSpectrum, HighFrequencyContentGrowsWithNoise) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-0.2, 0.2);
  Eigen::MatrixXd smooth(512, 1), rough(512, 1);
  for (int t = 0; t < 512; ++t) {
    smooth(t, 0) = std::sin(0.02 * t);
    rough(t, 0) = smooth(t, 0) + jitter(rng);
  }
  EXPECT_GT(high_frequency_content(log_spectrum(rough)), high_frequency_content(log_spectrum(smooth)) + 0.5);
  EXPECT_THROW(log_spectrum(Eigen::MatrixXd(1, 3)), std::invalid_argument);
}

// Two demonstrations in which one joint swings at 8 cycles per 64 steps.
fs::path make_dataset(const TempDir& dir) {
  std::vector<data::Episode> episodes(2);
  for (int e = 0; e < 2; ++e) {
    episodes[e].seed = e;
    episodes[e].success = true;
    for (int t = 0; t < 64; ++t) {
      robot::Config q = robot::default_model().home;
      q[3] += 0.3 * std::sin(2 * std::numbers::pi * 8 * t / 64.0);
      episodes[e].qpos.push_back(q);
      episodes[e].actions.push_back(q);
      episodes[e].object.push_back({0, 0, 0});
    }
  }
  return testing::write_dataset(dir.path(), "swing", episodes, {"x", "y", "z"});
}

// The camera arm's J1 turns by 1 rad with minimum jerk over `move_s`, rests,
// then turns back: the camera's first rest is at move_s.
fs::path make_camera_dataset(const TempDir& dir, const std::vector<double>& move_s) {
  std::vector<data::Episode> episodes(move_s.size());
  for (size_t e = 0; e < move_s.size(); ++e) {
    episodes[e].seed = e;
    episodes[e].success = true;
    for (int t = 0; t < 150; ++t) {
      const double time = t / 50.0, tau = std::clamp(time / move_s[e], 0.0, 1.0);
      const double back = std::clamp((time - 2.0) / 0.5, 0.0, 1.0);
      robot::Config q = robot::default_model().home;
      q[robot::kViewRail + 1] += tau * tau * tau * (10 - 15 * tau + 6 * tau * tau) - back;
      episodes[e].qpos.push_back(q);
      episodes[e].actions.push_back(q);
      episodes[e].object.push_back({0, 0, 0});
    }
  }
  return testing::write_dataset(dir.path(), "camera", episodes, {"x", "y", "z"});
}

TEST(FirstViewTime, IsTheMedianTimeTheCameraFirstRests) {
  const TempDir dir;
  // The rest is reached where the speed falls below a tenth of its peak:
  // just before the end of the move (min-jerk slows down gradually).
  const double t = first_view_time_s(make_camera_dataset(dir, {0.6, 1.0, 1.6}), robot::default_model());
  EXPECT_GE(t, 0.8);
  EXPECT_LE(t, 1.0);
  const TempDir still;
  EXPECT_THROW(first_view_time_s(make_dataset(still), robot::default_model()), std::runtime_error);  // J3 only: no camera motion
}

TEST(AnalyseDataset, FindsTheSwingInEverySpaceAndWritesItsFiles) {
  const TempDir dir;
  const FrequencyAnalysis a = analyse_dataset(make_dataset(dir), {"C", "L_E"}, robot::default_model());
  EXPECT_EQ(a.task, "pick_place");
  EXPECT_EQ(a.samples, 128);
  ASSERT_EQ(a.spaces.size(), 2u);
  EXPECT_EQ(a.spaces[0].dim, 17);
  EXPECT_EQ(a.spaces[1].dim, 10);
  for (const SpaceSpectrum& s : a.spaces) {
    ASSERT_EQ(s.spectrum.size(), 65);
    // 16 cycles over the 128 concatenated samples; bin 0 holds the constant columns' offsets.
    EXPECT_EQ(argmax(s.spectrum.tail(64)) + 1, 16) << s.space;
    EXPECT_DOUBLE_EQ(s.hfc, high_frequency_content(s.spectrum));
  }
  const FrequencyFiles files = write_frequency_outputs(a, dir / "freq", false);
  std::ifstream csv(files.csv);
  std::string header, row;
  std::getline(csv, header);
  std::getline(csv, row);
  EXPECT_EQ(header.substr(0, 17), "space,bin_0,bin_1");
  EXPECT_EQ(std::count(header.begin(), header.end(), ','), 65);
  EXPECT_EQ(row.substr(0, 2), "C,");
  std::ifstream png(files.heatmap, std::ios::binary);
  char magic[4] = {};
  png.read(magic, 4);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  // Never replaced without force; replaced with it.
  const auto size = fs::file_size(files.csv);
  std::ofstream(files.csv) << "mine";
  EXPECT_THROW(write_frequency_outputs(a, dir / "freq", false), std::runtime_error);
  EXPECT_EQ(fs::file_size(files.csv), 4u);
  write_frequency_outputs(a, dir / "freq", true);
  EXPECT_EQ(fs::file_size(files.csv), size);
}

TEST(Plot, WritesALinePlotAndRefusesToReplaceIt) {
  const TempDir dir;
  LinePlot p{"success", "epoch", "success rate", {{"L_E", {10, 20, 30}, {0.2, 0.6, 0.9}}, {"C", {10, 20, 30}, {0, 0.1, 0.2}}}};
  write_line_plot_png(dir / "curve.png", p, false);
  // Each series is drawn in its own colour where its data lie: L_E's (the
  // first palette colour) rises from 0.2 to 0.9, C's (the second) stays low.
  int w = 0, h = 0, channels = 0;
  unsigned char* pixels = stbi_load((dir / "curve.png").c_str(), &w, &h, &channels, 3);
  ASSERT_NE(pixels, nullptr);
  struct Trace {
    int r, g, b;
    long n_left = 0, n_right = 0;
    double row_left = 0, row_right = 0;  // mean pixel rows (0 at the top)
  };
  std::array<Trace, 2> traces = {Trace{31, 119, 180}, Trace{214, 39, 40}};
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w * 3 / 4; ++x) {  // the plot area, not the legend on the right
      const unsigned char* px = pixels + 3 * (y * w + x);
      for (Trace& t : traces) {
        if (std::abs(px[0] - t.r) + std::abs(px[1] - t.g) + std::abs(px[2] - t.b) > 12) continue;
        if (x < w / 3) {
          ++t.n_left;
          t.row_left += y;
        } else if (x > w / 2) {
          ++t.n_right;
          t.row_right += y;
        }
      }
    }
  }
  stbi_image_free(pixels);
  for (Trace& t : traces) {
    ASSERT_GT(t.n_left, 50) << "no line of colour " << t.r << "," << t.g << "," << t.b << " on the left";
    ASSERT_GT(t.n_right, 50) << "no line of colour " << t.r << "," << t.g << "," << t.b << " on the right";
    t.row_left /= t.n_left;
    t.row_right /= t.n_right;
  }
  EXPECT_GT(traces[0].row_left - traces[0].row_right, 0.2 * h);  // rises across the plot
  EXPECT_GT(traces[1].row_left, traces[0].row_left);              // C lies below L_E
  EXPECT_GT(traces[1].row_right, traces[0].row_right + 0.3 * h);
  EXPECT_THROW(write_line_plot_png(dir / "curve.png", p, false), std::runtime_error);
  EXPECT_THROW(write_line_plot_png(dir / "empty.png", LinePlot{}, false), std::invalid_argument);
  EXPECT_FALSE(fs::exists(dir / "empty.png"));
}

EvalPoint at_epoch(int epoch, double success, double duration = 300) {
  return {epoch, 50, success, success - 0.1, success + 0.1, duration, 40, std::min(success, 0.8)};
}

// A cell of a report, the fields a test does not name left as they are: as in
// a study without validation seeds, its last evaluation is its chosen and its
// test point.
CellResult cell_of(const std::string& space, int dim, double hfc, std::vector<EvalPoint> evals) {
  CellResult c;
  c.space = space;
  c.dim = dim;
  c.hfc = hfc;
  c.evals = std::move(evals);
  if (!c.evals.empty()) c.chosen = c.test = c.evals.back();
  return c;
}

// A cell still short of its test evaluation.
CellResult unfinished(CellResult c) {
  c.chosen.reset();
  c.test.reset();
  return c;
}

TEST(Report, SetsTableOneBesideThePapersAndNamesTheBestSpaces) {
  const TempDir dir;
  StudyReport r;
  r.title = "study";
  TaskResult pp{"pick_place", 40, 100, "", {}};
  pp.cells = {cell_of("L_E", 10, 1.0, {at_epoch(20, 0.5), at_epoch(40, 0.86)}),
              cell_of("E_E", 13, 1.1, {at_epoch(40, 0.86, 320)}),
              cell_of("C", 17, 0.9, {at_epoch(40, 0.64, 350)}),
              unfinished(cell_of("L_Q", 10, 1.2, {at_epoch(20, 0.99, 200)}))};  // still training: not in Table I
  TaskResult other{"stacking", 10, 30, "", {cell_of("L_E", 10, 1.0, {at_epoch(10, 1.0)})}};
  TaskResult waiting{"microwave", 20, 100, "", {cell_of("L_E", 10, 1.0, {})}};  // not evaluated yet
  r.tasks = {pp, other, waiting};
  r.timings = {{"pick_place collect", 40}, {"pick_place L_E train", 600}};
  r.status = "Partial report: 5 of 6 evaluations done";
  const fs::path path = write_report(dir.path(), r);
  std::ifstream in(path);
  const std::string md((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const char* row : {"| pick_place (40) | L_E | **300.0** | **40.0** | **0.86 [0.76, 0.96]** | 0.80 | 0.92 |",
                          "| pick_place (40) | C | 350.0 | **40.0** | 0.64 [0.54, 0.74] | 0.64 | 0.00 |",
                          "| stacking (10) | L_E | **300.0** | **40.0** | **1.00 [0.90, 1.10]** | 0.80 | n/a |",
                          // ranks here 2.5, 2.5, 1 against the paper's 3, 2, 1
                          "- pick_place: best space here L_E / E_E, in the paper L_E; Spearman's ρ of this study's "
                          "success with the paper's over the spaces: +0.87 [-1.00, 1.00] (n = 3, Fisher z).",
                          "| sum over the stages (cells in parallel overlap) | 640.0 |"}) {
    EXPECT_NE(md.find(row), std::string::npos) << row << "\n" << md;
  }
  EXPECT_EQ(md.find("- stacking:"), std::string::npos);  // the paper has no such task
  // summary.json holds the same correlation, for the texts that quote it.
  std::ifstream js(dir / "summary.json");
  const nlohmann::json beside = nlohmann::json::parse(js).at("beside_paper");
  ASSERT_EQ(beside.size(), 1u);
  EXPECT_EQ(beside[0].at("task"), "pick_place");
  EXPECT_NEAR(beside[0].at("spearman_rho").get<double>(), 0.866, 1e-3);
  EXPECT_EQ(beside[0].at("n"), 3);
  EXPECT_EQ(md.find("| pick_place (40) | L_Q |"), std::string::npos);
  EXPECT_NE(md.find("| L_Q | 0.99 | - |"), std::string::npos);  // in the success-versus-epochs table
  EXPECT_NE(md.find("### microwave\n\nNo evaluation yet.\n\n## Frequency analysis"), std::string::npos) << md;
  EXPECT_NE(md.find("# study\n\n**Partial report: 5 of 6 evaluations done**\n"), std::string::npos);
  EXPECT_NEAR(paper_success("microwave", "L_Q"), 0.91, 1e-12);
  EXPECT_TRUE(std::isnan(paper_success("microwave", "X")));
  const std::string text = table_one_text(r);
  EXPECT_NE(text.find("0.64 [0.54, 0.74]   0.64    0.00"), std::string::npos) << text;
  EXPECT_EQ(md.find("Viewpoint held"), std::string::npos);  // no ablation in this study
  // Ties go to the shorter duration; a cell still training is not a candidate.
  EXPECT_EQ(best_cell(r.tasks[0])->space, "L_E");
  EXPECT_EQ(best_cell(r.tasks[2]), nullptr);
}

TEST(Report, ViewpointAblationAndTheStudySummary) {
  const TempDir dir;
  StudyReport r;
  r.title = "study";
  r.obs = "image";
  r.config_json = R"({"demos": {"pick_place": 100}})";
  TaskResult pp{"pick_place", 40, 100, "", {}};
  pp.cells = {cell_of("L_E", 10, 1.0, {at_epoch(40, 0.7)}), cell_of("C", 17, 0.9, {at_epoch(40, 0.2)}),
              unfinished(cell_of("E_E", 13, 0.9, {at_epoch(20, 0.9)}))};  // not at its last epoch: no row
  pp.cells[0].held = {{0.0, at_epoch(40, 0.1)}, {1.1, at_epoch(40, 0.5)}};
  pp.cells[0].policy = "results/cpu/policies/pick_place_L_E";
  pp.cells[1].held = {{0.0, at_epoch(40, 0.0)}, {1.1, at_epoch(40, 0.2)}};
  pp.first_view_s = 1.1;
  r.tasks = {pp};
  write_report(dir.path(), r);
  std::ifstream in(dir / "REPORT.md");
  const std::string md((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const char* part : {"Viewpoint held: from start / after T |", "| **0.70 [0.60, 0.80]** | 0.70 | 0.10 / 0.50 | 0.92 |",
                           "- pick_place: T = 1.1 s.", "`results/cpu/policies/pick_place_L_E`"}) {
    EXPECT_NE(md.find(part), std::string::npos) << part << "\n" << md;
  }
  std::ifstream js(dir / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(js);
  EXPECT_EQ(summary.at("config").at("demos").at("pick_place"), 100);
  ASSERT_EQ(summary.at("cells").size(), 2u);
  const nlohmann::json& le = summary.at("cells")[0];
  EXPECT_EQ(le.at("space"), "L_E");
  EXPECT_EQ(le.at("obs"), "image");
  EXPECT_EQ(le.at("episodes"), 50);
  EXPECT_DOUBLE_EQ(le.at("success_ci95")[0].get<double>(), 0.6);
  // 35 of 50 within the paper's limit: Wilson's 95 % interval, worked by hand.
  EXPECT_NEAR(le.at("success_within_paper_limit_ci95")[0].get<double>(), 0.5625, 1e-3);
  EXPECT_NEAR(le.at("success_within_paper_limit_ci95")[1].get<double>(), 0.8090, 1e-3);
  EXPECT_EQ(le.at("viewpoint_ablation").size(), 2u);
  EXPECT_DOUBLE_EQ(le.at("viewpoint_ablation")[1].at("hold_after_s").get<double>(), 1.1);
  EXPECT_DOUBLE_EQ(le.at("viewpoint_ablation")[1].at("success_rate").get<double>(), 0.5);
  EXPECT_EQ(le.at("policy"), "results/cpu/policies/pick_place_L_E");
  EXPECT_TRUE(summary.at("cells")[1].at("policy").is_null());
}

// The frequency section's correlations come with their interval, as the claims table's do.
TEST(Report, FrequencySectionGivesEachCorrelationWithItsInterval) {
  const TempDir dir;
  StudyReport r;
  r.title = "study";
  TaskResult pp{"pick_place", 40, 100, "", {}};
  // Success ranks 4 3 2 1 against HFC (and dimension) ranks 1 3 2 4: ρ = 1 − 6 · 18 / (4 · 15) = −0.80;
  // Fisher's z with Bonett and Wright's error over n = 4 gives [−0.998, 0.819].
  pp.cells = {cell_of("L_E", 10, 1.0, {at_epoch(40, 0.9)}), cell_of("E_E", 12, 1.2, {at_epoch(40, 0.7)}),
              cell_of("E_Q", 11, 1.1, {at_epoch(40, 0.5)}), cell_of("C", 13, 1.3, {at_epoch(40, 0.2)})};
  r.tasks = {pp};
  write_report(dir.path(), r);
  std::ifstream in(dir / "REPORT.md");
  const std::string md((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(md.find("Spearman's ρ of success with HFC: -0.80 [-1.00, 0.82]; with dimension: -0.80 [-1.00, 0.82] "
                    "(n = 4, Fisher z)."),
            std::string::npos)
      << md;
}

// With validation seeds each cell reports its chosen checkpoint's test
// rollouts, and the best space is the best on validation, whatever the test
// says; the report and summary.json say which seeds did what.
TEST(Report, ChoosesOnTheValidationSeedsAndReportsTheTestSeeds) {
  EXPECT_EQ(chosen_epoch({at_epoch(4, 0.5), at_epoch(8, 0.7), at_epoch(12, 0.6)}), 8);
  EXPECT_EQ(chosen_epoch({at_epoch(4, 0.7), at_epoch(8, 0.7), at_epoch(12, 0.6)}), 8);  // ties: the later
  EXPECT_EQ(chosen_epoch({at_epoch(4, 0.0), at_epoch(8, 0.0)}), 8);
  EXPECT_EQ(chosen_epoch({}), 0);
  const TempDir dir;
  StudyReport r;
  r.title = "study";
  r.seeds = {0, 2000000, 50, 1000000, 40};
  TaskResult pp{"pick_place", 12, 100, "", {}};
  // L_E chose epoch 8 (0.80 on validation) and scores 0.60 on test; E_E is
  // better on test (0.75) but worse on validation (0.70 at its epoch 12).
  CellResult le = cell_of("L_E", 10, 1.0, {at_epoch(4, 0.5), at_epoch(8, 0.8), at_epoch(12, 0.7)});
  le.chosen = le.evals[1];
  le.test = at_epoch(8, 0.6);
  le.test->episodes = 40;
  CellResult ee = cell_of("E_E", 13, 1.1, {at_epoch(4, 0.2), at_epoch(8, 0.6), at_epoch(12, 0.7)});
  ee.test = at_epoch(12, 0.75);
  pp.cells = {le, ee, unfinished(cell_of("C", 17, 0.9, {at_epoch(4, 0.0)}))};
  r.tasks = {pp};
  EXPECT_EQ(best_cell(r.tasks[0])->space, "L_E");
  write_report(dir.path(), r);
  std::ifstream in(dir / "REPORT.md");
  const std::string md((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const char* part : {"Validation: 50 seeds from 2000000 to 2000049", "Test: 40 seeds from 1000000 to 1000039",
                           "at each cell's chosen checkpoint, on the test seeds", "| Chosen epoch (validation) |",
                           "| pick_place (12) | L_E | 8 (0.80) | **300.0** | **40.0** | 0.60 [0.50, 0.70] |",
                           "| pick_place (12) | E_E | 12 (0.70) | **300.0** | **40.0** | **0.75 [0.65, 0.85]** |",
                           "On the validation seeds: these evaluations choose the checkpoints."}) {
    EXPECT_NE(md.find(part), std::string::npos) << part << "\n" << md;
  }
  EXPECT_EQ(md.find("| pick_place (12) | C |"), std::string::npos);
  EXPECT_EQ(md.find("biased upward"), std::string::npos);
  std::ifstream js(dir / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(js);
  EXPECT_EQ(summary.at("seeds").at("validation").at("first"), 2000000);
  EXPECT_EQ(summary.at("seeds").at("validation").at("rollouts"), 50);
  EXPECT_EQ(summary.at("seeds").at("test").at("rollouts"), 40);
  EXPECT_EQ(summary.at("seeds").at("collection"), 0);
  ASSERT_EQ(summary.at("cells").size(), 2u);
  const nlohmann::json& cell = summary.at("cells")[0];
  EXPECT_EQ(cell.at("chosen_epoch"), 8);
  EXPECT_EQ(cell.at("epochs"), 12);
  EXPECT_DOUBLE_EQ(cell.at("validation").at("success_rate").get<double>(), 0.8);
  EXPECT_DOUBLE_EQ(cell.at("success_rate").get<double>(), 0.6);
  EXPECT_EQ(cell.at("episodes"), 40);
  // Without validation seeds the report says where the choice was made.
  r.seeds.validation_rollouts = 0;
  write_report(dir.path(), r);
  std::ifstream again(dir / "REPORT.md");
  const std::string plain((std::istreambuf_iterator<char>(again)), std::istreambuf_iterator<char>());
  EXPECT_NE(plain.find("chosen on the same test seeds that report it, so its success is biased upward"), std::string::npos)
      << plain;
  EXPECT_EQ(plain.find("Chosen epoch"), std::string::npos);
}

// A cell trained with several policy seeds: the mean and range over its
// runs' test success, and the pooled rate with Wilson's interval.
TEST(Report, GivesTheSpreadOverTrainingSeeds) {
  const TempDir dir;
  StudyReport r;
  r.title = "study";
  TaskResult pp{"pick_place", 12, 100, "", {}};
  CellResult le = cell_of("L_E", 10, 1.0, {at_epoch(12, 0.6)});
  le.further_runs = {{1, at_epoch(8, 0.7), at_epoch(8, 0.5)}, {2, at_epoch(12, 0.8), at_epoch(12, 0.7)}, {3, {}, {}}};
  pp.cells = {le, cell_of("C", 17, 0.9, {at_epoch(12, 0.1)})};
  r.tasks = {pp};
  const std::optional<SeedSpread> s = seed_spread(pp.cells[0]);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->runs, 3);  // the fourth has no test evaluation yet
  EXPECT_NEAR(s->mean, 0.6, 1e-12);
  EXPECT_DOUBLE_EQ(s->min, 0.5);
  EXPECT_DOUBLE_EQ(s->max, 0.7);
  EXPECT_EQ(s->successes, 90);
  EXPECT_EQ(s->episodes, 150);
  EXPECT_EQ(std::pair(s->pooled_low, s->pooled_high), wilson_interval(90, 150));
  EXPECT_FALSE(seed_spread(pp.cells[1]));
  write_report(dir.path(), r);
  std::ifstream in(dir / "REPORT.md");
  const std::string md((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(md.find("| 0.60 (0.50–0.70), n = 3; pooled 0.60 [0.52, 0.67] | 0.92 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| 0.10 [0.00, 0.20] | 0.10 | - | 0.00 |"), std::string::npos) << md;
  std::ifstream js(dir / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(js);
  const nlohmann::json& cell = summary.at("cells")[0];
  ASSERT_EQ(cell.at("training_runs").size(), 3u);
  EXPECT_EQ(cell.at("training_runs")[1].at("training_seed"), 1);
  EXPECT_EQ(cell.at("training_runs")[1].at("chosen_epoch"), 8);
  EXPECT_EQ(cell.at("over_training_seeds").at("pooled_episodes"), 150);
  EXPECT_TRUE(summary.at("cells")[1].at("over_training_seeds").is_null());
}

// A study that compares cameras: a table per task, best first, the moving
// camera's best against the best fixed one; one space's cells under several
// cameras are told apart in the curves and listed once in the spectra.
TEST(Report, ComparesTheMovingCameraWithTheFixedOnes) {
  const TempDir dir;
  StudyReport r;
  r.title = "study";
  r.obs = "image";
  TaskResult t{"occluded_pick", 12, 100, "", {}};
  const auto cell = [](const std::string& space, int dim, const std::string& camera, double success, double in_view) {
    CellResult c = cell_of(space, dim, space == "M_E" ? 1.3 : 1.4, {at_epoch(12, success)});
    c.camera = camera;
    c.evals.back().target_in_view = c.test->target_in_view = in_view;
    return c;
  };
  t.cells = {cell("L_E", 10, "ego", 0.8, 0.97), cell("M_E", 7, "static:overview", 0.3, 0.33),
             cell("M_E", 7, "wrist", 0.5, 0.99), cell("E_E", 13, "ego", 0.6, 0.95)};
  t.cells[0].policy = "policies/occluded_pick_L_E";
  t.cells[2].video = "runs/occluded_pick_M_E_wrist/eval/epoch_12/videos/seed_1000000.mp4";
  r.tasks = {t};
  write_report(dir.path(), r);
  std::ifstream in(dir / "REPORT.md");
  const std::string md((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t table = md.find("## Moving camera against fixed cameras");
  ASSERT_NE(table, std::string::npos) << md;
  const std::vector<std::string> rows = {"| ego (moving) | L_E | 0.80 [0.70, 0.90] | 0.80 | 0.97 |",
                                         "| ego (moving) | E_E | 0.60 [0.50, 0.70] | 0.60 | 0.95 |",
                                         "| wrist | M_E | 0.50 [0.40, 0.60] | 0.50 | 0.99 |",
                                         "| static:overview | M_E | 0.30 [0.20, 0.40] | 0.30 | 0.33 |"};
  size_t at = table;
  for (const std::string& row : rows) {  // in this order: best first
    const size_t found = md.find(row, at);
    ASSERT_NE(found, std::string::npos) << row << "\n" << md;
    at = found;
  }
  EXPECT_NE(md.find("The moving camera's best (L_E, 0.80 [0.70, 0.90]) against the best fixed camera (wrist, M_E, "
                    "0.50 [0.40, 0.60]): +0.30; the intervals do not overlap."),
            std::string::npos)
      << md;
  // The exported policy and the videos are named by cell: one space may have several.
  EXPECT_NE(md.find("best cell of each task"), std::string::npos) << md;
  EXPECT_NE(md.find("- occluded_pick L_E (ego): `policies/occluded_pick_L_E`"), std::string::npos) << md;
  EXPECT_NE(md.find("its camera's view beside the overview"), std::string::npos) << md;
  EXPECT_NE(md.find("- occluded_pick M_E (wrist): [runs/occluded_pick_M_E_wrist/"), std::string::npos) << md;
  EXPECT_NE(md.find("| M_E (wrist) | 0.50 |"), std::string::npos) << md;  // the success-versus-epochs table
  EXPECT_NE(md.find("| M_E (static:overview) | 0.30 |"), std::string::npos) << md;
  const size_t spectra = md.find("## Frequency analysis");
  ASSERT_NE(spectra, std::string::npos);
  EXPECT_NE(md.find("| M_E | 7 | 1.3000 | - |", spectra), std::string::npos) << md;  // no cell through the ego camera
  EXPECT_EQ(md.find("| M_E | 7 |", md.find("| M_E | 7 |", spectra) + 1), std::string::npos) << md;  // listed once
  EXPECT_NE(md.find("| L_E | 10 | 1.4000 | 0.80 |", spectra), std::string::npos) << md;
}

// Rollouts of n seeds from 1000, the first `successes` of them successful.
std::map<std::uint64_t, bool> outcomes(int n, int successes) {
  std::map<std::uint64_t, bool> out;
  for (int i = 0; i < n; ++i) out[1000 + i] = i < successes;
  return out;
}

// A finished cell: its first evaluation at epoch 4, its test at 12, on 50 seeds.
CellResult tested(const std::string& space, int dim, double hfc, int successes, int first_successes = -1) {
  if (first_successes < 0) first_successes = successes;
  EvalPoint test = at_epoch(12, successes / 50.0);
  test.outcomes = outcomes(50, successes);
  EvalPoint first = at_epoch(4, first_successes / 50.0);
  first.outcomes = outcomes(50, first_successes);
  return cell_of(space, dim, hfc, {first, test});
}

// Each ablation: its success and its paired difference from the cell's own
// test rollouts, in REPORT.md and summary.json; a cell without them has no row.
TEST(Report, AblationsGiveEachChangeWithItsPairedDifference) {
  const TempDir dir;
  StudyReport r;
  r.title = "study";
  r.obs = "image";
  TaskResult t{"pick_place", 12, 100, "", {}};
  t.cells = {tested("L_E", 10, 1.0, 40), tested("C", 17, 1.2, 20)};
  EvalPoint black = at_epoch(12, 0.2), expert = at_epoch(12, 0.8), held = at_epoch(12, 0.0);
  black.outcomes = outcomes(50, 10);  // 30 seeds lost, none gained
  expert.outcomes = outcomes(50, 40);
  held.outcomes = outcomes(50, 0);
  t.cells[0].ablated = {{"black_image", black}, {"expert_viewpoint", expert}};
  t.cells[0].held = {{0.0, held}};
  r.tasks = {t};
  write_report(dir.path(), r);
  std::ifstream in(dir / "REPORT.md");
  const std::string md((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const Difference lost = paired_difference(black.outcomes, t.cells[0].test->outcomes);
  EXPECT_DOUBLE_EQ(lost.estimate, -0.6);
  EXPECT_LT(lost.high, 0.0);
  std::ostringstream row;
  row << std::fixed << std::setprecision(2) << "| pick_place | L_E | 0.80 [" << t.cells[0].test->ci_low << ", "
      << t.cells[0].test->ci_high << "] | 0.20 (-0.60 [" << lost.low << ", " << lost.high << "]) | 0.80 (+0.00 [";
  EXPECT_NE(md.find("## Ablations: what the camera does for the policy"), std::string::npos) << md;
  EXPECT_NE(md.find("| Task | Space | Own | Black image | Expert viewpoint | Held from the start |"), std::string::npos) << md;
  EXPECT_NE(md.find(row.str()), std::string::npos) << row.str() << "\n" << md;
  EXPECT_EQ(md.find("| pick_place | C |", md.find("## Ablations")), std::string::npos);  // no ablations: no row
  std::ifstream js(dir / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(js);
  const nlohmann::json& ablations = summary.at("cells")[0].at("ablations");
  EXPECT_DOUBLE_EQ(ablations.at("black_image").at("difference").get<double>(), -0.6);
  EXPECT_DOUBLE_EQ(ablations.at("black_image").at("difference_ci95")[1].get<double>(), lost.high);
  EXPECT_EQ(ablations.at("black_image").at("paired_seeds"), 50);
  EXPECT_DOUBLE_EQ(ablations.at("expert_viewpoint").at("difference").get<double>(), 0.0);
  EXPECT_TRUE(summary.at("cells")[1].at("ablations").empty());
  // The web page beside it has the same table rows and ablations.
  std::ifstream page_in(dir / "report" / "index.html");
  const std::string page((std::istreambuf_iterator<char>(page_in)), std::istreambuf_iterator<char>());
  EXPECT_NE(page.find("<tr data-task=\"pick_place\" data-space=\"L_E\""), std::string::npos);
  EXPECT_NE(page.find("<tr data-ablation=\"black_image\"><td>black_image</td><td class=\"n\">0.20 ["), std::string::npos);
  EXPECT_NE(page.find("-0.60 ["), std::string::npos);
  EXPECT_EQ(html_escape("a<b & \"c\"'"), "a&lt;b &amp; &quot;c&quot;&#39;");
}

// Each claim: its difference on the same seeds, its interval and verdict.
TEST(Claims, TestThePapersClaimsOnPairedRollouts) {
  TaskResult t{"pick_place", 12, 100, "", {}};
  t.cells = {tested("C", 17, 1.2, 5), tested("E_E", 13, 1.3, 15, 2), tested("E_Q", 15, 1.4, 30),
             tested("E_AA", 15, 1.5, 22), tested("L_E", 10, 1.25, 40, 20), tested("L_Q", 11, 1.3, 32),
             tested("L_AA", 11, 1.35, 31)};
  const std::vector<Claim> claims = test_claims(t);
  const auto find = [&](const std::vector<Claim>& all, const std::string& what) -> const Claim& {
    for (const Claim& c : all) {
      if (c.claim.rfind(what, 0) == 0) return c;
    }
    ADD_FAILURE() << "no claim " << what;
    return all.front();
  };
  const Claim& euler = find(claims, "look-at beats end-effector (Euler)");
  EXPECT_EQ(euler.comparison, "L_E − E_E");
  EXPECT_NEAR(euler.shown, 0.5, 1e-12);
  EXPECT_EQ(euler.verdict, Verdict::holds);
  EXPECT_EQ(euler.interval, "paired seeds, 50 (Newcombe)");
  EXPECT_EQ(find(claims, "Euler beats quaternion (end-effector)").verdict, Verdict::contradicted);  // 15 against 30 of 50
  const Claim& aa = find(claims, "look-at beats end-effector (axis-angle)");  // 31 against 22
  EXPECT_NEAR(aa.shown, 0.18, 1e-12);
  EXPECT_EQ(aa.verdict, verdict_of(aa.difference));
  const Claim& c_worst = find(claims, "C-space is worst");
  EXPECT_EQ(c_worst.claim, "C-space is worst (6 of 6 pairs hold)");
  EXPECT_EQ(c_worst.comparison, "weakest: E_E − C");
  EXPECT_EQ(c_worst.verdict, Verdict::holds);
  EXPECT_NEAR(find(claims, "look-at learns faster (Euler, first evaluation)").shown, 18 / 50.0, 1e-12);
  const Claim& hfc = find(claims, "success falls as HFC rises");
  EXPECT_EQ(hfc.interval, "Spearman over 7 spaces (Fisher z)");
  EXPECT_LT(hfc.shown_low, hfc.shown);
  EXPECT_LT(hfc.shown, hfc.shown_high);
  // Several training runs: the difference of the means over runs, with the
  // interval of the bootstrap over runs and then seeds.
  CellResult& le = t.cells[4];
  CellResult& ee = t.cells[1];
  for (int k = 1; k <= 2; ++k) {
    EvalPoint l = *le.test, e = *ee.test;
    l.outcomes = outcomes(50, 40 - 5 * k);
    e.outcomes = outcomes(50, 15 + 5 * k);
    le.further_runs.push_back({k, l, l});
    ee.further_runs.push_back({k, e, e});
  }
  const std::vector<Claim> with_runs = test_claims(t);
  const Claim& spread = find(with_runs, "look-at beats end-effector (Euler)");
  EXPECT_EQ(spread.interval, "bootstrap over 3 and 3 training runs, then seeds");
  EXPECT_NEAR(spread.shown, (0.8 + 0.7 + 0.6) / 3 - (0.3 + 0.4 + 0.5) / 3, 1e-12);
  EXPECT_EQ(spread.difference.n, 3);
  EXPECT_EQ(spread.verdict, Verdict::holds);
  EXPECT_LT(spread.shown_high - spread.shown_low, 0.5);
  // Which of E_E's runs is set beside which of L_E's changes nothing: the runs are not paired.
  TaskResult shuffled = t;
  std::swap(shuffled.cells[1].further_runs[0], shuffled.cells[1].further_runs[1]);
  std::swap(*shuffled.cells[1].test, shuffled.cells[1].further_runs[0].test.value());
  const std::vector<Claim> shuffled_claims = test_claims(shuffled);
  const Claim& same = find(shuffled_claims, "look-at beats end-effector (Euler)");
  EXPECT_EQ(same.shown_low, spread.shown_low);
  EXPECT_EQ(same.shown_high, spread.shown_high);
  // A cell of three runs against one of one run: their means, the bootstrap too.
  EXPECT_EQ(find(with_runs, "Euler beats quaternion (end-effector)").interval,
            "bootstrap over 3 and 1 training runs, then seeds");
  // The report gives the claims, and summary.json too.
  const TempDir dir;
  StudyReport r;
  r.title = "study";
  r.tasks = {t};
  write_report(dir.path(), r);
  std::ifstream in(dir / "REPORT.md");
  const std::string md((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(md.find("## The paper's claims, tested"), std::string::npos);
  EXPECT_NE(md.find("| pick_place | Euler beats quaternion (end-effector) | E_E − E_Q | -0.20 ["), std::string::npos) << md;
  std::ifstream js(dir / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(js);
  ASSERT_EQ(summary.at("claims").size(), with_runs.size());
  EXPECT_EQ(summary.at("claims")[0].at("verdict"), to_string(with_runs[0].verdict));
}

}  // namespace
}  // namespace lookat::analysis
