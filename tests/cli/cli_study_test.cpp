// Studies through the real binary, on the smoke study (a ctest fixture) and small configs of their own.
#include "cli/cli_invocation.h"

namespace lookat::cli {
namespace {

// The smoke study, run once by the ctest fixture CliStudy.SmokeStudyFixture;
// a test that changes it works on a copy of its own.
const std::string kSmoke = LOOKAT_SMOKE_STUDY;

std::string smoke_copy(const TempDir& dir, const std::string& name) {
  const std::string copy = dir / name;
  fs::copy(kSmoke, copy, fs::copy_options::recursive);
  return copy;
}

// The smoke study end to end: its report, its summary, the best cell's policy.
TEST(CliStudy, TheSmokeStudyReportsEveryCellAndShipsItsBestPolicy) {
  const std::string& out = kSmoke;
  const std::string report = slurp(out + "/REPORT.md");
  for (const char* part : {"Table I", "| pick_place (2) | L_E |", "| pick_place (2) | C |", "success_pick_place.png",
                           "freq/pick_place/heatmap.png", "Spearman", "## Wall time per stage", "tasks: [pick_place]"}) {
    EXPECT_NE(report.find(part), std::string::npos) << part;
  }
  EXPECT_EQ(report.find("Partial report"), std::string::npos);
  EXPECT_EQ(slurp(out + "/success_pick_place.png").substr(1, 3), "PNG");
  const json summary = json::parse(slurp(out + "/runs/pick_place_L_E/eval/epoch_2/summary.json"));
  EXPECT_EQ(summary.at("episodes"), 2);
  EXPECT_EQ(summary.at("first_seed"), 1000000);  // the test seeds
  const json validation = json::parse(slurp(out + "/runs/pick_place_L_E/eval/validation_epoch_2/summary.json"));
  EXPECT_EQ(validation.at("first_seed"), 2000000);
  EXPECT_NE(report.find("Validation: 2 seeds from 2000000 to 2000001"), std::string::npos) << report;
  // The study's own summary: one row per cell, the best cell's policy exported
  // (outside a git work tree its path is the study's), no viewpoint ablation
  // in privileged state (the camera shows the policy nothing).
  const json study = json::parse(slurp(out + "/summary.json"));
  EXPECT_EQ(study.at("config").at("demos").at("pick_place"), 2);
  EXPECT_EQ(study.at("seeds").at("validation").at("first"), 2000000);
  ASSERT_EQ(study.at("cells").size(), 2u);
  int exported = 0;
  for (const json& cell : study.at("cells")) {
    EXPECT_EQ(cell.at("obs"), "privileged");
    EXPECT_EQ(cell.at("episodes"), 2);
    EXPECT_TRUE(cell.at("viewpoint_ablation").empty());
    EXPECT_FALSE(cell.contains("rotation_frame"));  // the default frame, as studies before the setting
    if (cell.at("policy").is_null()) continue;
    ++exported;
    EXPECT_EQ(cell.at("policy"), "policies/pick_place_" + cell.at("space").get<std::string>());
    EXPECT_TRUE(fs::exists(out + "/" + cell.at("policy").get<std::string>() + "/policy.json"));
  }
  EXPECT_EQ(exported, 1);
  // Each stage's stamp records the threads its cell had (cores / workers).
  const json stamps = json::parse(slurp(out + "/stages.json"));
  EXPECT_EQ(stamps.at("pick_place L_E train").at("threads"),
            static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));  // smoke: workers 1
}

// A second invocation reuses every stage, with other workers too; another
// configuration over the same folder is refused, and nothing changes.
TEST(CliStudy, ARerunOfTheSmokeStudyRecomputesNothing) {
  TempDir dir;
  const std::string out = smoke_copy(dir, "study");
  const std::vector<std::string> kept = {out + "/data/pick_place.h5", out + "/runs/pick_place_C/checkpoints/epoch_2.pt",
                                         out + "/runs/pick_place_C/eval/epoch_2/summary.json", out + "/timings.json"};
  std::vector<fs::file_time_type> times;
  for (const auto& f : kept) times.push_back(fs::last_write_time(f));
  Invocation r = lookat("study --config smoke --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("(0 stages run, 9 reused)"), std::string::npos) << r.out;
  for (size_t i = 0; i < kept.size(); ++i) EXPECT_EQ(fs::last_write_time(kept[i]), times[i]) << kept[i];
  // study.yaml keeps the workers, so that a resume from it runs as many cells
  // at once; a resume with other workers is the same study.
  r = lookat("study --config " + out + "/study.yaml --out " + out + " --workers 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("(0 stages run, 9 reused)"), std::string::npos) << r.out;
  EXPECT_NE(slurp(out + "/study.yaml").find("\nworkers: 2\n"), std::string::npos) << slurp(out + "/study.yaml");
  r = lookat("study --config smoke --out " + out + " rollouts=3");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("holds a study with another configuration"), std::string::npos) << r.err;
  EXPECT_EQ(fs::last_write_time(kept[0]), times[0]);
}

// One cell by hand, on the threads asked for: a cell whose run is gone trains
// again with them. A whole study shares its cores out by workers.
TEST(CliStudy, OneCellByHandTrainsOnTheThreadsAskedFor) {
  TempDir dir;
  Invocation r = lookat("study --config smoke --out " + kSmoke + " --threads 1");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("--threads goes with --cell"), std::string::npos) << r.err;
  const std::string by_hand = smoke_copy(dir, "by_hand");
  fs::remove_all(by_hand + "/runs/pick_place_L_E");
  r = lookat("study --out " + by_hand + " --config smoke --cell 0 --threads 1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(slurp(by_hand + "/runs/pick_place_L_E/config.yaml").find("\nthreads: 1\n"), std::string::npos);
  EXPECT_TRUE(fs::exists(by_hand + "/runs/pick_place_L_E/eval/epoch_2/summary.json"));
  // Its progress and ETA are of the cell's work, not of the whole study's: it ends at 100 %.
  const size_t last_percent = r.err.rfind(" %");
  ASSERT_TRUE(last_percent != std::string::npos && last_percent >= 5) << r.err;
  EXPECT_EQ(r.err.substr(last_percent - 5, 7), "100.0 %") << r.err;
}

// A clone of the study holds what .gitignore lets into results/: no data,
// checkpoints or exported policy. Asked for its report there, it trains no
// cell again (their evaluations are done) and derives the best policy anew,
// collecting the data its retraining needs, and the same seed makes the very
// weights the study exported.
TEST(CliStudy, AClonesReportRetrainsTheBestPolicyToTheSameWeights) {
  TempDir dir;
  const json study = json::parse(slurp(kSmoke + "/summary.json"));
  std::string best;
  for (const json& cell : study.at("cells")) {
    if (!cell.at("policy").is_null()) best = cell.at("policy").get<std::string>();
  }
  ASSERT_FALSE(best.empty());
  const json exported_policy = json::parse(slurp(kSmoke + "/" + best + "/policy.json"));
  const std::string clone = smoke_copy(dir, "clone");
  for (const char* gone : {"data", "bin", "logs", "locks", "policies", "runs/pick_place_C/checkpoints",
                           "runs/pick_place_L_E/checkpoints"}) {
    fs::remove_all(clone + "/" + gone);
  }
  const fs::path eval_summary = clone + "/runs/pick_place_C/eval/epoch_2/summary.json";
  const auto evaluated_at = fs::last_write_time(eval_summary);
  Invocation r = lookat("study --config smoke --out " + clone + " --report");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(clone + "/runs/pick_place_C/checkpoints"));
  EXPECT_FALSE(fs::exists(clone + "/runs/pick_place_L_E/checkpoints"));
  EXPECT_EQ(fs::last_write_time(eval_summary), evaluated_at);
  EXPECT_NE(r.err.find("retrain done"), std::string::npos) << r.err;
  const json derived = json::parse(slurp(clone + "/" + best + "/policy.json"));
  EXPECT_EQ(derived.at("weights"), exported_policy.at("weights"));
  const json clone_summary = json::parse(slurp(clone + "/summary.json"));
  for (const json& cell : clone_summary.at("cells")) {
    EXPECT_TRUE(cell.at("policy_evaluation").is_null()) << cell;  // the very run the study evaluated
  }
  // A retraining that does not reproduce the recorded losses is another run:
  // it is evaluated on its own, with the study's rollouts, and ships with those
  // numbers beside the cell's.
  const std::string other = dir / "other";
  fs::copy(clone, other, fs::copy_options::recursive);
  fs::remove_all(other + "/policies");
  fs::remove_all(other + "/retrain");
  const std::string metrics = other + "/runs/" + fs::path(best).filename().string() + "/metrics.jsonl";
  std::string lines = slurp(metrics);
  const size_t loss = lines.find("\"loss\":");
  ASSERT_NE(loss, std::string::npos);
  lines.insert(loss + 7, "9");  // a recorded loss ten-odd times the real one
  std::ofstream(metrics) << lines;
  r = lookat("study --config smoke --out " + other);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: pick_place " + fs::path(best).filename().string().substr(11) +
                      " retrain does not reproduce the study's run (epoch 1 loss"),
            std::string::npos)
      << r.err;
  EXPECT_TRUE(fs::exists(other + "/" + best + "/policy.json"));
  const std::string cell_name = fs::path(best).filename().string();
  const json own = json::parse(slurp(other + "/retrain/" + cell_name + "/eval/epoch_2/summary.json"));
  EXPECT_EQ(own.at("episodes"), 2);
  int shipped = 0;
  const json other_summary = json::parse(slurp(other + "/summary.json"));
  for (const json& cell : other_summary.at("cells")) {
    if (cell.at("policy").is_null()) continue;
    ++shipped;
    const json& evaluation = cell.at("policy_evaluation");
    ASSERT_FALSE(evaluation.is_null()) << cell;
    EXPECT_EQ(evaluation.at("episodes"), 2);
    EXPECT_EQ(evaluation.at("success_rate"), own.at("success_rate"));
  }
  EXPECT_EQ(shipped, 1);
  EXPECT_NE(slurp(other + "/REPORT.md").find("evaluated on its own"), std::string::npos);
  r = lookat("study --config smoke --out " + other);  // done: nothing trained or evaluated again
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("(0 stages run,"), std::string::npos) << r.out;
  EXPECT_EQ(r.err.find("retrain eval"), std::string::npos) << r.err;
}

// A dataset of one's own (here teleoperated, by a script) stands in for the
// expert's demonstrations: not collected, checked, and named in the report.
TEST(CliStudy, ADatasetOfOnesOwnReplacesTheExpertDemonstrations) {
  TempDir dir;
  {
    std::ofstream script(dir / "drive.jsonl");
    script << "{\"t\": 0, \"axis\": \"y\", \"value\": 0.5}\n{\"t\": 0.4, \"axis\": \"z\", \"value\": -0.3}\n"
              "{\"t\": 0.8, \"action\": \"save\"}\n";
  }
  const std::string own = dir / "tele.h5";
  ASSERT_EQ(lookat("teleop --task pick_place --out " + own + " --headless --input-script " + (dir / "drive.jsonl")).exit_code, 0);
  const std::string out = dir / "study";
  Invocation r = lookat("study --config smoke --out " + out + " spaces=[L_E] 'datasets={pick_place: " + own + "}'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(out + "/data/pick_place.h5"));
  EXPECT_EQ(json::parse(slurp(out + "/runs/pick_place_L_E/run.json")).at("dataset"), own);
  EXPECT_TRUE(fs::exists(out + "/freq/pick_place/hfc.json"));
  EXPECT_NE(slurp(out + "/REPORT.md").find("demonstrations of one's own: pick_place from `" + own + "`"), std::string::npos);
  EXPECT_NE(slurp(out + "/study.yaml").find("datasets: {pick_place: " + own + "}"), std::string::npos);

  r = lookat("study --config smoke --out " + (dir / "b") + " 'datasets={pick_place: " + (dir / "none.h5") + "}'");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("none.h5 (the demonstrations of pick_place) does not exist"), std::string::npos) << r.err;
  r = lookat("study --config smoke --out " + (dir / "c") + " 'datasets={microwave: " + own + "}'");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("datasets: task 'microwave' is not in tasks"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "c"));
}

// In image mode each cell's chosen checkpoint is also evaluated with the
// viewpoint held and with the ablations asked for, and the exported best
// policy evaluates as its run did.
TEST(CliStudy, ImageStudyHoldsTheViewpointAblatesAndShipsAPolicy) {
  TempDir dir;
  const std::string out = dir / "study";
  Invocation r = lookat("study --config smoke --out " + out + " spaces=[L_E] overrides=[obs=image] eval_every=1 "
                        "ablations=[black_image,other_image,expert_viewpoint]");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json study = json::parse(slurp(out + "/summary.json"));
  ASSERT_EQ(study.at("cells").size(), 1u);
  const json& cell = study.at("cells")[0];
  EXPECT_EQ(cell.at("obs"), "image");
  // The checkpoint is the one of the highest validation success (ties to the
  // later); the held viewpoints and the export are of that one, on the test seeds.
  std::vector<double> curve;
  for (int epoch : {1, 2}) {
    const std::string v = out + "/runs/pick_place_L_E/eval/validation_epoch_" + std::to_string(epoch) + "/summary.json";
    curve.push_back(json::parse(slurp(v)).at("success_rate"));
  }
  const int chosen = cell.at("chosen_epoch");
  EXPECT_EQ(chosen, curve[1] >= curve[0] ? 2 : 1);
  const std::string test_eval = out + "/runs/pick_place_L_E/eval/epoch_" + std::to_string(chosen);
  EXPECT_EQ(json::parse(slurp(test_eval + "/summary.json")).at("first_seed"), 1000000);
  EXPECT_FALSE(fs::exists(out + "/runs/pick_place_L_E/eval/epoch_" + std::to_string(3 - chosen)));
  ASSERT_EQ(cell.at("viewpoint_ablation").size(), 2u);
  EXPECT_EQ(cell.at("viewpoint_ablation")[0].at("hold_after_s"), 0.0);
  const double t = cell.at("viewpoint_ablation")[1].at("hold_after_s");
  EXPECT_GT(t, 0.0);  // when the expert's camera first rests: it leaves its parked pose first
  std::ostringstream held;
  held << test_eval << "-hold-after-" << t << "s/summary.json";
  EXPECT_EQ(json::parse(slurp(held.str())).at("viewpoint").get<std::string>().rfind("hold-after:", 0), 0u);
  EXPECT_NE(slurp(out + "/REPORT.md").find("Viewpoint held"), std::string::npos);
  // The other ablations, on the same test seeds; another rollout's images are
  // the cell's own test rollouts, which its test evaluation saved.
  for (const char* name : {"black_image", "other_image", "expert_viewpoint"}) {
    EXPECT_EQ(cell.at("ablations").at(name).at("paired_seeds"), 2) << name;
  }
  EXPECT_TRUE(fs::exists(test_eval + "/rollouts.h5"));
  const json other = json::parse(slurp(test_eval + "-other-image/summary.json"));
  EXPECT_EQ(other.at("image"), "other-rollout");
  EXPECT_EQ(other.at("donor"), test_eval);
  EXPECT_EQ(json::parse(slurp(test_eval + "-black-image/summary.json")).at("image"), "black");
  EXPECT_EQ(json::parse(slurp(test_eval + "-expert-viewpoint/summary.json")).at("viewpoint"), "expert");
  EXPECT_NE(slurp(out + "/REPORT.md").find("## Ablations: what the camera does for the policy"), std::string::npos);
  r = lookat("eval " + out + "/policies/pick_place_L_E --episodes 2 --image other-rollout --out " + (dir / "y"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("name the evaluation that saved them with --donor DIR"), std::string::npos) << r.err;
  r = lookat("eval " + out + "/policies/pick_place_L_E --episodes 2 --image other-rollout --donor " + (dir / "none") +
             " --out " + (dir / "y"));
  EXPECT_NE(r.err.find("does not exist: the donor rollouts come from an evaluation run with --save-rollouts"),
            std::string::npos) << r.err;
  ASSERT_EQ(cell.at("policy"), "policies/pick_place_L_E");
  // The shipped policy, evaluated elsewhere, repeats the study's rollouts.
  const std::string elsewhere = dir / "eval_of_export";
  r = lookat("eval " + out + "/policies/pick_place_L_E --episodes 2 --out " + elsewhere);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(slurp(elsewhere + "/rollouts.csv"), slurp(test_eval + "/rollouts.csv"));
  EXPECT_FALSE(fs::exists(out + "/policies/pick_place_L_E/eval"));
  r = lookat("eval " + out + "/policies/pick_place_L_E --episodes 2 --out " + elsewhere);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("already exists; pass --force"), std::string::npos) << r.err;
  r = lookat("eval " + out + "/policies/pick_place_L_E --episodes 2 --seed 0 --out " + (dir / "x"));
  EXPECT_NE(r.err.find("was used to collect the training data"), std::string::npos) << r.err;
  // lookat demo also evaluates the shipped policies, and a rerun reads them back.
  const std::string demo = dir / "demo";
  r = lookat("demo --shipped-only --shipped-rollouts 2 --policies " + out + "/policies --out " + demo);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Named by study and cell: results/<study>/policies/<cell> -> shipped/<study>_<cell>.
  const std::string shipped = fs::path(out).filename().string() + "_pick_place_L_E";
  EXPECT_NE(r.out.find(shipped), std::string::npos) << r.out;
  EXPECT_EQ(slurp(demo + "/shipped/" + shipped + "/rollouts.csv"), slurp(elsewhere + "/rollouts.csv"));
  EXPECT_TRUE(fs::exists(demo + "/shipped/" + shipped + "/videos"));
  const std::string first = r.out;
  // Several folders, as the default lists every study's: one not there is passed over.
  r = lookat("demo --shipped-only --shipped-rollouts 2 --policies " + (dir / "nowhere") + "," + out +
             "/policies --out " + demo);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, first);
  r = lookat("demo --shipped-only --policies " + (dir / "nowhere") + " --out " + demo);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("No shipped image policies in"), std::string::npos) << r.out;
}

// Seeded spaces get further training runs, each with the next policy seed and
// its own chosen checkpoint; "best" gives them to the task's best cell once
// that is known. The report gives their spread, and a rerun reuses them all.
TEST(CliStudy, SeededCellsAreTrainedWithFurtherSeeds) {
  TempDir dir;
  const std::string out = dir / "study";
  Invocation r = lookat("study --config smoke --out " + out + " training_seeds=2 seeded_spaces=[C,best]");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(slurp(out + "/runs/pick_place_C_seed1/config.yaml").find("\nseed: 1\n"), std::string::npos);
  EXPECT_NE(slurp(out + "/runs/pick_place_C/config.yaml").find("\nseed: 0\n"), std::string::npos);
  const json study = json::parse(slurp(out + "/summary.json"));
  ASSERT_EQ(study.at("cells").size(), 2u);  // one row a cell, its runs inside
  for (const json& cell : study.at("cells")) {
    const bool best = !cell.at("policy").is_null();
    if (cell.at("space") != "C" && !best) {
      EXPECT_EQ(cell.at("training_runs").size(), 1u) << cell;
      continue;
    }
    ASSERT_EQ(cell.at("training_runs").size(), 2u) << cell;
    EXPECT_EQ(cell.at("over_training_seeds").at("runs"), 2);
    EXPECT_EQ(cell.at("over_training_seeds").at("pooled_episodes"), 4);
    EXPECT_TRUE(fs::exists(out + "/runs/pick_place_" + cell.at("space").get<std::string>() + "_seed1/eval/epoch_2/summary.json"));
  }
  EXPECT_NE(slurp(out + "/REPORT.md").find("Over training seeds"), std::string::npos);
  r = lookat("study --config smoke --out " + out + " training_seeds=2 seeded_spaces=[C,best]");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("(0 stages run,"), std::string::npos) << r.out;
}

// Explicit cells: an active camera beside a fixed-camera baseline, each with
// its own demonstrations; a space that does not suit its camera is refused.
TEST(CliStudy, CellsCompareAnActiveCameraWithAFixedOne) {
  TempDir dir;
  const std::string out = dir / "study";
  const std::string cells = "'cells=[{task: pick_place, space: L_E}, {task: pick_place, space: M_E, camera: static:top}]'";
  Invocation r = lookat("study --config smoke --out " + out + " " + cells + " overrides=[obs=image]");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json study = json::parse(slurp(out + "/summary.json"));
  ASSERT_EQ(study.at("cells").size(), 2u);
  EXPECT_EQ(study.at("cells")[0].at("camera"), "ego");
  EXPECT_EQ(study.at("cells")[1].at("space"), "M_E");
  EXPECT_EQ(study.at("cells")[1].at("camera"), "static:top");
  EXPECT_EQ(study.at("cells")[0].at("viewpoint_ablation").size(), 2u);  // the moving camera is held
  EXPECT_EQ(study.at("cells")[1].at("viewpoint_ablation").size(), 0u);  // a fixed one has nothing to hold
  EXPECT_TRUE(study.at("cells")[1].at("visible_fraction").is_number());
  const json run = json::parse(slurp(out + "/runs/pick_place_M_E_top/run.json"));
  EXPECT_EQ(run.at("camera"), "static:top");
  EXPECT_TRUE(fs::exists(out + "/data/pick_place_top.h5"));
  const json eval = json::parse(slurp(out + "/runs/pick_place_M_E_top/eval/epoch_2/summary.json"));
  EXPECT_EQ(eval.at("camera"), "static:top");
  const std::string report = slurp(out + "/REPORT.md");
  EXPECT_NE(report.find("| Camera |"), std::string::npos);
  EXPECT_NE(report.find("## Moving camera against fixed cameras"), std::string::npos) << report;
  EXPECT_NE(report.find("| static:top | M_E |"), std::string::npos) << report;
  r = lookat("study --config smoke --out " + (dir / "bad") +
             " 'cells=[{task: pick_place, space: L_E, camera: static:top}]' overrides=[obs=image]");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("cell {pick_place, L_E, static:top}: space L_E moves the viewpoint arm"), std::string::npos)
      << r.err;
}

// A resumed study counts the epochs its interrupted training had finished as
// reused work, so that the ETA's rate is this invocation's own.
TEST(CliStudy, ResumedTrainingCountsItsFinishedEpochsAsReused) {
  TempDir dir;
  study::StudyOptions o;
  o.model = &robot::default_model();
  o.out = dir / "study";
  o.program = LOOKAT_BIN;
  o.config = study::load_study_config("smoke");
  for (const char* s : {"spaces=[L_E]", "epochs=10", "eval_every=10"}) study::apply_study_override(o.config, s);
  const fs::path metrics = o.out / "runs/pick_place_L_E/metrics.jsonl";
  const auto epochs_done = [&] {
    std::ifstream in(metrics);
    return std::count(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>(), '\n');
  };
  std::vector<study::StudyEvent> events;
  const auto record = [&](const study::StudyEvent& e) { events.push_back(e); };
  ASSERT_TRUE(study::run_study(o, record, [&] { return epochs_done() >= 2; }).interrupted);
  ASSERT_LT(epochs_done(), 10);
  for (const auto& e : events) EXPECT_EQ(e.work_reused, 0) << e.stage;  // a fresh study reuses nothing

  events.clear();
  ASSERT_FALSE(study::run_study(o, record, [] { return false; }).interrupted);
  const auto train = std::find_if(events.begin(), events.end(),
                                  [](const auto& e) { return e.stage == "pick_place L_E train"; });
  ASSERT_NE(train, events.end());
  ASSERT_NE(train, events.begin());
  // collect and freq were reused before; the training's finished epochs join them
  EXPECT_GT(train->work_reused, std::prev(train)->work_reused);
  EXPECT_GE(train->work_done, train->work_reused);
  EXPECT_EQ(events.back().work_done, events.back().work_total);
}

TEST(CliStudy, BadConfigsAreNamed) {
  TempDir dir;
  std::ofstream(dir / "syntax.yaml") << "tasks: [pick_place\n";
  std::ofstream(dir / "key.yaml") << "colour: red\n";
  std::ofstream(dir / "type.yaml") << "demos: many\n";
  std::ofstream(dir / "range.yaml") << "rollouts: 0\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"study --config huge", "unknown study config 'huge'"},
      {"study --config " + (dir / "syntax.yaml"), "YAML syntax error"},
      {"study --config " + (dir / "key.yaml"), "unknown key 'colour'"},
      {"study --config " + (dir / "type.yaml"), "demos must be an integer"},
      {"study --config " + (dir / "range.yaml"), "rollouts must be at least 1"},
      {"study --config smoke spaces=[L_E,Q]", "unknown space 'Q'"},
      {"study --config smoke overrides=[horizon=7]", "horizon must be a multiple of 2"},
      {"study --config smoke tasks=[fold]", "unknown task 'fold'"},
      {"study --config smoke --workers -1", "--workers must be at least 1"},
      {"study --config smoke --slurm --dry-run training_seeds=2 seeded_spaces=[best]", "'best' is known only once"},
  };
  for (const auto& [args, message] : cases) {
    const Invocation r = lookat(args + " --out " + (dir / "s"));
    EXPECT_NE(r.exit_code, 0) << args;
    EXPECT_NE(r.err.find(message), std::string::npos) << args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
  }
  EXPECT_FALSE(fs::exists(dir / "s"));
}

}  // namespace
}  // namespace lookat::cli
