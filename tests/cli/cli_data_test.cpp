// Collecting, teleoperating, training and analysing datasets through the real binary.
#include "cli/cli_invocation.h"

namespace lookat::cli {
namespace {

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

}  // namespace
}  // namespace lookat::cli
