// Data-parallel training: N ranks train the model one process trains, and the
// ranks' environment is read with named errors. Drives the real binary
// (LOOKAT_BIN), as the ranks are processes.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <map>
#include <sstream>

#include "policy/diffusion.h"
#include "policy/policy.h"
#include "policy/ranks.h"
#include "policy/run_files.h"
#include "support/motion_dataset.h"
#include "support/temp_dir.h"

namespace lookat::policy {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

struct Outcome {
  int exit_code;
  std::string err;
};

Outcome lookat_train(const TempDir& dir, const std::string& args, const std::string& environment = "") {
  const fs::path err = dir / "stderr.txt";
  const std::string command =
      environment + " " + std::string(LOOKAT_BIN) + " train --preset tiny --space L_E " + args + " 2>" + err.string();
  const int status = std::system(command.c_str());
  std::ifstream f(err);
  std::stringstream text;
  text << f.rdbuf();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, text.str()};
}

std::vector<double> losses(const fs::path& run) {
  std::vector<double> out;
  std::ifstream metrics(run / "metrics.jsonl");
  for (std::string line; std::getline(metrics, line);) out.push_back(nlohmann::json::parse(line).at("loss"));
  return out;
}

// The largest difference between two runs' weights, model and average.
double weight_difference(const fs::path& a, const fs::path& b) {
  const PolicyConfig config = load_config("tiny");
  const Shapes shapes{13, 10, 0, 0};  // L_E (10) + object state (3)
  DiffusionPolicy model_a(config, shapes), ema_a(config, shapes), model_b(config, shapes), ema_b(config, shapes);
  const Checkpoint at_a = load_checkpoint(a / "checkpoints/latest.pt", model_a, &ema_a, nullptr);
  const Checkpoint at_b = load_checkpoint(b / "checkpoints/latest.pt", model_b, &ema_b, nullptr);
  EXPECT_EQ(at_a.step, at_b.step);
  double worst = 0;
  const auto pa = model_a->parameters(), pb = model_b->parameters(), ea = ema_a->parameters(), eb = ema_b->parameters();
  for (size_t i = 0; i < pa.size(); ++i) {
    worst = std::max({worst, (pa[i] - pb[i]).abs().max().item<double>(), (ea[i] - eb[i]).abs().max().item<double>()});
  }
  return worst;
}

// batch_size 7 splits 3 + 4 over two ranks: the shares' weights must make the
// global batch's mean, not the mean of the ranks' means.
TEST(DataParallel, TwoRanksTrainTheModelOneProcessTrainsAndResumeOnAnyCount) {
  TempDir dir;
  const fs::path data = testing::write_motion_dataset(dir.path());
  const std::string common = "--data " + data.string() + " batch_size=7 threads=1";
  ASSERT_EQ(lookat_train(dir, common + " --epochs 3 --out " + (dir / "one").string()).exit_code, 0);
  const Outcome two = lookat_train(dir, common + " --epochs 3 --nproc 2 --out " + (dir / "two").string());
  ASSERT_EQ(two.exit_code, 0) << two.err;
  EXPECT_NE(two.err.find("(2 ranks)"), std::string::npos) << two.err;

  const std::vector<double> l1 = losses(dir / "one"), l2 = losses(dir / "two");
  ASSERT_EQ(l1.size(), 3u);
  ASSERT_EQ(l2.size(), 3u);  // rank 0 alone writes the metrics
  for (size_t e = 0; e < l1.size(); ++e) EXPECT_NEAR(l2[e], l1[e], 1e-5 * l1[e]) << "epoch " << e + 1;
  EXPECT_NE(l1.front(), l1.back());  // the comparison is of a curve that moves
  // float32 sums in another order: close, not bit-equal.
  EXPECT_LT(weight_difference(dir / "one", dir / "two"), 1e-4);

  // Two ranks killed mid-epoch 3 (every rank at its own 3rd step of it), the
  // run resumed in one process: the same run.
  std::ifstream first_epoch(dir / "one" / "metrics.jsonl");
  std::string line;
  std::getline(first_epoch, line);
  const long steps_per_epoch = nlohmann::json::parse(line).at("step");
  const Outcome killed = lookat_train(dir, common + " --epochs 3 --nproc 2 --out " + (dir / "mixed").string(),
                                      "LOOKAT_TEST_KILL_AT=train-step:" + std::to_string(2 * steps_per_epoch + 3));
  ASSERT_NE(killed.exit_code, 0);
  ASSERT_EQ(losses(dir / "mixed").size(), 2u);
  ASSERT_EQ(lookat_train(dir, common + " --epochs 3 --resume --out " + (dir / "mixed").string()).exit_code, 0);
  EXPECT_EQ(losses(dir / "mixed").size(), 3u);
  EXPECT_LT(weight_difference(dir / "one", dir / "mixed"), 1e-4);
}

TEST(DataParallel, FailuresEndEveryRankWithTheReason) {
  TempDir dir;
  const fs::path data = testing::write_motion_dataset(dir.path());
  // Rank 0 cannot prepare the run (it exists): both ranks stop, none waits.
  ASSERT_EQ(lookat_train(dir, "--data " + data.string() + " --epochs 1 --out " + (dir / "run").string()).exit_code, 0);
  const Outcome again = lookat_train(dir, "--data " + data.string() + " --epochs 1 --nproc 2 --out " + (dir / "run").string());
  EXPECT_NE(again.exit_code, 0);
  EXPECT_NE(again.err.find("already holds a run"), std::string::npos) << again.err;
  EXPECT_NE(again.err.find("rank 0 could not prepare"), std::string::npos) << again.err;
  EXPECT_EQ(losses(dir / "run").size(), 1u);  // nothing of the run lost

  const Outcome small = lookat_train(dir, "--data " + data.string() + " --nproc 3 --out " + (dir / "small").string() +
                                          " batch_size=2");
  EXPECT_NE(small.exit_code, 0);
  EXPECT_NE(small.err.find("batch_size 2 is smaller than the 3 ranks"), std::string::npos) << small.err;
}

TEST(Ranks, TheLaunchersEnvironmentIsReadWithNamedErrors) {
  const auto from = [](std::map<std::string, std::string> env) {
    return ranks_from_environment([env](const char* name) -> const char* {
      const auto it = env.find(name);
      return it == env.end() ? nullptr : it->second.c_str();
    });
  };
  EXPECT_FALSE(from({}).distributed());
  EXPECT_FALSE(from({{"SLURM_NTASKS", "1"}, {"SLURM_PROCID", "0"}}).distributed());

  const Ranks torchrun = from({{"WORLD_SIZE", "4"}, {"RANK", "3"}, {"LOCAL_RANK", "1"}, {"MASTER_ADDR", "node7"},
                               {"MASTER_PORT", "29600"}, {"SLURM_NTASKS", "8"}, {"SLURM_PROCID", "5"}});
  EXPECT_EQ(torchrun.world_size, 4);  // torchrun's names win inside a Slurm job
  EXPECT_EQ(torchrun.rank, 3);
  EXPECT_EQ(torchrun.local_rank, 1);
  EXPECT_EQ(torchrun.master_addr, "node7");
  EXPECT_EQ(torchrun.master_port, 29600);

  const Ranks slurm = from({{"SLURM_NTASKS", "2"}, {"SLURM_PROCID", "1"}, {"SLURM_LOCALID", "0"},
                            {"MASTER_ADDR", "node1"}, {"MASTER_PORT", "12345"}});
  EXPECT_EQ(slurm.world_size, 2);
  EXPECT_EQ(slurm.rank, 1);
  EXPECT_EQ(slurm.local_rank, 0);

  const auto error_of = [&](std::map<std::string, std::string> env) {
    try {
      from(std::move(env));
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(error_of({{"WORLD_SIZE", "2"}, {"RANK", "2"}, {"MASTER_ADDR", "a"}, {"MASTER_PORT", "1"}}).find("RANK=2 must be an integer in [0, 1]"),
            std::string::npos);
  EXPECT_NE(error_of({{"WORLD_SIZE", "two"}}).find("WORLD_SIZE=two"), std::string::npos);
  EXPECT_NE(error_of({{"WORLD_SIZE", "2"}}).find("RANK is not"), std::string::npos);
  EXPECT_NE(error_of({{"SLURM_NTASKS", "2"}, {"SLURM_PROCID", "0"}}).find("needs MASTER_ADDR and MASTER_PORT"),
            std::string::npos);
  EXPECT_NE(error_of({{"WORLD_SIZE", "2"}, {"RANK", "0"}, {"MASTER_ADDR", "a"}, {"MASTER_PORT", "70000"}})
                .find("MASTER_PORT=70000"),
            std::string::npos);
}

}  // namespace
}  // namespace lookat::policy
