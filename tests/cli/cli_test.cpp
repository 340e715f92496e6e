// Each subcommand through the real binary: help, errors, the kinematics and IK lines, benches.
#include "cli/cli_invocation.h"
#include "cli/commands.h"

namespace lookat::cli {
namespace {

// Every subcommand path ("bench ik"), from the app's own registry, so that a
// new command is checked without a list here.
void subcommand_paths(const CLI::App& app, const std::string& prefix, std::vector<std::string>& out) {
  for (const CLI::App* sub : app.get_subcommands({})) {
    const std::string path = prefix + sub->get_name();
    out.push_back(path);
    subcommand_paths(*sub, path + " ", out);
  }
}

TEST(Cli, EverySubcommandHasHelp) {
  CLI::App app;
  Action action;
  add_all_commands(app, action);
  std::vector<std::string> paths;
  subcommand_paths(app, "", paths);
  for (const char* known : {"spaces", "view", "browse", "convert", "bench env", "bench ik", "study", "demo"}) {
    EXPECT_NE(std::find(paths.begin(), paths.end(), known), paths.end()) << known;
  }
  const Invocation top = lookat("--help");
  EXPECT_EQ(top.exit_code, 0);
  for (const std::string& path : paths) {
    const Invocation r = lookat(path + " --help");
    EXPECT_EQ(r.exit_code, 0) << path;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << path;
    if (path.find(' ') == std::string::npos) EXPECT_NE(top.out.find(path), std::string::npos) << path;
  }
}

// lookat demo's default --policies (run from the repository's root, as the
// README does) names only folders of the repository that hold policies.
TEST(Cli, DemosDefaultPoliciesAreShippedFolders) {
  const Invocation r = lookat("demo --help");
  ASSERT_EQ(r.exit_code, 0);
  const size_t at = r.out.find("--policies TEXT=[");
  ASSERT_NE(at, std::string::npos) << r.out;
  const size_t begin = r.out.find('[', at) + 1, end = r.out.find(']', begin);
  std::vector<std::string> folders;
  std::stringstream list(r.out.substr(begin, end - begin));
  for (std::string folder; std::getline(list, folder, ',');) folders.push_back(folder);
  ASSERT_GE(folders.size(), 2u);
  for (const std::string& folder : folders) {
    const fs::path path = fs::path(LOOKAT_SOURCE_DIR) / folder;
    EXPECT_TRUE(fs::is_directory(path)) << folder << " is in demo's default --policies but not in the repository";
    EXPECT_TRUE(fs::exists(path) && !fs::is_empty(path)) << folder;
  }
  EXPECT_NE(std::find(folders.begin(), folders.end(), "results/pick_place-282/policies"), folders.end());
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
  const base::Difference d = base::paired_difference(shared_a, shared_b);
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
  // A cap of a second, so that a loaded machine does not decide the reach.
  const Invocation r = lookat("bench ik --json --steps 50 --targets 10 --cap-ms 1000");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream lines(r.out);
  std::string line;
  int trajectory = 0, protocol = 0;
  std::set<std::string> problems, solvers;
  while (std::getline(lines, line)) {
    const json j = json::parse(line);
    EXPECT_EQ(j["threads"], 1);
    EXPECT_TRUE(j["cpu"].contains("model")) << line;
    if (j["bench"] == "protocol") {
      // TRAC-IK's protocol: reach and times per problem, solver and start kind.
      for (const char* key : {"problem", "solver", "start", "targets", "reach", "mean_us", "median_us", "p99_us"}) {
        EXPECT_TRUE(j.contains(key)) << key;
      }
      EXPECT_EQ(j["targets"], 10);
      EXPECT_EQ(j["cap_us"], 1e6);
      problems.insert(j["problem"]);
      solvers.insert(j["solver"]);
      // The constrained mode reaches every target that has a solution.
      if (j["solver"] == "lookat tcp_constrained" && j["problem"] != "lookat_general") {
        EXPECT_EQ(j["reach"], 1.0) << line;
      }
      ++protocol;
      continue;
    }
    EXPECT_EQ(j["bench"], "trajectory");
    for (const char* key : {"ik", "formulation", "solves", "converged_fraction", "median_us", "p99_us", "max_pos_err_m",
                            "max_rot_err_rad", "max_lookat_err_m", "max_joint_step_rad"}) {
      EXPECT_TRUE(j.contains(key)) << key;
    }
    EXPECT_EQ(j["solves"], 50);
    EXPECT_EQ(j["converged_fraction"], 1.0);
    EXPECT_LT(j["max_pos_err_m"].get<double>(), 2e-5) << line;
    ++trajectory;
  }
  EXPECT_EQ(trajectory, 8);  // lookat and ee, both formulations, analytic and finite-difference gradients
  // gripper arm: ours and KDL; ee, lookat_known, lookat_general: both formulations; each from random and perturbed starts
  EXPECT_EQ(protocol, 16);
  EXPECT_EQ(problems, (std::set<std::string>{"gripper_arm", "ee", "lookat_known", "lookat_general"}));
  EXPECT_EQ(solvers, (std::set<std::string>{"lookat weighted", "lookat tcp_constrained", "kdl nr_jl"}));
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
