// Drives the real lookat binary (its path is compiled in as LOOKAT_BIN).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

#include <stb/stb_image.h>

#include <map>
#include <set>

#include "analysis/statistics.h"
#include "cli/json_lines.h"
#include "data/dataset.h"
#include "study/study.h"
#include "robot/kinematics.h"
#include "geometry/rotation.h"

namespace lookat::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Invocation {
  int exit_code;
  std::string out;
  std::string err;
};

// No command of a test runs longer than this (seconds; below ctest's limit of
// the CLI tests), whatever it waits for: it is killed and its test fails.
constexpr int kCommandLimitS = 600;
constexpr int kTimedOut = 124;  // timeout(1)'s exit status

// Runs a shell command line with input on stdin, capturing stdout and stderr,
// for at most kCommandLimitS seconds.
Invocation run_shell(const std::string& command_line, const std::string& input = "") {
  const fs::path dir = fs::temp_directory_path() / ("lookat_cli_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path script = dir / "command.sh", in = dir / "in", out = dir / "out", err = dir / "err";
  std::ofstream(script) << command_line << "\n";
  std::ofstream(in) << input;
  const std::string command = "timeout -k 10 " + std::to_string(kCommandLimitS) + " /bin/sh " + script.string() +
                              " <" + in.string() + " >" + out.string() + " 2>" + err.string();
  const int status = std::system(command.c_str());
  const auto slurp = [](const fs::path& p) {
    std::ifstream f(p);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
  };
  Invocation r{WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
  fs::remove_all(dir);
  EXPECT_NE(r.exit_code, kTimedOut) << "ran past " << kCommandLimitS << " s and was killed: " << command_line;
  return r;
}

// Runs `lookat args`.
Invocation lookat(const std::string& args, const std::string& input = "") {
  return run_shell(std::string(LOOKAT_BIN) + " " + args, input);
}

std::string q_json(const robot::Config& q) {
  return json(std::vector<double>(q.data(), q.data() + q.size())).dump();
}

TEST(Cli, EverySubcommandHasHelp) {
  for (const char* sub : {"spaces", "fk", "ik", "bench", "bench ik", "bench sim", "bench policy", "mjcf", "collect",
                          "inspect", "video", "train", "eval", "compare", "export", "freq", "visibility", "teleop", "study", "demo"}) {
    const Invocation r = lookat(std::string(sub) + " --help");
    EXPECT_EQ(r.exit_code, 0) << sub;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << sub;
  }
  const Invocation top = lookat("--help");
  EXPECT_EQ(top.exit_code, 0);
  for (const char* sub : {"spaces", "fk", "ik", "bench", "mjcf", "collect", "inspect", "video", "train", "eval"}) {
    EXPECT_NE(top.out.find(sub), std::string::npos) << sub;
  }
}

// Two evaluations' tables: compare pairs them by seed, counts the pairs and
// gives the study's paired difference (the library's), and names bad input.
TEST(Cli, CompareGivesThePairedDifferenceOverSharedSeeds) {
  const fs::path dir = fs::temp_directory_path() / ("lookat_compare_" + std::to_string(::getpid()));
  fs::create_directories(dir / "a");
  fs::create_directories(dir / "b");
  const std::string header = "seed,success,steps,ik_failures,target_in_view\n";
  // Seeds 10-29 in A, 15-34 in B: 15 shared. A succeeds on even seeds, B on multiples of 4.
  std::ofstream a(dir / "a" / "rollouts.csv"), b(dir / "b" / "rollouts.csv");
  a << header;
  b << header;
  std::map<std::uint64_t, bool> shared_a, shared_b;
  for (int seed = 10; seed < 30; ++seed) a << seed << "," << (seed % 2 == 0) << ",100,0,\n";
  for (int seed = 15; seed < 35; ++seed) b << seed << "," << (seed % 4 == 0) << ",100,0,\n";
  for (int seed = 15; seed < 30; ++seed) {
    shared_a[seed] = seed % 2 == 0;
    shared_b[seed] = seed % 4 == 0;
  }
  a.close();
  b.close();
  const Invocation r = lookat("compare " + (dir / "a").string() + " " + (dir / "b" / "rollouts.csv").string() + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["shared_seeds"], 15);
  EXPECT_EQ(j["a"]["rollouts"], 20);
  // Shared seeds 15-29: A's 7 even ones; B's 16, 20, 24, 28, all even too.
  EXPECT_EQ(j["pairs"]["both"], 4);
  EXPECT_EQ(j["pairs"]["only_a"], 3);
  EXPECT_EQ(j["pairs"]["only_b"], 0);
  EXPECT_EQ(j["pairs"]["neither"], 8);
  const analysis::Difference d = analysis::paired_difference(shared_a, shared_b);
  EXPECT_NEAR(j["a_minus_b"]["estimate"].get<double>(), 3.0 / 15, 1e-12);
  EXPECT_NEAR(j["a_minus_b"]["ci95"][0].get<double>(), d.low, 1e-12);
  EXPECT_NEAR(j["a_minus_b"]["ci95"][1].get<double>(), d.high, 1e-12);
  EXPECT_NEAR(j["b"]["success"].get<double>(), 4.0 / 15, 1e-12);
  const Invocation text = lookat("compare " + (dir / "a").string() + " " + (dir / "b").string());
  EXPECT_EQ(text.exit_code, 0);
  EXPECT_NE(text.out.find("A - B: +0.20"), std::string::npos) << text.out;

  const Invocation missing = lookat("compare " + (dir / "a").string() + " " + (dir / "nowhere").string());
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("holds no rollouts.csv"), std::string::npos) << missing.err;
  fs::create_directories(dir / "c");
  std::ofstream(dir / "c" / "rollouts.csv") << header << "99,1,100,0,\n";
  const Invocation apart = lookat("compare " + (dir / "a").string() + " " + (dir / "c").string());
  EXPECT_EQ(apart.exit_code, 1);
  EXPECT_NE(apart.err.find("share no seed"), std::string::npos) << apart.err;
  fs::remove_all(dir);
}

TEST(Cli, UnknownSubcommandOrOptionFails) {
  Invocation r = lookat("fly");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("fly"), std::string::npos);
  r = lookat("spaces --colour");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("--colour"), std::string::npos);
  r = lookat("");
  EXPECT_NE(r.exit_code, 0);
}

TEST(Cli, SpacesPrintsTheTable) {
  const Invocation r = lookat("spaces");
  ASSERT_EQ(r.exit_code, 0);
  for (const char* line : {"C     17", "E_E   13", "E_Q   15", "E_AA  15", "L_E   10", "L_Q   11", "L_AA  11", "M_C   9",
                           "M_E   7"}) {
    EXPECT_NE(r.out.find(line), std::string::npos) << line;
  }
}

TEST(Cli, FkAnswersEachLineWithTheLibraryKinematics) {
  const robot::Config q = robot::default_model().home;
  const Invocation r = lookat("fk", "{\"q\":" + q_json(q) + "}\n\n{\"q\":" + q_json(robot::Config::Zero()) + "}\n");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream lines(r.out);
  std::string first, second;
  std::getline(lines, first);
  std::getline(lines, second);
  const json a = json::parse(first);
  const robot::Kinematics k = robot::forward_kinematics(robot::default_model(), q);
  for (int i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(a["p_m"][i].get<double>(), k.tcp.p_world[i]);
    EXPECT_DOUBLE_EQ(a["p_v"][i].get<double>(), k.camera.p_world[i]);
  }
  const geometry::Quat quat_v = geometry::quat_from_matrix(k.camera.R_world);
  for (int i = 0; i < 4; ++i) EXPECT_DOUBLE_EQ(a["quat_v"][i].get<double>(), quat_v[i]);
  EXPECT_TRUE(json::parse(second).contains("quat_m"));
}

TEST(Cli, IkSolvesBothModes) {
  const robot::Config q = robot::default_model().home;
  const robot::Kinematics k = robot::forward_kinematics(robot::default_model(), q);
  const auto vec = [](const auto& expr) {
    const Eigen::VectorXd v = expr;
    return json(std::vector<double>(v.data(), v.data() + v.size()));
  };
  json look = {{"mode", "lookat"}, {"q", vec(q)}, {"p_m", vec(k.tcp.p_world + robot::Vec3(0.03, 0.02, -0.01))},
               {"quat_m", vec(geometry::quat_from_matrix(k.tcp.R_world))}, {"p_v", vec(k.camera.p_world)}};
  json ee = look;
  ee["mode"] = "ee";
  ee["quat_v"] = vec(geometry::quat_from_matrix(k.camera.R_world));
  const Invocation r = lookat("ik", look.dump() + "\n" + ee.dump() + "\n");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream lines(r.out);
  std::string line;
  std::getline(lines, line);
  const json a = json::parse(line);
  EXPECT_EQ(a["status"], "converged");
  EXPECT_EQ(a["q"].size(), 17u);
  EXPECT_LT(a["pos_err_m"].get<double>(), 1e-4);
  EXPECT_LT(a["lookat_err_m"].get<double>(), 1e-3);
  EXPECT_GT(a["iterations"].get<int>(), 0);
  std::getline(lines, line);
  const json b = json::parse(line);
  EXPECT_EQ(b["status"], "converged");
  EXPECT_TRUE(b.contains("cam_rot_err_rad"));
  EXPECT_FALSE(b.contains("lookat_err_m"));
}

TEST(Cli, IkFarTargetIsBestEffortNotAnError) {
  const robot::Config q = robot::default_model().home;
  const std::string line = "{\"mode\":\"lookat\",\"q\":" + q_json(q) +
                           ",\"p_m\":[3,0,0.2],\"quat_m\":[1,0,0,0],\"p_v\":[0.3,0,0.5]}\n";
  const Invocation r = lookat("ik", line);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json a = json::parse(r.out);
  EXPECT_EQ(a["status"], "not_converged");
  // The best effort is an answer: 17 finite joints within the limits.
  ASSERT_TRUE(a.contains("q")) << r.out;
  ASSERT_EQ(a["q"].size(), static_cast<size_t>(robot::kConfigDim)) << r.out;
  robot::Config best;
  for (int i = 0; i < robot::kConfigDim; ++i) {
    ASSERT_TRUE(a["q"][i].is_number()) << r.out;
    best[i] = a["q"][i].get<double>();
  }
  EXPECT_TRUE(robot::within_limits(robot::default_model(), best, 1e-6)) << r.out;
  EXPECT_GT(a["pos_err_m"].get<double>(), 1.0);  // the target lies 3 m away
}

// Each malformed line: the earlier lines are answered, the error names the
// line and the problem, the exit code is non-zero.
TEST(Cli, MalformedLinesAreNamedByNumber) {
  const std::string good = "{\"q\":" + q_json(robot::default_model().home) + "}";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"{\"q\":[1,2,3", "not valid JSON"},
      {"{\"q\":[1,2,3]}", "'q' must be an array of 17 numbers, got 3"},
      {"{\"q\":" + q_json(robot::default_model().home) + ",\"x\":1}", "unknown key 'x'"},
      {"{\"q\":[1e999,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0]}", "number overflow"},
      {"{\"q\":[\"a\",0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0]}", "'q'[0] is not a number"},
      {"[1,2]", "expected a JSON object"},
      {"{}", "missing key 'q'"},
  };
  for (const auto& [bad, message] : cases) {
    const Invocation r = lookat("fk", good + "\n" + bad + "\n" + good + "\n");
    EXPECT_NE(r.exit_code, 0) << bad;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << bad;  // only line 1 answered
    EXPECT_NE(r.err.find("line 2"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
  }
}

TEST(Cli, MalformedIkRequests) {
  const std::string q = q_json(robot::default_model().home);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"{\"q\":" + q + "}", "missing \"mode\""},
      {"{\"mode\":\"fly\",\"q\":" + q + "}", "unknown mode 'fly'"},
      {"{\"mode\":\"ee\",\"q\":" + q + ",\"p_m\":[0,0,0.2],\"quat_m\":[1,0,0,0],\"p_v\":[0.3,0,0.5]}",
       "missing key 'quat_v'"},
      {"{\"mode\":\"lookat\",\"q\":" + q + ",\"p_m\":[0,0,0.2],\"quat_m\":[0,0,0,0],\"p_v\":[0.3,0,0.5]}",
       "'quat_m' has zero length"},
      {"{\"mode\":\"lookat\",\"q\":" + q + ",\"p_m\":[0,0],\"quat_m\":[1,0,0,0],\"p_v\":[0.3,0,0.5]}",
       "'p_m' must be an array of 3 numbers, got 2"},
      {"{\"mode\":\"lookat\",\"q\":" + q + ",\"p_m\":[0,0,0.2],\"quat_m\":[1,0,0,0],\"p_v\":[0.3,0,0.5],\"quat_v\":[1,0,0,0]}",
       "unknown key 'quat_v'"},
  };
  for (const auto& [bad, message] : cases) {
    const Invocation r = lookat("ik", bad + "\n");
    EXPECT_NE(r.exit_code, 0) << bad;
    EXPECT_TRUE(r.out.empty());
    EXPECT_NE(r.err.find("line 1: " + message), std::string::npos) << r.err;
  }
}

TEST(Cli, MjcfNeverOverwritesWithoutForce) {
  const fs::path dir = fs::temp_directory_path() / ("lookat_mjcf_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path file = dir / "robot.xml";
  std::ofstream(file) << "precious";
  Invocation r = lookat("mjcf --out " + file.string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("already exists; pass --force"), std::string::npos) << r.err;
  std::ifstream in(file);
  std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(content, "precious");
  r = lookat("mjcf --force --out " + file.string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_GT(fs::file_size(file), 1000u);
  r = lookat("mjcf --out " + (dir / "missing" / "robot.xml").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("does not exist"), std::string::npos) << r.err;
  // Nothing but the one file is left behind (no temporary files).
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
  fs::remove_all(dir);
}

// bench policy says where a training step goes: its parts, timed one by one,
// add up to about the whole step, beside the CPU and its measured kernel rates.
TEST(Cli, BenchPolicyBreaksTheTrainingStepDown) {
  const Invocation r = lookat("bench policy --preset tiny --obs image --batch 8 --image 32 --json threads=1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["threads"], 1);
  // The default, auto: bf16 where the CPU has it.
  const auto features = j["cpu"]["features"].get<std::vector<std::string>>();
  const bool bf16_cpu = std::count(features.begin(), features.end(), "avx512_bf16") +
                            std::count(features.begin(), features.end(), "amx_bf16") > 0;
  EXPECT_EQ(j["precision"], bf16_cpu ? "bf16" : "fp32");
  EXPECT_FALSE(j["cpu"]["model"].get<std::string>().empty());
  EXPECT_TRUE(j["cpu"]["features"].is_array());
  EXPECT_GT(j["machine_gflops"]["gemm_fp32_1024"].get<double>(), 0.0);
  EXPECT_GT(j["machine_gflops"]["conv2d_fp32_3x3_64ch"].get<double>(), 0.0);
  double sum = 0;
  for (const char* part : {"draws", "encoder_forward", "unet_forward", "unet_backward", "encoder_backward", "optimizer",
                           "ema"}) {
    ASSERT_TRUE(j["step_parts_ms"].contains(part)) << part;
    EXPECT_GE(j["step_parts_ms"][part].get<double>(), 0.0) << part;
    sum += j["step_parts_ms"][part].get<double>();
  }
  const double step = j["step_ms"].get<double>();
  EXPECT_GT(j["step_parts_ms"]["unet_backward"].get<double>(), 0.0);
  EXPECT_GT(j["step_parts_ms"]["encoder_forward"].get<double>(), 0.0);  // --obs image: an encoder to time
  EXPECT_NEAR(sum, step, 0.5 * step) << r.out;
  EXPECT_NEAR(j["train_samples_per_s"].get<double>(), 8 / (step / 1000), 0.01 * 8 / (step / 1000) + 0.1);
  // The networks' parts with their counted GFLOP and attained rate: a backward
  // costs up to twice its forward (less where an input wants no gradient).
  for (const char* part : {"encoder_forward", "unet_forward", "unet_backward", "encoder_backward"}) {
    ASSERT_TRUE(j["step_parts_gflop"].contains(part)) << r.out;
    EXPECT_GT(j["step_parts_gflop_per_s"][part].get<double>(), 0.0) << part;
  }
  EXPECT_FALSE(j["step_parts_gflop"].contains("optimizer"));  // elementwise: not counted
  const double unet_ratio =
      j["step_parts_gflop"]["unet_backward"].get<double>() / j["step_parts_gflop"]["unet_forward"].get<double>();
  EXPECT_GT(unet_ratio, 1.5) << r.out;
  EXPECT_LE(unet_ratio, 2.0) << r.out;
}

TEST(Cli, BenchIkPrintsJsonPerRun) {
  const Invocation r = lookat("bench ik --json --steps 50 --targets 10");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream lines(r.out);
  std::string line;
  int trajectory = 0, reachable = 0;
  while (std::getline(lines, line)) {
    const json j = json::parse(line);
    EXPECT_EQ(j["threads"], 1);
    if (j.value("bench", "") == "reachable") {
      // Solve rates on reachable targets, from random and near starts, with and without restarts.
      for (const char* key : {"mode", "start", "restarts", "targets", "solve_rate", "median_us", "p99_us"}) {
        EXPECT_TRUE(j.contains(key)) << key;
      }
      EXPECT_EQ(j["targets"], 10);
      if (j["mode"] == "ee" && j["restarts"] != 0) {
        EXPECT_EQ(j["solve_rate"], 1.0) << line;
      }
      ++reachable;
      continue;
    }
    for (const char* key : {"mode", "solves", "converged_fraction", "median_us", "p99_us", "max_pos_err_m",
                            "max_rot_err_rad", "max_lookat_err_m", "max_joint_step_rad"}) {
      EXPECT_TRUE(j.contains(key)) << key;
    }
    EXPECT_EQ(j["solves"], 50);
    EXPECT_EQ(j["converged_fraction"], 1.0);
    ++trajectory;
  }
  EXPECT_EQ(trajectory, 4);  // lookat and ee, analytic and finite-difference gradients
  EXPECT_EQ(reachable, 8);   // lookat and ee, random and near starts, restarts off and on
}

class TempDir {
 public:
  TempDir() : path_(fs::temp_directory_path() / ("lookat_cli_data_" + std::to_string(::getpid()))) {
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }

 private:
  fs::path path_;
};

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Teleoperation from an input script lands in the dataset layout; a device
// without the window it is read through is refused.
TEST(CliData, TeleopFromAScriptAndVisibilityOfItsDemo) {
  TempDir dir;
  {
    std::ofstream script(dir / "drive.jsonl");
    script << "{\"t\": 0, \"axis\": \"y\", \"value\": 0.5}\n{\"t\": 0.6, \"action\": \"save\"}\n";
  }
  const std::string set = dir / "tele.h5";
  Invocation r = lookat("teleop --task pick_place --out " + set + " --headless --input-script " + (dir / "drive.jsonl"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("1 teleoperated demonstration(s)"), std::string::npos) << r.out;
  r = lookat("inspect " + set);
  EXPECT_NE(r.out.find("(0 successful, 1 teleoperated)"), std::string::npos) << r.out;
  r = lookat("visibility " + set + " --camera static:overview --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(json::parse(r.out).at("frames"), 30);
  r = lookat("visibility " + set + " --camera fisheye");
  EXPECT_NE(r.err.find("unknown camera 'fisheye'; choose one of ego, wrist, static:overview, static:top, parked"),
            std::string::npos) << r.err;
  r = lookat("teleop --task pick_place --out " + (dir / "x.h5") + " --device gamepad --headless");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("--headless needs --input-script FILE"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "x.h5"));
}

// The window, on a virtual display (Xvfb): a scripted recording through it
// equals the headless one and follows the script; lookat view plays it and
// stops on Ctrl-C; its screenshot shows the scene; a missing gamepad is named.
TEST(CliWindow, ARecordingInTheWindowFollowsTheScriptAndViewShowsIt) {
  ASSERT_EQ(std::system("command -v xvfb-run >/dev/null"), 0) << "needs xvfb-run: run scripts/install-deps.sh";
  const std::string xvfb = "xvfb-run -a -s '-screen 0 1400x900x24' ";
  TempDir dir;
  {
    std::ofstream script(dir / "drive.jsonl");
    script << "{\"t\": 0, \"axis\": \"x\", \"value\": 0.6}\n{\"t\": 0.8, \"axis\": \"x\", \"value\": 0}\n"
              "{\"t\": 0.8, \"axis\": \"z\", \"value\": -0.5}\n{\"t\": 1.6, \"action\": \"save\"}\n";
  }
  const std::string drive = " --input-script " + (dir / "drive.jsonl");
  Invocation r = lookat("teleop --task pick_place --out " + (dir / "headless.h5") + " --headless" + drive);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_shell(xvfb + LOOKAT_BIN + " teleop --task pick_place --out " + (dir / "window.h5") + drive);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const data::DatasetReader headless(dir / "headless.h5"), window(dir / "window.h5");
  const data::Episode a = headless.episode(0), b = window.episode(0);
  EXPECT_EQ(b.source, "teleop");
  EXPECT_EQ(a.qpos, b.qpos);
  EXPECT_EQ(a.actions, b.actions);
  EXPECT_EQ(a.rgb, b.rgb);
  ASSERT_EQ(b.length(), 80);
  const auto tcp = [&](int t) { return robot::forward_kinematics(robot::default_model(), b.qpos[t]).tcp.p_world; };
  const robot::Vec3 first_leg = tcp(40) - tcp(0), second_leg = tcp(79) - tcp(40);
  EXPECT_GT(first_leg.x(), 0.6 * 0.15 * 0.8 * 0.7);  // commanded 0.072 m, the servos lag a little
  EXPECT_LT(std::abs(first_leg.z()), 0.01);
  EXPECT_LT(second_leg.z(), -0.5 * 0.15 * 0.8 * 0.6);
  EXPECT_LT(std::abs(first_leg.y()) + std::abs(second_leg.y()), 0.01);

  // Played in the window until Ctrl-C.
  r = run_shell(xvfb + "timeout --preserve-status -s INT 4 " + LOOKAT_BIN + " view " + (dir / "window.h5"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  // One frame headless: the scene, not a blank picture.
  r = lookat("view " + (dir / "window.h5") + " --frame 40 --width 320 --height 200 --screenshot " + (dir / "f.png"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  int w = 0, h = 0, channels = 0;
  unsigned char* pixels = stbi_load((dir / "f.png").c_str(), &w, &h, &channels, 3);
  ASSERT_NE(pixels, nullptr);
  EXPECT_EQ(w, 320);
  EXPECT_EQ(h, 200);
  double sum = 0, sum_sq = 0;
  std::set<int> colours;
  for (int i = 0; i < w * h; ++i) {
    const double luma = 0.3 * pixels[3 * i] + 0.6 * pixels[3 * i + 1] + 0.1 * pixels[3 * i + 2];
    sum += luma;
    sum_sq += luma * luma;
    colours.insert(pixels[3 * i] << 16 | pixels[3 * i + 1] << 8 | pixels[3 * i + 2]);
  }
  stbi_image_free(pixels);
  const double mean = sum / (w * h);
  EXPECT_GT(std::sqrt(sum_sq / (w * h) - mean * mean), 20.0);
  EXPECT_GT(colours.size(), 500u);
  r = lookat("view " + (dir / "window.h5") + " --frame 40 --screenshot " + (dir / "f.png"));
  EXPECT_NE(r.err.find("already exists; pass --force"), std::string::npos) << r.err;
  r = lookat("view " + (dir / "window.h5") + " --frame 80 --screenshot " + (dir / "g.png"));
  EXPECT_NE(r.err.find("--frame 80 is not in the episode: its frames are 0 to 79"), std::string::npos) << r.err;
  r = lookat("view " + (dir / "window.h5") + " --rollout 7 --screenshot " + (dir / "g.png"));
  EXPECT_NE(r.err.find("no episode of seed 7"), std::string::npos) << r.err;
  r = lookat("view " + (dir / "") + " --screenshot " + (dir / "g.png"));
  EXPECT_NE(r.err.find("holds no saved rollouts (rollouts.h5): evaluate with lookat eval"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "g.png"));

  // No game controller on this machine (if one is plugged in, its name is listed instead).
  r = run_shell(xvfb + LOOKAT_BIN + " teleop --task pick_place --device gamepad --out " + (dir / "pad.h5"));
  EXPECT_NE(r.exit_code, 0);
  if (r.err.find("no gamepad") != std::string::npos) {
    EXPECT_NE(r.err.find("available here: keyboard"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(dir / "pad.h5"));
  // Without a display the window is refused with what to do.
  r = run_shell("env -u DISPLAY -u WAYLAND_DISPLAY " + std::string(LOOKAT_BIN) + " view " + (dir / "window.h5"));
  EXPECT_NE(r.err.find("cannot open a window"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("xvfb-run -a"), std::string::npos) << r.err;
}

TEST(CliData, CollectInspectVideo) {
  TempDir dir;
  const std::string set = dir / "pp.h5";
  Invocation r = lookat("collect --task pick_place --episodes 2 --seed 3 --image 32x32 --workers 2 --out " + set);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("wrote " + set + ": 2 demonstrations"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("expert failures"), std::string::npos) << r.err;

  r = lookat("inspect " + set + " --space L_E");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("pick_place"), std::string::npos);
  EXPECT_NE(r.out.find("demos        2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("32x32"), std::string::npos);
  EXPECT_NE(r.out.find("eul_m.yaw"), std::string::npos);

  r = lookat("video " + set + " --demo 1 --png --frame 40 --out " + (dir / "frame.png"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(slurp(dir / "frame.png").substr(1, 3), "PNG");
  r = lookat("video " + set + " --demo 0 --camera ego --out " + (dir / "ego.mp4"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(slurp(dir / "ego.mp4").substr(4, 4), "ftyp");  // an MP4 container
  r = lookat("video " + set + " --demo 0 --camera ego --out " + (dir / "ego.mp4"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("already exists; pass --force"), std::string::npos) << r.err;
  r = lookat("video " + set + " --demo 7 --out " + (dir / "x.mp4"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("demo 7 is not in"), std::string::npos) << r.err;

  // Never overwritten without --force; the file stays as it was.
  const std::string before = slurp(set);
  r = lookat("collect --task pick_place --episodes 2 --seed 3 --image 32x32 --out " + set);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("already exists; pass --force"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(set), before);
}

TEST(CliData, BadInputsAreNamed) {
  TempDir dir;
  std::ofstream(dir / "notes.h5") << "not a dataset";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"collect --task pick_place --episodes 0 --out " + (dir / "a.h5"), "--episodes must be at least 1"},
      {"collect --task pick_place --seed -4 --out " + (dir / "a.h5"), "a seed must be an integer in [0, 9007199254740991], got '-4'"},
      {"collect --task pick_place --seed 99999999999999999999 --out " + (dir / "a.h5"), "a seed must be an integer in [0, 9007199254740991]"},
      {"collect --task pick_place --image 0x96 --out " + (dir / "a.h5"), "--image sizes must be between"},
      {"collect --task pick_place --image big --out " + (dir / "a.h5"), "--image must look like 96x96"},
      {"collect --task fold_laundry --out " + (dir / "a.h5"), "unknown task 'fold_laundry'"},
      {"collect --task pick_place --out " + (dir / "no/such/dir/a.h5"), "does not exist"},
      {"inspect " + (dir / "missing.h5"), "does not exist"},
      {"inspect " + (dir / "notes.h5"), "not an HDF5 file"},
      {"inspect " + (dir / "notes.h5") + " --space Q", "unknown space 'Q'"},
  };
  for (const auto& [args, message] : cases) {
    const Invocation r = lookat(args);
    EXPECT_NE(r.exit_code, 0) << args;
    EXPECT_NE(r.err.find(message), std::string::npos) << args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
  }
  EXPECT_FALSE(fs::exists(dir / "a.h5"));
}

TEST(CliData, CtrlCKeepsFinishedEpisodesAndResumeFinishesTheSameDataset) {
  TempDir dir;
  // Long enough (about 5 s here) that the signal comes in the middle.
  const std::string options = "collect --task microwave --episodes 12 --seed 21 --image 16x16 --out ";
  Invocation r = lookat(options + (dir / "straight.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Ctrl-C once the collection is under way: it stops cleanly and says how to go on.
  const std::string log = dir / "stopped.log";
  r = run_shell("sh -c '" + std::string(LOOKAT_BIN) + " " + options + (dir / "stopped.h5") + " 2>" + log +
                " & pid=$!; for i in $(seq 300); do grep -q collect " + log +
                " && break; sleep 0.05; done; sleep 1; kill -INT $pid; wait $pid; code=$?; cat " + log +
                " >&2; exit $code'");
  EXPECT_EQ(r.exit_code, 130) << r.err;
  EXPECT_NE(r.err.find("run the same command with --resume"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "stopped.h5"));
  r = lookat(options + (dir / "stopped.h5") + " --resume");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(slurp(dir / "straight.h5"), slurp(dir / "stopped.h5"));
}

TEST(CliTrain, BadInputsAreNamed) {
  TempDir dir;
  std::ofstream(dir / "notes.h5") << "not a dataset";
  fs::create_directories(dir / "broken");
  std::ofstream(dir / "broken/run.json") << "{\"space\": \"L_E\",";
  std::ofstream(dir / "broken/config.yaml") << "obs: image\n";
  const std::string data = " --data " + (dir / "notes.h5") + " --out " + (dir / "run");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"train --space L_X" + data, "unknown space 'L_X'"},
      {"train --preset huge" + data, "unknown preset 'huge'"},
      {"train" + data + " horizon=abc", "'horizon' must be an integer"},
      {"train" + data + " colour=red", "unknown key 'colour'"},
      {"train" + data + " horizon=10", "horizon must be a multiple of 4"},
      {"train" + data + " device=tpu", "device must be cpu, cuda or cuda:N"},
      {"train" + data, "not an HDF5 file"},
      {"train --data " + (dir / "missing.h5") + " --out " + (dir / "run"), "does not exist"},
      {"train --preset " + (dir / "missing.yaml") + data, "cannot read config"},
      {"bench policy --preset tiny colour=red", "unknown key 'colour'"},
      {"eval " + (dir / "nowhere"), "is neither a run directory (run.json) nor an exported policy"},
      {"eval " + (dir / "nowhere") + " --seed -1", "a seed must be an integer in [0, 9007199254740991], got '-1'"},
      {"eval " + (dir / "nowhere") + " --seed 99999999999999999999", "a seed must be an integer in [0, 9007199254740991]"},
      {"eval " + (dir / "nowhere") + " --seed 12abc", "got '12abc'"},
      {"eval " + (dir / "broken"), "run.json is damaged"},
      {"eval " + (dir / "nowhere") + " --video -2", "--video must not be negative"},
  };
  for (const auto& [args, message] : cases) {
    const Invocation r = lookat(args);
    EXPECT_NE(r.exit_code, 0) << args;
    EXPECT_NE(r.err.find(message), std::string::npos) << args << "\n" << r.err;
  }
  EXPECT_FALSE(fs::exists(dir / "run"));
}

TEST(CliFreq, AnalysesADatasetAndNamesBadInput) {
  TempDir dir;
  const std::string set = dir / "pp.h5";
  ASSERT_EQ(lookat("collect --task pick_place --episodes 2 --image 16x16 --out " + set).exit_code, 0);
  Invocation r = lookat("freq " + set + " --spaces L_E,C --out " + (dir / "freq"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("L_E"), std::string::npos) << r.out;
  const json hfc = json::parse(slurp(dir / "freq/hfc.json"));
  ASSERT_EQ(hfc.at("spaces").size(), 2u);
  EXPECT_EQ(hfc.at("spaces")[1].at("space"), "C");
  EXPECT_GT(hfc.at("spaces")[1].at("hfc").get<double>(), 0.0);
  EXPECT_EQ(slurp(dir / "freq/heatmap.png").substr(1, 3), "PNG");
  const std::string before = slurp(dir / "freq/spectrum.csv");
  r = lookat("freq " + set + " --spaces L_E,C --out " + (dir / "freq"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("already exists; pass --force"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(dir / "freq/spectrum.csv"), before);
  r = lookat("freq " + set + " --spaces L_E,X_Y --out " + (dir / "freq2"));
  EXPECT_NE(r.err.find("unknown space 'X_Y'"), std::string::npos) << r.err;
  r = lookat("freq " + (dir / "missing.h5"));
  EXPECT_NE(r.err.find("does not exist"), std::string::npos) << r.err;
}

// The smoke study end to end; a second invocation reuses every stage.
TEST(CliStudy, SmokeStudyRunsThenRecomputesNothing) {
  TempDir dir;
  const std::string out = dir / "study";
  Invocation r = lookat("study --config smoke --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("pick_place (2)"), std::string::npos) << r.out;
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
    if (cell.at("policy").is_null()) continue;
    ++exported;
    EXPECT_EQ(cell.at("policy"), "policies/pick_place_" + cell.at("space").get<std::string>());
    EXPECT_TRUE(fs::exists(out + "/" + cell.at("policy").get<std::string>() + "/policy.json"));
  }
  EXPECT_EQ(exported, 1);
  const std::vector<std::string> kept = {out + "/data/pick_place.h5", out + "/runs/pick_place_C/checkpoints/epoch_2.pt",
                                         out + "/runs/pick_place_C/eval/epoch_2/summary.json", out + "/timings.json"};
  std::vector<fs::file_time_type> times;
  for (const auto& f : kept) times.push_back(fs::last_write_time(f));
  r = lookat("study --config smoke --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("(0 stages run, 9 reused)"), std::string::npos) << r.out;
  for (size_t i = 0; i < kept.size(); ++i) EXPECT_EQ(fs::last_write_time(kept[i]), times[i]) << kept[i];
  // study.yaml keeps the workers, so that a resume from it runs as many cells
  // at once; a resume with other workers is the same study. Each stage's stamp
  // records the threads its cell had (cores / workers).
  const json stamps = json::parse(slurp(out + "/stages.json"));
  EXPECT_EQ(stamps.at("pick_place L_E train").at("threads"),
            static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));  // smoke: workers 1
  r = lookat("study --config " + out + "/study.yaml --out " + out + " --workers 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("(0 stages run, 9 reused)"), std::string::npos) << r.out;
  EXPECT_NE(slurp(out + "/study.yaml").find("\nworkers: 2\n"), std::string::npos) << slurp(out + "/study.yaml");
  // Another configuration over the same folder is refused, and nothing changes.
  r = lookat("study --config smoke --out " + out + " rollouts=3");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("holds a study with another configuration"), std::string::npos) << r.err;
  EXPECT_EQ(fs::last_write_time(kept[0]), times[0]);

  // One cell by hand, on the threads asked for: a cell whose run is gone
  // trains again with them. A whole study shares its cores out by workers.
  r = lookat("study --config smoke --out " + out + " --threads 1");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("--threads goes with --cell"), std::string::npos) << r.err;
  const std::string by_hand = dir / "by_hand";
  fs::copy(out, by_hand, fs::copy_options::recursive);
  fs::remove_all(by_hand + "/runs/pick_place_L_E");
  r = lookat("study --out " + by_hand + " --config smoke --cell 0 --threads 1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(slurp(by_hand + "/runs/pick_place_L_E/config.yaml").find("\nthreads: 1\n"), std::string::npos);
  EXPECT_TRUE(fs::exists(by_hand + "/runs/pick_place_L_E/eval/epoch_2/summary.json"));
  // Its progress and ETA are of the cell's work, not of the whole study's: it ends at 100 %.
  const size_t last_percent = r.err.rfind(" %");
  ASSERT_TRUE(last_percent != std::string::npos && last_percent >= 5) << r.err;
  EXPECT_EQ(r.err.substr(last_percent - 5, 7), "100.0 %") << r.err;

  // A clone of the study holds what .gitignore lets into results/: no data,
  // checkpoints or exported policy. Asked for its report there, it trains no
  // cell again (their evaluations are done) and derives the best policy anew,
  // collecting the data its retraining needs, and the same seed makes the very
  // weights the study exported.
  std::string best;
  for (const json& cell : study.at("cells")) {
    if (!cell.at("policy").is_null()) best = cell.at("policy").get<std::string>();
  }
  const json exported_policy = json::parse(slurp(out + "/" + best + "/policy.json"));
  const std::string clone = dir / "clone";
  fs::copy(out, clone, fs::copy_options::recursive);
  for (const char* gone : {"data", "bin", "logs", "locks", "policies", "runs/pick_place_C/checkpoints",
                           "runs/pick_place_L_E/checkpoints"}) {
    fs::remove_all(clone + "/" + gone);
  }
  const fs::path eval_summary = clone + "/runs/pick_place_C/eval/epoch_2/summary.json";
  const auto evaluated_at = fs::last_write_time(eval_summary);
  r = lookat("study --config smoke --out " + clone + " --report");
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
  EXPECT_NE(r.out.find("pick_place_L_E"), std::string::npos) << r.out;
  EXPECT_EQ(slurp(demo + "/shipped/pick_place_L_E/rollouts.csv"), slurp(elsewhere + "/rollouts.csv"));
  EXPECT_TRUE(fs::exists(demo + "/shipped/pick_place_L_E/videos"));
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

// Runs `lookat args` until it kills itself (SIGKILL, as a crash would) the
// count-th time it passes `phase` (data/kill_point.h); returns its exit status.
int kill_at(const std::string& phase, int count, const std::string& args) {
  return run_shell("LOOKAT_TEST_KILL_AT=" + phase + ":" + std::to_string(count) + " " + std::string(LOOKAT_BIN) + " " +
                   args)
      .exit_code;
}
constexpr int kKilled = 128 + SIGKILL;

// What a run's metrics say, without the timings.
std::string losses(const std::string& metrics) {
  std::istringstream in(slurp(metrics));
  std::string out;
  for (std::string line; std::getline(in, line);) {
    const json m = json::parse(line);
    out += std::to_string(m.at("epoch").get<int>()) + ":" + m.at("loss").dump() + " ";
  }
  return out;
}

std::string sorted_rows(const std::string& csv) {
  std::istringstream in(slurp(csv));
  std::vector<std::string> rows;
  for (std::string line; std::getline(in, line);) rows.push_back(line);
  std::sort(rows.begin(), rows.end());
  std::string out;
  for (const auto& r : rows) out += r + "\n";
  return out;
}

json without_wall_time(const std::string& summary) {
  json s = json::parse(slurp(summary));
  s.erase("wall_s");
  return s;
}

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

TEST(JsonLines, InProcessMatchesTheBinary) {
  std::istringstream in("{\"q\":" + q_json(robot::Config::Zero()) + "}\n");
  std::ostringstream out, err;
  EXPECT_EQ(run_fk_lines(in, out, err), 0);
  EXPECT_TRUE(err.str().empty());
  EXPECT_EQ(json::parse(out.str())["p_m"].size(), 3u);
}

}  // namespace
}  // namespace lookat::cli
