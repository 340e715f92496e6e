// Killed, interrupted and starved runs through the real binary: what is kept, and resumes that equal uninterrupted runs.
#include "cli/cli_invocation.h"

namespace lookat::cli {
namespace {

TEST(CliKill, CollectTrainAndEvalKilledAndResumedEqualUninterruptedRuns) {
  TempDir dir;
  // collect: the parts written before the kill are kept, the dataset is the same bytes.
  const std::string collect = "collect --task pick_place --episodes 6 --seed 5 --image 16x16 --out ";
  ASSERT_EQ(lookat(collect + (dir / "straight.h5")).exit_code, 0);
  const std::string killed = dir / "killed.h5";
  ASSERT_EQ(kill_at("collect-episode", 3, collect + killed + " --workers 1"), kKilled);
  ASSERT_FALSE(fs::exists(killed));
  Invocation r = lookat(collect + killed + " --resume");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(slurp(dir / "straight.h5"), slurp(killed));

  // train: the resumed run has every epoch's loss of the uninterrupted one, bit for bit.
  const std::string train = "train --data " + killed + " --space L_E --preset tiny --epochs 12 obs=state --out ";
  const std::string run = dir / "run_killed";
  // Killed in the middle of an epoch (an epoch here is 40 steps): that epoch is trained again.
  ASSERT_EQ(kill_at("train-step", 150, train + run + " steps_per_epoch=40"), kKilled);
  ASSERT_EQ(losses(run + "/metrics.jsonl").substr(0, 2), "1:");
  r = lookat(train + run + " steps_per_epoch=40 --resume");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Its progress counts gradient steps: it starts after epoch 3's checkpoint,
  // with no rate yet, and ends at the run's last step.
  EXPECT_NE(r.err.find("] 121/480  ?/s  ETA ?  epoch 4/12"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("480/480"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("took"), std::string::npos) << r.err;
  ASSERT_EQ(lookat(train + (dir / "run_straight") + " steps_per_epoch=40").exit_code, 0);
  // (The weights themselves are compared in test_policy: libtorch's archives
  // name modules by a per-process counter, so equal weights are not equal bytes.)
  EXPECT_EQ(losses(run + "/metrics.jsonl"), losses(dir / "run_straight/metrics.jsonl"));

  // eval (one environment at a time, so batching is the same): same rollouts, same summary.
  const std::string eval = " --episodes 6 --workers 1";
  ASSERT_EQ(lookat("eval " + (dir / "run_straight") + eval).exit_code, 0);
  ASSERT_EQ(kill_at("eval-rollout", 3, "eval " + run + eval), kKilled);
  ASSERT_FALSE(fs::exists(run + "/eval/latest/summary.json"));
  r = lookat("eval " + run + eval + " --resume");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(sorted_rows(run + "/eval/latest/rollouts.csv"), sorted_rows(dir / "run_straight/eval/latest/rollouts.csv"));
  EXPECT_EQ(without_wall_time(run + "/eval/latest/summary.json"),
            without_wall_time(dir / "run_straight/eval/latest/summary.json"));
}

TEST(CliKill, StudyKilledAndRerunEqualsAnUninterruptedStudy) {
  TempDir dir;
  ASSERT_EQ(lookat("study --config smoke --out " + (dir / "straight")).exit_code, 0);
  const std::string out = dir / "killed";
  // Killed once the first cell has trained (stages: collect, freq, L_E train, ...).
  ASSERT_EQ(kill_at("study-stage", 3, "study --config smoke --out " + out), kKilled);
  ASSERT_TRUE(fs::exists(out + "/runs/pick_place_L_E/checkpoints/epoch_2.pt"));
  ASSERT_FALSE(fs::exists(out + "/runs/pick_place_L_E/eval/epoch_2/summary.json"));
  const Invocation r = lookat("study --config smoke --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* summary : {"/runs/pick_place_L_E/eval/epoch_2/summary.json", "/runs/pick_place_C/eval/epoch_2/summary.json"}) {
    EXPECT_EQ(without_wall_time(out + summary), without_wall_time(dir / "straight" + summary)) << summary;
  }
  EXPECT_EQ(slurp(out + "/data/pick_place.h5"), slurp(dir / "straight/data/pick_place.h5"));
  EXPECT_EQ(slurp(out + "/freq/pick_place/spectrum.csv"), slurp(dir / "straight/freq/pick_place/spectrum.csv"));
}

// A full disk, simulated with a file-size limit (writes fail with EFBIG once
// a file passes it): each command says so in one line and loses nothing.
Invocation lookat_on_full_disk(const std::string& args, int limit_kb) {
  return run_shell("bash -c \"trap '' XFSZ; ulimit -f " + std::to_string(limit_kb) + "; " + LOOKAT_BIN + " " + args +
                   "\"");
}

std::string last_line_of(const std::string& text) {
  std::istringstream in(text);
  std::string line, last;
  while (std::getline(in, line)) {
    const size_t cr = line.find_last_of('\r');  // after a progress bar's redraws
    if (cr != std::string::npos) line = line.substr(cr + 1);
    if (!line.empty()) last = line;
  }
  return last;
}

// Ctrl-C (SIGINT) once `ready` holds: exit 130 and a last line saying what was kept.
Invocation interrupt_when(const std::string& args, const std::string& ready) {
  const std::string log = fs::temp_directory_path() / ("lookat_int_" + std::to_string(::getpid()) + ".log");
  Invocation r = run_shell("sh -c '" + std::string(LOOKAT_BIN) + " " + args + " >/dev/null 2>" + log +
                           " & pid=$!; for i in $(seq 600); do " + ready + " && break; sleep 0.05; done; kill -INT $pid; "
                           "wait $pid; code=$?; cat " + log + " >&2; exit $code'");
  fs::remove(log);
  return r;
}

TEST(CliInterrupt, CtrlCStopsTrainEvalAndStudyCleanlyAndSaysWhatWasKept) {
  TempDir dir;
  const std::string set = dir / "set.h5";
  ASSERT_EQ(lookat("collect --task pick_place --episodes 2 --image 16x16 --out " + set).exit_code, 0);
  const std::string run = dir / "run";
  Invocation r = interrupt_when("train --data " + set + " --space L_E --preset tiny --epochs 400 obs=state --out " + run,
                                "test -s " + run + "/metrics.jsonl");
  EXPECT_EQ(r.exit_code, 130) << r.err;
  EXPECT_NE(last_line_of(r.err).find("rerun with --resume --out " + run), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(run + "/checkpoints/latest.pt"));

  r = interrupt_when("eval " + run + " --checkpoint latest --episodes 40 --workers 1",
                     "test -s " + run + "/eval/latest/rollouts.csv");
  EXPECT_EQ(r.exit_code, 130) << r.err;
  EXPECT_NE(last_line_of(r.err).find("finished rollouts are kept"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(run + "/eval/latest/summary.json"));

  const std::string study = dir / "study";
  r = interrupt_when("study --config smoke --out " + study, "test -d " + study + "/runs/pick_place_L_E");
  EXPECT_EQ(r.exit_code, 130) << r.err;
  EXPECT_NE(last_line_of(r.err).find("run the same command again to continue"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(study + "/data/pick_place.h5"));
  // 2 a cell: its validation curve, then its chosen checkpoint on the test seeds.
  EXPECT_NE(slurp(study + "/REPORT.md").find("**Partial report: 0 of 4 evaluations done;"), std::string::npos);
}

TEST(CliBadOutput, FullDiskAndUnwritablePlacesAreNamedAndLoseNothing) {
  TempDir dir;
  const std::string set = dir / "set.h5";
  ASSERT_EQ(lookat("collect --task pick_place --episodes 2 --image 16x16 --out " + set).exit_code, 0);
  const std::string before = slurp(set);
  Invocation r = lookat_on_full_disk("collect --task pick_place --episodes 2 --seed 9 --image 16x16 --force --out " + set, 20);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(last_line_of(r.err).rfind("lookat: error: cannot write ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("File too large"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("HDF5-DIAG"), std::string::npos) << "HDF5's own error stack leaked";
  EXPECT_EQ(slurp(set), before);  // the good file is still there

  const std::string train = "train --data " + set + " --space L_E --preset tiny --epochs 2 obs=state --out ";
  r = lookat_on_full_disk(train + (dir / "run"), 100);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(last_line_of(r.err).find("cannot write " + (dir / "run/checkpoints/latest.pt")), std::string::npos) << r.err;
  for (const auto& f : fs::directory_iterator(dir / "run/checkpoints")) ADD_FAILURE() << "left behind: " << f.path();

  ASSERT_EQ(lookat(train + (dir / "run2")).exit_code, 0);
  r = lookat_on_full_disk("eval " + (dir / "run2") + " --episodes 2 --workers 1 --video 1", 1);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(last_line_of(r.err).find("File too large"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "run2/eval/latest/summary.json"));
  EXPECT_TRUE(fs::is_empty(dir / "run2/eval/latest/videos"));

  r = lookat_on_full_disk("freq " + set + " --out " + (dir / "freq"), 1);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(last_line_of(r.err).find("File too large"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "freq/hfc.json"));

  // A folder that is a file: named, exit 1, nothing created.
  std::ofstream(dir / "plain") << "a file";
  for (const std::string& args : {"collect --task pick_place --episodes 1 --out " + (dir / "plain/x.h5"),
                                  "freq " + set + " --out " + (dir / "plain/freq"),
                                  "study --config smoke --out " + (dir / "plain/study"),
                                  train + (dir / "plain/run")}) {
    r = lookat(args);
    EXPECT_EQ(r.exit_code, 1) << args << "\n" << r.err;
    EXPECT_EQ(last_line_of(r.err).rfind("lookat: error: ", 0), 0u) << args << "\n" << r.err;
  }
  EXPECT_EQ(slurp(dir / "plain"), "a file");
}

}  // namespace
}  // namespace lookat::cli
