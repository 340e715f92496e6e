#include "cli/json_lines.h"

#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <string>

#include "geometry/rotation.h"

namespace lookat::cli {
namespace {

using nlohmann::json;
using robot::Config;
using robot::Mat3;
using robot::Vec3;

// A request error; the caller prefixes the line number.
struct BadRequest : std::runtime_error {
  using std::runtime_error::runtime_error;
};

void require_keys(const json& j, const std::set<std::string>& allowed, const std::set<std::string>& required) {
  if (!j.is_object()) throw BadRequest("expected a JSON object");
  for (const auto& [key, value] : j.items()) {
    if (!allowed.contains(key)) {
      std::string list;
      for (const auto& k : allowed) list += (list.empty() ? "" : ", ") + k;
      throw BadRequest("unknown key '" + key + "'; expected " + list);
    }
  }
  for (const auto& key : required) {
    if (!j.contains(key)) throw BadRequest("missing key '" + key + "'");
  }
}

template <int N>
Eigen::Matrix<double, N, 1> numbers(const json& j, const std::string& key) {
  const json& a = j.at(key);
  if (!a.is_array() || a.size() != N) {
    throw BadRequest("'" + key + "' must be an array of " + std::to_string(N) + " numbers" +
                     (a.is_array() ? ", got " + std::to_string(a.size()) : ""));
  }
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) {
    if (!a[i].is_number()) throw BadRequest("'" + key + "'[" + std::to_string(i) + "] is not a number");
    v[i] = a[i].get<double>();
    if (!std::isfinite(v[i])) throw BadRequest("'" + key + "'[" + std::to_string(i) + "] is not finite");
  }
  return v;
}

Mat3 rotation(const json& j, const std::string& key) {
  const geometry::Quat q = numbers<4>(j, key);
  if (q.norm() < 1e-9) throw BadRequest("'" + key + "' has zero length; give a quaternion (w, x, y, z)");
  return geometry::matrix_from_quat(q);
}

std::vector<double> to_vector(const auto& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

json fk_answer(const json& request) {
  require_keys(request, {"q"}, {"q"});
  const Config q = numbers<robot::kConfigDim>(request, "q");
  const robot::Kinematics k = robot::forward_kinematics(robot::default_model(), q);
  return {{"p_m", to_vector(k.tcp.p_world)},
          {"quat_m", to_vector(geometry::quat_from_matrix(k.tcp.R_world))},
          {"p_v", to_vector(k.camera.p_world)},
          {"quat_v", to_vector(geometry::quat_from_matrix(k.camera.R_world))}};
}

json ik_answer(const json& request, ik::Solver& solver) {
  if (!request.is_object() || !request.contains("mode") || !request["mode"].is_string()) {
    throw BadRequest("missing \"mode\": \"lookat\" or \"ee\"");
  }
  const std::string mode = request["mode"];
  ik::Result r;
  if (mode == "ee") {
    require_keys(request, {"mode", "q", "p_m", "quat_m", "p_v", "quat_v"}, {"q", "p_m", "quat_m", "p_v", "quat_v"});
    const ik::EeTarget target{numbers<3>(request, "p_m"), rotation(request, "quat_m"), numbers<3>(request, "p_v"),
                              rotation(request, "quat_v")};
    r = solver.solve(target, numbers<robot::kConfigDim>(request, "q"));
  } else if (mode == "lookat") {
    require_keys(request, {"mode", "q", "p_m", "quat_m", "p_v"}, {"q", "p_m", "quat_m", "p_v"});
    const ik::LookAtTarget target{numbers<3>(request, "p_m"), rotation(request, "quat_m"),
                                  numbers<3>(request, "p_v")};
    r = solver.solve(target, numbers<robot::kConfigDim>(request, "q"));
  } else {
    throw BadRequest("unknown mode '" + mode + "'; expected \"lookat\" or \"ee\"");
  }
  json answer = {{"q", to_vector(r.q)},
                 {"status", std::string(ik::status_name(r.status))},
                 {"iterations", r.iterations},
                 {"restarts", r.restarts},
                 {"time_us", std::round(r.time_us * 10) / 10},
                 {"pos_err_m", r.errors.pos_m},
                 {"rot_err_rad", r.errors.rot_m},
                 {"cam_pos_err_m", r.errors.pos_v}};
  if (mode == "ee") {
    answer["cam_rot_err_rad"] = r.errors.rot_v;
  } else {
    answer["lookat_err_m"] = r.errors.lookat;
    answer["upright_err"] = r.errors.upright;
  }
  return answer;
}

template <typename Answer>
int run_lines(std::istream& in, std::ostream& out, std::ostream& err, Answer&& answer) {
  std::string line;
  for (long number = 1; std::getline(in, line); ++number) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    try {
      const json request = json::parse(line);
      out << answer(request).dump() << std::endl;  // flushed: callers may be waiting on it
    } catch (const json::exception& e) {
      err << "lookat: error: line " << number << ": not valid JSON (" << e.what() << ")\n";
      return 1;
    } catch (const BadRequest& e) {
      err << "lookat: error: line " << number << ": " << e.what() << "\n";
      return 1;
    }
  }
  return 0;
}

}  // namespace

int run_fk_lines(std::istream& in, std::ostream& out, std::ostream& err) {
  return run_lines(in, out, err, [](const json& request) { return fk_answer(request); });
}

int run_ik_lines(std::istream& in, std::ostream& out, std::ostream& err, const ik::Settings& settings) {
  ik::Solver solver(robot::default_model(), settings);
  return run_lines(in, out, err, [&solver](const json& request) { return ik_answer(request, solver); });
}

}  // namespace lookat::cli
