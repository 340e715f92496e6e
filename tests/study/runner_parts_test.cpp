// The study runner's parts, each without the CLI: where files lie, what a
// stage costs, how progress and timings.json add up, what the runner reads
// back from its children's files, and the pool that runs cells side by side.
#include <gtest/gtest.h>

#include <atomic>
#include <nlohmann/json.hpp>
#include <fstream>
#include <stdexcept>

#include "study/binary.h"
#include "study/cost_model.h"
#include "study/layout.h"
#include "study/progress.h"
#include "study/run_outputs.h"
#include "study/worker_pool.h"
#include "support/temp_dir.h"

namespace lookat::study {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

StudyConfig occlusion_like() {
  StudyConfig c;
  c.tasks = {"occluded_pick", "pick_place"};
  c.demos = {{"occluded_pick", 10}, {"pick_place", 20}};
  c.epochs = {{"occluded_pick", 4}, {"pick_place", 4}};
  c.cells = {{"occluded_pick", "L_E", "ego"}, {"occluded_pick", "M_E", "static:overview"},
             {"occluded_pick", "M_E", "wrist"}, {"pick_place", "C", "ego"}};
  return c;
}

TEST(StudyLayout, NamesFilesByTaskSpaceAndCamera) {
  const StudyConfig c = occlusion_like();
  const StudyLayout layout("/s", c);
  EXPECT_EQ(layout.cells().size(), 4u);
  EXPECT_EQ(layout.cells_of("occluded_pick").size(), 3u);
  EXPECT_EQ(layout.run_dir(c.cells[0]), fs::path("/s/runs/occluded_pick_L_E"));
  EXPECT_EQ(layout.run_dir(c.cells[1]), fs::path("/s/runs/occluded_pick_M_E_overview"));
  EXPECT_EQ(StudyLayout::cell_stage(c.cells[1]), "occluded_pick M_E @static:overview");
  EXPECT_EQ(layout.dataset("occluded_pick", "wrist"), fs::path("/s/data/occluded_pick_wrist.h5"));
  EXPECT_EQ(layout.dataset("pick_place", "ego"), fs::path("/s/data/pick_place.h5"));
  // Each dataset once, in the cells' order; a cell needs its own and its task's spectra's.
  const std::vector<DatasetRef> datasets = layout.datasets();
  ASSERT_EQ(datasets.size(), 4u);
  EXPECT_EQ(datasets[1], (DatasetRef{"occluded_pick", "static:overview"}));
  EXPECT_EQ(layout.spectra_camera("occluded_pick"), "ego");
  EXPECT_EQ(layout.datasets_of(c.cells[2]), (std::vector<DatasetRef>{{"occluded_pick", "wrist"}, {"occluded_pick", "ego"}}));
  EXPECT_EQ(layout.datasets_of(c.cells[0]).size(), 1u);
  EXPECT_EQ(layout.summary(c.cells[3], 4), fs::path("/s/runs/pick_place_C/eval/epoch_4/summary.json"));
  EXPECT_EQ(layout.summary(c.cells[3], 4, {{eval::ViewpointMode::hold, 1.0}, eval::ImageContent::seen}),
            fs::path("/s/runs/pick_place_C/eval/epoch_4-hold-after-1s/summary.json"));
  EXPECT_EQ(layout.summary(c.cells[3], 4, study_ablation("other_image")),
            fs::path("/s/runs/pick_place_C/eval/epoch_4-other-image/summary.json"));
  EXPECT_EQ(layout.summary(c.cells[3], 4, {}, EvalSeeds::validation),
            fs::path("/s/runs/pick_place_C/eval/validation_epoch_4/summary.json"));
  // A further training run has a folder of its own; the task's cells are the first runs.
  StudyConfig seeded = c;
  seeded.training_seeds = 2;
  seeded.seeded_spaces = {"L_E"};
  const StudyLayout with_seeds("/s", seeded);
  ASSERT_EQ(with_seeds.cells().size(), 5u);
  EXPECT_EQ(with_seeds.run_dir(with_seeds.cells()[4]), fs::path("/s/runs/occluded_pick_L_E_seed1"));
  EXPECT_EQ(StudyLayout::cell_stage(with_seeds.cells()[4]), "occluded_pick L_E seed 1");
  EXPECT_EQ(with_seeds.cells_of("occluded_pick").size(), 3u);
  EXPECT_EQ(with_seeds.runs_of(c.cells[0]).size(), 2u);
  // A cell in the world frame is a cell of its own, in name and spectra; the
  // default frame's names are those of studies before the setting.
  const StudyConfig frames = load_study_config("rotation-frame");
  const StudyLayout by_frame("/s", frames);
  EXPECT_EQ(by_frame.run_dir(frames.cell_list()[1]), fs::path("/s/runs/pick_place_E_E_world_seed1"));
  EXPECT_EQ(StudyLayout::cell_stage(frames.cell_list()[1]), "pick_place E_E (world frame) seed 1");
  EXPECT_EQ(by_frame.run_dir(frames.cell_list()[3]), fs::path("/s/runs/pick_place_E_E"));
  EXPECT_EQ(by_frame.frames_of("pick_place"), (std::vector<std::string>{"arm_mount", "world"}));
  EXPECT_EQ(by_frame.freq_dir("pick_place", "world"), fs::path("/s/freq/pick_place_world"));
  EXPECT_EQ(by_frame.freq_dir("pick_place"), fs::path("/s/freq/pick_place"));
  // A dataset of one's own is used where it is.
  StudyConfig own = c;
  own.datasets = {{"pick_place", "mine.h5"}};
  EXPECT_EQ(StudyLayout("/s", own).dataset("pick_place", "ego"), fs::path("mine.h5"));
}

TEST(CostModel, WeighsImagesDemosAndRollouts) {
  StudyConfig c = occlusion_like();
  c.preset = "tiny";
  policy::PolicyConfig privileged = c.policy_config();
  privileged.obs = policy::ObsMode::privileged;
  policy::PolicyConfig image = privileged;
  image.obs = policy::ObsMode::image;
  const CostModel p(c, privileged), i(c, image);
  EXPECT_GT(i.train("pick_place", 5000), 2 * p.train("pick_place", 5000));
  EXPECT_GT(i.eval(c.rollouts), 2 * p.eval(c.rollouts));
  EXPECT_DOUBLE_EQ(p.collect("pick_place", false), 2 * p.collect("occluded_pick", false));  // 20 demos against 10
  EXPECT_EQ(p.collect("pick_place", true), 0.0);
  // Once the dataset's steps are known they replace the estimate: more steps, more samples.
  EXPECT_GT(p.training_samples("pick_place", 20000), p.training_samples("pick_place", 2000));
  EXPECT_DOUBLE_EQ(p.eval(2 * c.rollouts), 2 * p.eval(c.rollouts));
}

TEST(StudyProgress, CountsWorkAndMergesTimingsOfOtherRunners) {
  TempDir dir;
  const fs::path timings = dir / "timings.json", lock = dir / "locks" / "timings.lock";
  std::vector<StudyEvent> events;
  const auto totals = [] { return StudyProgress::Totals{4, 100.0}; };
  StudyProgress a(timings, lock, [&](const StudyEvent& e) { events.push_back(e); }, totals);
  StudyProgress b(timings, lock, [](const StudyEvent&) {}, totals);  // a second runner of the same study
  a.load_timings();
  b.load_timings();
  a.event("collect", "collect", 10.0);
  ASSERT_FALSE(events.empty());
  EXPECT_DOUBLE_EQ(events.back().work_done, 10.0);  // a running stage counts what it has done
  a.finished("collect", 3.0, false, 20.0);
  a.finished("freq", 0.0, true, 5.0);
  EXPECT_EQ(events.back().stages_done, 2);
  EXPECT_EQ(events.back().stages_reused, 1);
  EXPECT_DOUBLE_EQ(events.back().work_done, 25.0);
  EXPECT_DOUBLE_EQ(events.back().work_reused, 5.0);
  a.add_planned_work(50.0);
  a.event("retrain");
  EXPECT_DOUBLE_EQ(events.back().work_total, 150.0);
  EXPECT_EQ(a.stages_run(), 1);
  EXPECT_EQ(a.stages_reused(), 1);
  // b started before a wrote; its write keeps a's stage, and a later write of a keeps b's.
  b.finished("train", 7.0, false, 0.0);
  a.finished("eval", 2.0, false, 0.0);
  const std::vector<std::pair<std::string, double>> merged = a.timings();
  ASSERT_EQ(merged.size(), 3u);
  EXPECT_EQ(merged[0], (std::pair<std::string, double>{"collect", 3.0}));
  EXPECT_EQ(merged[1], (std::pair<std::string, double>{"train", 7.0}));
  EXPECT_EQ(merged[2], (std::pair<std::string, double>{"eval", 2.0}));
  // A stage run again by another runner: the file's newer time wins over the one read at start.
  StudyProgress c(timings, lock, [](const StudyEvent&) {}, totals);
  c.load_timings();
  b.finished("collect", 9.0, false, 0.0);
  c.finished("export", 1.0, false, 0.0);
  EXPECT_EQ(c.timings()[0], (std::pair<std::string, double>{"collect", 9.0}));
}

TEST(RunOutputs, ReadBackWhatTheChildrenWrote) {
  TempDir dir;
  std::ofstream(dir / "metrics.jsonl") << "{\"epoch\":1,\"loss\":0.5,\"epoch_s\":10}\n"
                                          "{\"epoch\":2,\"loss\":0.25,\"epoch_s\":12.5}\n{\"epoch\":3,\"lo";  // torn line
  EXPECT_EQ(per_epoch(dir / "metrics.jsonl", "loss"), (std::vector<double>{0.5, 0.25}));
  EXPECT_DOUBLE_EQ(seconds_trained(dir / "metrics.jsonl"), 22.5);
  EXPECT_EQ(count_lines(dir / "metrics.jsonl"), 2);
  EXPECT_EQ(count_lines(dir / "none"), 0);
  std::ofstream(dir / "log") << "start\nepoch 1 [....]\repoch 1 [####] done\n\n";
  EXPECT_EQ(last_line(dir / "log"), "epoch 1 [####] done");
  // A retrain is the same run only when every epoch's loss agrees to 1e-6.
  EXPECT_EQ(loss_difference({0.5, 0.25}, {0.5, 0.25 * (1 + 5e-7)}), "");
  EXPECT_NE(loss_difference({0.5, 0.25}, {0.5, 0.25 * (1 + 2e-6)}).find("epoch 2"), std::string::npos);
  EXPECT_NE(loss_difference({0.5, 0.25}, {0.5}).find("1 epochs against the study's 2"), std::string::npos);
}

TEST(WorkerPool, RunsEveryItemAndStopsAtTheFirstFailureOrInterruption) {
  std::atomic<int> sum = 0;
  run_in_pool(3, 100, [&](size_t i) { sum += static_cast<int>(i); });
  EXPECT_EQ(sum, 4950);
  std::atomic<int> ran = 0;
  try {
    run_in_pool(1, 10, [&](size_t i) {
      ++ran;
      if (i == 3) throw std::invalid_argument("cell 3 failed");
    });
    FAIL() << "no failure reported";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "cell 3 failed");
  }
  EXPECT_EQ(ran, 4);  // one worker: nothing after the failure starts
  ran = 0;
  EXPECT_THROW(run_in_pool(1, 10, [&](size_t i) {
                 ++ran;
                 if (i == 2) throw Interrupted{};
               }),
               Interrupted);
  EXPECT_EQ(ran, 3);
}


// One binary per study: frozen at the start; a resume by another binary (or
// on a CPU with other features) is refused unless allowed, and the report
// then names the stages that binary made.
TEST(StudyBinary, IsFrozenOnceAndAnotherIsRefusedUnlessAllowed) {
  TempDir dir;
  const fs::path program = dir / "lookat-a", other = dir / "lookat-b", out = dir / "study", bin = out / "bin";
  std::ofstream(program) << "binary A";
  std::ofstream(other) << "binary B";
  const auto [copy, first] = freeze_binary(program, out, false, "study --out x");
  EXPECT_EQ(copy, bin / "lookat");
  EXPECT_EQ(identify(copy).hash, identify(program).hash);
  EXPECT_EQ(freeze_binary(program, out, false, "study --out x").second, first);  // the same: resumed as it is
  EXPECT_EQ(freeze_binary(copy, out, false, "study --out x").second, first);     // run from the frozen copy
  try {
    freeze_binary(other, out, false, "study --out x");
    FAIL() << "another binary was accepted";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("another lookat binary"), std::string::npos) << what;
    EXPECT_NE(what.find((bin / "lookat").string() + " study --out x"), std::string::npos) << what;
    EXPECT_NE(what.find("--allow-binary-change"), std::string::npos) << what;
  }
  EXPECT_EQ(identify(bin / "lookat").hash, first.hash);  // the refused binary replaced nothing
  const auto [copy2, second] = freeze_binary(other, out, true, "study --out x");
  EXPECT_NE(second.hash, first.hash);
  EXPECT_EQ(identify(copy2).hash, second.hash);
  ASSERT_EQ(frozen_binaries(out).size(), 2u);
  EXPECT_EQ(frozen_binaries(out).front(), first);
  BinaryIdentity elsewhere = first;
  elsewhere.cpu_features.push_back("amx_bf16");
  EXPECT_NE(difference(first, elsewhere).find("a CPU with other features"), std::string::npos);
  elsewhere = first;
  elsewhere.cpu_model = "another model";
  EXPECT_EQ(difference(first, elsewhere), "");  // the features decide, not the name

  // A fresh clone of a committed study has binary.json but no frozen copy:
  // the same binary freezes itself again, another is refused.
  fs::remove_all(bin);
  EXPECT_THROW(freeze_binary(program, out, false, "study --out x"), std::runtime_error);
  EXPECT_EQ(freeze_binary(other, out, false, "study --out x").second, second);
  EXPECT_TRUE(fs::exists(bin / "lookat"));

  // The report's paragraph: the stage made by the second binary is named.
  nlohmann::json one_thread = first.to_json(), two_threads = second.to_json();
  one_thread["threads"] = 1;
  two_threads["threads"] = 2;
  std::ofstream(out / "stages.json") << nlohmann::json{{"collect pick_place", one_thread},
                                                       {"train pick_place L_E", two_threads}}.dump();
  std::ofstream(out / "timings.json") << R"({"collect pick_place": 3, "train pick_place L_E": 9, "eval old": 1})";
  const std::string text = provenance_summary(out);
  EXPECT_NE(text.find("hash " + first.hash), std::string::npos) << text;
  EXPECT_NE(text.find("Precision: fp32."), std::string::npos) << text;
  EXPECT_NE(text.find("libtorch threads per cell: 1 and 2 (resumed with other workers)."), std::string::npos) << text;
  EXPECT_NE(text.find("1 stages were made otherwise"), std::string::npos) << text;
  EXPECT_NE(text.find("- train pick_place L_E: commit"), std::string::npos) << text;
  EXPECT_EQ(text.find("- collect pick_place"), std::string::npos) << text;
  EXPECT_NE(text.find("1 stages were made before binaries were recorded: eval old."), std::string::npos) << text;

  // A study from before binary.json says that no binary was recorded; one
  // that has run nothing says nothing.
  fs::remove(out / "binary.json");
  fs::remove(out / "stages.json");
  EXPECT_NE(provenance_summary(out).find("No binary was recorded: this study's 3 stages"), std::string::npos);
  fs::create_directories(out / "runs" / "pick_place_L_E" / "eval" / "epoch_4");
  std::ofstream(out / "runs" / "pick_place_L_E" / "run.json") << R"({"commit": "aaa"})";
  std::ofstream(out / "runs" / "pick_place_L_E" / "eval" / "epoch_4" / "summary.json") << R"({"commit": "bbb-dirty"})";
  EXPECT_NE(provenance_summary(out).find("Its runs and evaluations name 2 commits: aaa bbb-dirty."), std::string::npos)
      << provenance_summary(out);
  fs::remove_all(out / "runs");
  fs::remove(out / "timings.json");
  EXPECT_EQ(provenance_summary(out), "");
}

}  // namespace
}  // namespace lookat::study
