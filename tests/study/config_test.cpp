#include "study/config.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "policy/config.h"

namespace lookat::study {
namespace {

std::string error_of(const std::string& yaml) {
  try {
    parse_study_config(yaml, "test.yaml");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(StudyConfig, EmbeddedConfigsLoadAndRoundTrip) {
  for (const std::string& name : study_config_names()) {
    const StudyConfig c = load_study_config(name);
    EXPECT_EQ(to_yaml(parse_study_config(to_yaml(c), "round trip")), to_yaml(c)) << name;
  }
  const StudyConfig cpu = load_study_config("cpu");
  EXPECT_EQ(cpu.spaces.size(), 7u);
  EXPECT_EQ(cpu.tasks.size(), 2u);
  EXPECT_EQ(cpu.eval_epochs("pick_place").back(), cpu.epochs_for("pick_place"));
  // The cpu study is the paper's: the policy sees through the camera.
  EXPECT_EQ(cpu.policy_config().obs, policy::ObsMode::image);
  EXPECT_GT(cpu.policy_config().steps_per_epoch, 0);  // counted in gradient steps
  // Its checkpoints are chosen on validation seeds, apart from the test seeds.
  EXPECT_TRUE(cpu.validated());
  EXPECT_TRUE(cpu.validation_seed >= cpu.eval_seed + cpu.rollouts ||
              cpu.eval_seed >= cpu.validation_seed + cpu.validation_rollouts);
  EXPECT_FALSE(StudyConfig{}.validated());  // a study from before the keys reads as it was
  EXPECT_EQ(load_study_config("cpu-privileged").policy_config().obs, policy::ObsMode::privileged);
  EXPECT_EQ(load_study_config("cpu-visible").policy_config().obs, policy::ObsMode::visible);
  // pick_place toward the paper's budget: its 282 demonstrations, 3x the cpu
  // study's steps, the validation curve every 4 000, the cpu study's policy.
  const StudyConfig budget = load_study_config("pick_place-282");
  EXPECT_EQ(budget.demos_for("pick_place"), 282);
  EXPECT_EQ(budget.epochs_for("pick_place") * budget.policy_config().steps_per_epoch,
            3 * cpu.epochs_for("pick_place") * cpu.policy_config().steps_per_epoch);
  EXPECT_EQ(budget.eval_epochs("pick_place").front() * budget.policy_config().steps_per_epoch, 4000);
  EXPECT_TRUE(budget.validated());
  EXPECT_EQ(policy::to_yaml(budget.policy_config()), policy::to_yaml(cpu.policy_config()));
  const StudyConfig demo = load_study_config("demo");
  EXPECT_EQ(demo.policy_config().obs, policy::ObsMode::visible);  // image training does not fit its 15 minutes
  EXPECT_EQ(demo.rollouts, 20);
  for (const char* space : {"L_E", "E_E", "C"}) {
    EXPECT_NE(std::find(demo.spaces.begin(), demo.spaces.end(), space), demo.spaces.end()) << space;
  }
}

TEST(StudyConfig, EvalEpochsAreEveryKAndTheLast) {
  StudyConfig c = parse_study_config("epochs: 25\neval_every: 10\n", "t");
  EXPECT_EQ(c.eval_epochs("pick_place"), (std::vector<int>{10, 20, 25}));
  c = parse_study_config("epochs: {pick_place: 20, microwave: 5}\neval_every: 10\n", "t");
  EXPECT_EQ(c.demos_for("microwave"), 100);  // one number for every task
  EXPECT_EQ(c.eval_epochs("pick_place"), (std::vector<int>{10, 20}));
  EXPECT_EQ(c.eval_epochs("microwave"), (std::vector<int>{5}));
}

TEST(StudyConfig, DemonstrationsPerTask) {
  const StudyConfig paper = load_study_config("paper");  // the paper's counts
  EXPECT_EQ(paper.demos_for("pick_place"), 282);
  EXPECT_EQ(paper.demos_for("microwave"), 151);
  const StudyConfig c = parse_study_config("demos: 30\n", "t");
  EXPECT_EQ(c.demos_for("pick_place"), 30);
  EXPECT_EQ(c.demos_for("microwave"), 30);
  EXPECT_NE(to_yaml(c).find("demos: 30\n"), std::string::npos);  // written as one number when all agree
  EXPECT_NE(error_of("demos: {pick_place: 3}\n").find("demos has no entry for task microwave"), std::string::npos);
  EXPECT_NE(error_of("demos: {pick_place: 3, microwave: 0}\n").find("demos for microwave must be at least 1"),
            std::string::npos);
}

TEST(StudyConfig, BadValuesNameTheProblem) {
  EXPECT_NE(error_of("tasks: [pick_place\n").find("YAML syntax error at line"), std::string::npos);
  EXPECT_NE(error_of("colour: red\n").find("unknown key 'colour'"), std::string::npos);
  EXPECT_NE(error_of("demos: many\n").find("demos must be an integer"), std::string::npos);
  EXPECT_NE(error_of("rollouts: 0\n").find("rollouts must be at least 1"), std::string::npos);
  EXPECT_NE(error_of("validation_rollouts: -1\n").find("validation_rollouts must be at least 0"), std::string::npos);
  // The seeds that choose a checkpoint are never the seeds that report it.
  EXPECT_NE(error_of("rollouts: 50\neval_seed: 1000\nvalidation_rollouts: 20\nvalidation_seed: 1040\n")
                .find("the validation seeds [1040, 1060) overlap the test seeds [1000, 1050)"),
            std::string::npos);
  EXPECT_EQ(error_of("rollouts: 50\neval_seed: 1000\nvalidation_rollouts: 20\nvalidation_seed: 1050\n"), "");
  EXPECT_NE(error_of("tasks: [microwave]\nepochs: {pick_place: 3}\n").find("epochs has no entry for task microwave"),
            std::string::npos);
  EXPECT_NE(error_of("overrides: [epochs=3]\n").find("set epochs, eval_every and workers as study keys"),
            std::string::npos);
  EXPECT_NE(error_of("overrides: [obs=video]\n").find("obs must be image or privileged or visible or state"), std::string::npos);
  // A key that is not a plain name was a yaml-cpp "bad conversion" (seen while writing fuzz_config).
  EXPECT_NE(error_of("[a]: 1\n").find("keys must be plain names"), std::string::npos);
  EXPECT_THROW(policy::parse_config("{x: 1}: 2\n", "p.yaml"), std::invalid_argument);
  // Found by fuzz_config in CI: n_groups 0 divided by zero while checking down_dims.
  try {
    policy::parse_config("n_groups: 0\n", "p.yaml");
    ADD_FAILURE() << "n_groups: 0 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("n_groups must be at least 1"), std::string::npos) << e.what();
  }
}

// The cells of seeded spaces get further training runs, after every first run.
TEST(StudyConfig, SeededSpacesGetFurtherTrainingRuns) {
  StudyConfig c = parse_study_config("tasks: [pick_place]\nspaces: [L_E, C, E_E]\ntraining_seeds: 3\n"
                                     "seeded_spaces: [C, best]\nvalidation_rollouts: 10\n", "t.yaml");
  const std::vector<Cell> cells = c.cell_list();
  ASSERT_EQ(cells.size(), 5u);
  EXPECT_EQ(cells[2].space, "E_E");
  EXPECT_EQ(cells[3], (Cell{"pick_place", "C", "ego", 1}));
  EXPECT_EQ(cells[4], (Cell{"pick_place", "C", "ego", 2}));
  EXPECT_TRUE(c.seeds_best());
  EXPECT_EQ(c.further_runs(cells[0]).size(), 2u);
  EXPECT_EQ(to_yaml(parse_study_config(to_yaml(c), "round trip")), to_yaml(c));
  EXPECT_NE(error_of("seeded_spaces: [best]\n").find("'best' is chosen on the validation seeds"), std::string::npos);
  EXPECT_NE(error_of("spaces: [L_E]\nseeded_spaces: [C]\n").find("'C' is not a space of this study's cells"),
            std::string::npos);
  EXPECT_NE(error_of("training_seeds: 0\n").find("training_seeds must be at least 1"), std::string::npos);
  EXPECT_EQ(StudyConfig{}.cell_list().size(), 14u);  // trained once each unless asked
}

// The ablations besides the held viewpoint, by name, each where it applies.
TEST(StudyConfig, AblationsAreNamedAndMustApplyToTheStudysPolicies) {
  const StudyConfig c = parse_study_config("ablations: [black_image, other_image, expert_viewpoint]\n", "t.yaml");
  ASSERT_EQ(c.ablations.size(), 3u);
  EXPECT_EQ(study_ablation("black_image").image, eval::ImageContent::black);
  EXPECT_EQ(study_ablation("expert_viewpoint").viewpoint.mode, eval::ViewpointMode::expert);
  EXPECT_EQ(study_ablation_name(study_ablation("other_image")), "other_image");
  EXPECT_EQ(study_ablation_name({{eval::ViewpointMode::hold, 2}, eval::ImageContent::seen}), "hold-after-2s");
  EXPECT_EQ(to_yaml(parse_study_config(to_yaml(c), "round trip")), to_yaml(c));
  EXPECT_NE(error_of("ablations: [noise]\n").find("'noise' is not an ablation; the ablations are black_image, other_image, "
                                                  "expert_viewpoint"),
            std::string::npos);
  EXPECT_NE(error_of("ablations: [black_image, black_image]\n").find("listed twice"), std::string::npos);
  EXPECT_NE(error_of("overrides: [obs=privileged]\nablations: [black_image]\n")
                .find("black_image changes the policy's image, and this study's policies observe privileged"),
            std::string::npos);
  EXPECT_NE(error_of("overrides: [obs=privileged]\nablations: [expert_viewpoint]\n").find("do not see through it"),
            std::string::npos);
  EXPECT_TRUE(parse_study_config("overrides: [obs=visible]\nablations: [expert_viewpoint]\n", "t.yaml").ablations.size() == 1);
}

TEST(StudyConfig, ExplicitCellsNameTheirCameraAndAreChecked) {
  const StudyConfig occlusion = load_study_config("occlusion");
  const std::vector<Cell> cells = occlusion.cell_list();
  ASSERT_EQ(cells.size(), 5u);
  EXPECT_EQ(cells[0], (Cell{"occluded_pick", "L_E", "ego"}));
  EXPECT_EQ(cells[2], (Cell{"occluded_pick", "M_E", "static:overview"}));
  EXPECT_EQ(occlusion.policy_config().obs, policy::ObsMode::image);
  // Without cells: every task with every space, through the ego camera.
  const StudyConfig smoke = load_study_config("smoke");
  ASSERT_EQ(smoke.cell_list().size(), 2u);
  EXPECT_EQ(smoke.cell_list()[1], (Cell{"pick_place", "C", "ego"}));
  EXPECT_EQ(to_yaml(smoke).find("cells"), std::string::npos);  // nothing written for the product
  // camera defaults to ego; a round trip writes it.
  const StudyConfig c = parse_study_config("tasks: [pick_place]\ncells: [{task: pick_place, space: L_E}]\n", "t");
  EXPECT_EQ(c.cell_list(), (std::vector<Cell>{{"pick_place", "L_E", "ego"}}));
  EXPECT_EQ(parse_study_config(to_yaml(c), "round trip").cells, c.cells);
  EXPECT_NE(error_of("tasks: [pick_place]\ncells: [{task: microwave, space: L_E}]\n").find("its task is not in tasks"),
            std::string::npos);
  EXPECT_NE(error_of("cells: [{task: pick_place, space: L_E, camera: fisheye}]\n").find("unknown camera 'fisheye'"),
            std::string::npos);
  EXPECT_NE(error_of("cells: [{task: pick_place, space: Q}]\n").find("unknown space 'Q'"), std::string::npos);
  EXPECT_NE(error_of("cells: [{task: pick_place, spaces: L_E}]\n").find("unknown key 'spaces'"), std::string::npos);
  EXPECT_NE(error_of("cells: [{task: pick_place}]\n").find("needs a task and a space"), std::string::npos);
  EXPECT_NE(error_of("cells: [{task: pick_place, space: C}, {task: pick_place, space: C, camera: ego}]\n")
                .find("listed twice"),
            std::string::npos);
  EXPECT_NE(error_of("cells: L_E\n").find("a list of {task, space, camera, rotation_frame} maps"), std::string::npos);
}

TEST(StudyConfig, OverridesApplyOrLeaveTheConfigAsItWas) {
  StudyConfig c = load_study_config("smoke");
  apply_study_override(c, "spaces=[L_E,E_E,C]");
  EXPECT_EQ(c.spaces.size(), 3u);
  const std::string before = to_yaml(c);
  EXPECT_THROW(apply_study_override(c, "spaces=[L_E,Q]"), std::invalid_argument);
  EXPECT_THROW(apply_study_override(c, "rollouts"), std::invalid_argument);
  EXPECT_EQ(to_yaml(c), before);
}

}  // namespace
}  // namespace lookat::study

namespace lookat::study {
namespace {

// The rotation-frame study: E_E in both frames beside L_E on each task, the
// cpu study's recipe and validation seeds, fresh test seeds, each cell's three
// runs together in the listed order (pick_place first), the frame in the
// cells' names and in the files only where it is not the default.
TEST(StudyConfig, TheRotationFrameStudyRunsEachCellsRunsTogether) {
  const StudyConfig c = load_study_config("rotation-frame");
  const StudyConfig cpu = load_study_config("cpu");
  EXPECT_EQ(policy::to_yaml(c.policy_config()), policy::to_yaml(cpu.policy_config()));
  EXPECT_EQ(c.epochs, cpu.epochs);
  EXPECT_EQ(c.validation_seed, cpu.validation_seed);
  EXPECT_EQ(c.rollouts, 100);
  for (const char* other : {"cpu", "pick_place-282", "occlusion", "cpu-privileged", "cpu-visible"}) {
    const StudyConfig o = load_study_config(other);
    EXPECT_TRUE(c.eval_seed >= o.eval_seed + o.rollouts || o.eval_seed >= c.eval_seed + c.rollouts) << other;
  }
  const std::vector<Cell> cells = c.cell_list();
  ASSERT_EQ(cells.size(), 6u * 3u + 4u);
  const Cell world{"pick_place", "E_E", "ego", 0, "world"};
  EXPECT_EQ(cells[0], world);
  EXPECT_EQ(cells[1].training_seed, 1);
  EXPECT_EQ(cells[1].rotation_frame, "world");
  EXPECT_EQ(cells[2].training_seed, 2);
  EXPECT_EQ(cells[3].rotation_frame, "arm_mount");
  for (int i = 0; i < 9; ++i) EXPECT_EQ(cells[i].task, "pick_place") << i;
  EXPECT_EQ(cells[9].task, "microwave");
  // The default order is unchanged: every first run, then the further runs.
  StudyConfig first_runs = c;
  first_runs.run_order = kFirstRunsOrder;
  EXPECT_EQ(first_runs.cell_list()[1].training_seed, 0);
  // Studies before the keys write what they wrote; this one writes its frames.
  EXPECT_EQ(to_yaml(cpu).find("run_order"), std::string::npos);
  EXPECT_EQ(to_json(cpu).find("rotation_frame"), std::string::npos);
  EXPECT_NE(to_yaml(c).find("rotation_frame: world"), std::string::npos);
  EXPECT_NE(to_json(c).find("\"rotation_frame\":\"world\""), std::string::npos);
  EXPECT_EQ(to_yaml(parse_study_config(to_yaml(c), "round trip")), to_yaml(c));
  EXPECT_NE(error_of("cells:\n  - {task: pick_place, space: E_E, rotation_frame: mount}\n").find("unknown rotation frame 'mount'"),
            std::string::npos);
  EXPECT_NE(error_of("run_order: random\n").find("run_order must be first_runs or cell_by_cell"), std::string::npos);
}

}  // namespace
}  // namespace lookat::study
