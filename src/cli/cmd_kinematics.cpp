#include <iostream>

#include "cli/commands.h"
#include "cli/json_lines.h"

namespace lookat::cli {

void add_fk_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "fk",
      "Forward kinematics as JSON lines: reads {\"q\":[17 numbers]} per line on stdin, writes\n"
      "{\"p_m\":[3],\"quat_m\":[4],\"p_v\":[3],\"quat_v\":[4]}: TCP and camera in the world frame, quaternions (w,x,y,z).");
  cmd->callback([&action] { action = [] { return run_fk_lines(std::cin, std::cout, std::cerr); }; });
}

void add_ik_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "ik",
      "End-Effector or Look-At IK as JSON lines. Reads per line\n"
      "  {\"mode\":\"lookat\"|\"ee\",\"q\":[17],\"p_m\":[3],\"quat_m\":[4],\"p_v\":[3],\"quat_v\":[4]}\n"
      "(quat_v only for ee), warm-starts from q (then restarts from other starts if that misses),\n"
      "writes {\"q\":[17],\"status\":..,\"iterations\":..,\"restarts\":..,\"time_us\":..,\n"
      "\"pos_err_m\":..,\"rot_err_rad\":..,\"cam_pos_err_m\":.., then \"cam_rot_err_rad\" (ee) or\n"
      "\"lookat_err_m\" and \"upright_err\" (lookat)}. Status: converged, not_converged or invalid_input;\n"
      "with --formulation tcp_constrained, tcp_unreachable, camera_unreachable or camera_at_target name the miss.");
  auto settings = std::make_shared<ik::Settings>();
  settings->restarts = ik::kInteractiveRestarts;
  cmd->add_option("--lookat-weight", settings->weights.lookat, "weight of the look-at term J_vo")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--upright-weight", settings->weights.upright, "weight of the upright term J_vs")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--max-evaluations", settings->max_evaluations, "objective evaluations per solve")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--restarts", settings->restarts,
                  "solves from other starts when the warm start misses the tolerances (0: none)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  auto formulation = std::make_shared<std::string>("weighted");
  cmd->add_option("--formulation", *formulation,
                  "weighted (the paper's sum of terms) or tcp_constrained (the TCP pose held as a constraint, the\n"
                  "camera's terms the objective)")
      ->capture_default_str()
      ->check(CLI::IsMember({"weighted", "tcp_constrained"}));
  auto offset = std::make_shared<std::vector<double>>();
  cmd->add_option("--lookat-offset", *offset, "visual target minus TCP, world frame: X Y Z (m)")->expected(3);
  cmd->callback([&action, settings, offset, formulation] {
    settings->formulation = ik::formulation_from_name(*formulation);
    if (offset->size() == 3) settings->lookat_offset = Eigen::Vector3d((*offset)[0], (*offset)[1], (*offset)[2]);
    action = [settings] { return run_ik_lines(std::cin, std::cout, std::cerr, *settings); };
  });
}

}  // namespace lookat::cli
