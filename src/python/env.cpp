// Python bindings of env/: a task as an environment, stepped with actions of a
// state-action space (lookat.make_env wraps it in the Gymnasium API).
// Observations are dicts in LeRobot's gym_aloha convention (python/observation.cpp).
#include <pybind11/stl.h>

#include <cmath>

#include "env/vector_env.h"
#include "observation/mode.h"
#include "python/bindings.h"

namespace lookat::python {
namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

struct VectorEnvHandle {
  std::shared_ptr<Robot> robot;
  std::unique_ptr<env::VectorEnv> env;
};

env::EnvOptions env_options(const std::string& task, const std::string& space, const std::string& obs,
                            const std::string& camera, int image_size, int frame_stride, int max_steps,
                            std::shared_ptr<Robot>& robot) {
  if (!robot) robot = std::make_shared<Robot>(Robot{robot::default_model()});
  env::EnvOptions o;
  o.task = task;
  o.model = &robot->model;
  o.space = &spaces::by_name(space);
  o.obs = observation::parse_obs_mode(obs);
  o.camera = sim::parse_view(camera);
  o.image_size = image_size;
  o.frame_stride = frame_stride;
  o.max_steps = max_steps;
  return o;
}


// (observation, reward, terminated, truncated, info) of one environment, or of
// several with a leading axis of num_envs.
py::tuple answer(const std::vector<env::EnvStep>& steps, const env::EnvOptions& o, bool batched) {
  const long n = static_cast<long>(steps.size());
  const auto at = [&steps](long i) -> const env::EnvStep& { return steps[static_cast<size_t>(i)]; };
  std::vector<const observation::Observation*> observations;
  for (const env::EnvStep& s : steps) observations.push_back(&s.observation);
  const long extra_dim = steps.front().observation.state.size() - o.space->dim;
  const py::dict obs = observation_dict(
      observations, layout_of(*o.space, o.obs, o.camera, o.image_size, o.image_size, extra_dim), batched);
  const auto flags = [&](auto field) {
    return rows<bool>(n, {}, batched, [&](long i, bool* out) { *out = field(at(i)); });
  };
  const auto numbers = [&](auto field) {
    return rows<double>(n, {}, batched, [&](long i, double* out) { *out = field(at(i)); });
  };
  py::dict info;
  info["qpos"] = rows<double>(n, {robot::kConfigDim}, batched, [&](long i, double* out) {
    std::copy_n(at(i).qpos.data(), robot::kConfigDim, out);
  });
  if (batched) {
    info["is_success"] = flags([](const env::EnvStep& s) { return s.success; });
    info["steps"] = rows<long>(n, {}, true, [&](long i, long* out) { *out = at(i).steps; });
    info["ik_converged"] = flags([](const env::EnvStep& s) { return s.ik_converged; });
    info["target_in_view"] = flags([](const env::EnvStep& s) { return s.target_in_view; });
    info["target_visible_fraction"] = numbers([](const env::EnvStep& s) { return s.target_visible_fraction; });
    return py::make_tuple(obs, numbers([](const env::EnvStep& s) { return s.reward; }),
                          flags([](const env::EnvStep& s) { return s.terminated; }),
                          flags([](const env::EnvStep& s) { return s.truncated; }), info);
  }
  const env::EnvStep& s = steps.front();
  info["is_success"] = s.success;
  info["steps"] = s.steps;
  info["ik_converged"] = s.ik_converged;
  info["target_in_view"] = std::isnan(s.target_visible_fraction) ? py::object(py::none()) : py::bool_(s.target_in_view);
  // None, not NaN, where nothing was measured: equal to itself, as Gymnasium's determinism checks need.
  info["target_visible_fraction"] =
      std::isnan(s.target_visible_fraction) ? py::object(py::none()) : py::float_(s.target_visible_fraction);
  return py::make_tuple(obs, s.reward, s.terminated, s.truncated, info);
}

// What one environment answers to `call` (reset, step, step_command), run with the GIL released.
template <typename Call>
py::tuple answer_released(const EnvHandle& h, const Call& call) {
  env::EnvStep s;
  {
    py::gil_scoped_release release;
    s = call(*h.env);
  }
  return answer({s}, h.env->options(), false);
}

py::array_t<std::uint8_t> image_array(const sim::Image& image) {
  py::array_t<std::uint8_t> a({image.height, image.width, 3});
  std::copy(image.rgb.begin(), image.rgb.end(), a.mutable_data());
  return a;
}

// What both environments say of themselves.
template <typename Class, typename EnvOf>
void describe(Class& c, const EnvOf& env_of) {
  using H = typename Class::type;
  c.def_property_readonly("task", [env_of](const H& h) { return env_of(h).options().task; })
      .def_property_readonly("space", [env_of](const H& h) { return std::string(env_of(h).options().space->name); },
                             "The state-action space of the actions and of agent_pos (lookat.spaces).")
      .def_property_readonly("obs", [env_of](const H& h) { return observation::name_of(env_of(h).options().obs); })
      .def_property_readonly("camera", [env_of](const H& h) { return sim::view_name(env_of(h).options().camera); },
                             "The camera the observations see through (a key of obs['pixels']).")
      .def_property_readonly("image_size", [env_of](const H& h) { return env_of(h).options().image_size; })
      .def_property_readonly("frame_stride", [env_of](const H& h) { return env_of(h).options().frame_stride; },
                             "Control steps per action.")
      .def_property_readonly("action_dim", [env_of](const H& h) { return env_of(h).action_dim(); })
      .def_property_readonly("agent_dim", [env_of](const H& h) { return env_of(h).options().space->dim; })
      .def_property_readonly("state_dim", [env_of](const H& h) { return env_of(h).state_dim(); },
                             "agent_pos and environment_state (or visible) together, as lookat's policies see them.")
      .def_property_readonly("state_labels", [env_of](const H& h) { return env_of(h).state_labels(); })
      .def_property_readonly("max_steps", [env_of](const H& h) { return env_of(h).max_steps(); },
                             "Control steps before an episode is truncated (max_steps, or the task's episode limit).")
      .def_property_readonly("action_bounds", [env_of](const H& h) {
             const spaces::Bounds b = env_of(h).action_bounds();
             return py::make_tuple(b.lower, b.upper);
           }, "(lower, upper): every reachable action lies within them.")
      .def_property_readonly("control_hz", [](const H&) { return sim::kControlHz; });
}

}  // namespace

void bind_env(py::module_& m) {
  m.attr("MAX_SEED") = sim::kMaxSeed;  // the largest seed a world takes (2**53 - 1: exact in a float64)
  m.def("task_names", &sim::task_names, "The tasks a world can hold, in registration order (the Gymnasium ids' list).");
  py::class_<EnvHandle> core(m, "EnvCore", R"(A task as an environment (use lookat.make_env, which adds the Gymnasium API).

reset(seed) and step(action) return (observation, reward, terminated, truncated, info). observation:
{"agent_pos": float64 (space dim,), "pixels": {camera: uint8 (H, W, 3)} in image mode,
"environment_state": float64 in privileged mode, "visible": float64 in visible mode}. info: is_success,
steps, ik_converged, target_in_view and target_visible_fraction (None without a camera; NaN in a vector env's arrays),
qpos (17).)");
  core.def(py::init([](const std::string& task, const std::string& space, const std::string& obs,
                       const std::string& camera, int image_size, int frame_stride, int max_steps,
                       std::shared_ptr<Robot> robot) {
             const env::EnvOptions o = env_options(task, space, obs, camera, image_size, frame_stride, max_steps, robot);
             return EnvHandle{robot, std::make_unique<env::Env>(o)};
           }),
           py::arg("task"), py::arg("space") = "L_E", py::arg("obs") = "image", py::arg("camera") = "ego",
           py::arg("image_size") = 96, py::arg("frame_stride") = 1, py::arg("max_steps") = 0,
           py::arg("robot") = nullptr)
      .def("reset", [](EnvHandle& h, std::uint64_t seed) {
             return answer_released(h, [&](env::Env& e) { return e.reset(seed); });
           }, py::arg("seed"), "Starts the episode of this seed (the same seed, the same episode).")
      .def("step", [](EnvHandle& h, const Array& action) {
             const Eigen::VectorXd a = vector_from(action, h.env->action_dim(), "action");
             return answer_released(h, [&](env::Env& e) { return e.step(a); });
           }, py::arg("action"), "One action in the space, reached through its IK over frame_stride control steps.")
      .def("step_command", [](EnvHandle& h, const Array& command) {
             const robot::Config c = config_from(command, "command");
             return answer_released(h, [&](env::Env& e) { return e.step_command(c); });
           }, py::arg("command"), R"(One control step commanding a configuration (17 numbers, no IK), as lookat.Expert
and teleoperation do; it goes on after success (a demonstration's tail) until max_steps.)")
      .def("render", [](EnvHandle& h, const std::string& camera, int width, int height) {
             sim::Image image;
             {
               py::gil_scoped_release release;
               image = h.env->render(sim::parse_view(camera), width, height);
             }
             return image_array(image);
           }, py::arg("camera") = "static:overview", py::arg("width") = 256, py::arg("height") = 256,
           "An RGB picture (uint8, H x W x 3) from a camera of the scene.")
      .def("__repr__", [](const EnvHandle& h) {
        const env::EnvOptions& o = h.env->options();
        return "lookat.EnvCore(task='" + o.task + "', space='" + std::string(o.space->name) + "', obs='" +
               observation::name_of(o.obs) + "', camera='" + sim::view_name(o.camera) +
               "', image_size=" + std::to_string(o.image_size) + ")";
      });
  describe(core, [](const EnvHandle& h) -> const env::Env& { return *h.env; });

  py::class_<VectorEnvHandle> vector(m, "VectorEnvCore", R"(num_envs environments of one task stepped together on
worker threads (use lookat.make_vec_env). reset(seeds) and step(actions (num_envs, dim)) answer EnvCore's
observation and info with a leading axis of num_envs; an environment whose episode ended is reset at the next
step (its action ignored) with its seed + num_envs, and that step answers its new first observation.)");
  vector.def(py::init([](const std::string& task, int num_envs, const std::string& space, const std::string& obs,
                         const std::string& camera, int image_size, int frame_stride, int max_steps, int threads,
                         std::shared_ptr<Robot> robot) {
               const env::EnvOptions o = env_options(task, space, obs, camera, image_size, frame_stride, max_steps, robot);
               return VectorEnvHandle{robot, std::make_unique<env::VectorEnv>(o, num_envs, threads)};
             }),
             py::arg("task"), py::arg("num_envs"), py::arg("space") = "L_E", py::arg("obs") = "image",
             py::arg("camera") = "ego", py::arg("image_size") = 96, py::arg("frame_stride") = 1,
             py::arg("max_steps") = 0, py::arg("threads") = 0, py::arg("robot") = nullptr)
      .def("reset", [](VectorEnvHandle& h, const std::vector<std::uint64_t>& seeds) {
             std::vector<env::EnvStep> steps;
             {
               py::gil_scoped_release release;
               steps = h.env->reset(seeds);
             }
             return answer(steps, h.env->env(0).options(), true);
           }, py::arg("seeds"), "Resets environment i to seeds[i].")
      .def("step", [](VectorEnvHandle& h, const Array& actions) {
             const int n = h.env->num_envs(), dim = h.env->env(0).action_dim();
             if (actions.ndim() != 2 || actions.shape(0) != n || actions.shape(1) != dim) {
               throw py::value_error("actions must be a float64 array of shape (" + std::to_string(n) + ", " +
                                     std::to_string(dim) + ")");
             }
             require_finite(Eigen::Map<const Eigen::VectorXd>(actions.data(), actions.size()), "actions");
             std::vector<Eigen::VectorXd> rows;
             for (int i = 0; i < n; ++i) rows.emplace_back(Eigen::Map<const Eigen::VectorXd>(actions.data(i, 0), dim));
             std::vector<env::EnvStep> steps;
             {
               py::gil_scoped_release release;
               steps = h.env->step(rows);
             }
             return answer(steps, h.env->env(0).options(), true);
           }, py::arg("actions"), "One action per environment, on the worker threads.")
      .def_property_readonly("num_envs", [](const VectorEnvHandle& h) { return h.env->num_envs(); })
      .def_property_readonly("seeds", [](const VectorEnvHandle& h) { return h.env->seeds(); },
                             "Each environment's current episode's seed.")
      .def("__repr__", [](const VectorEnvHandle& h) {
        const env::EnvOptions& o = h.env->env(0).options();
        return "lookat.VectorEnvCore(task='" + o.task + "', num_envs=" + std::to_string(h.env->num_envs()) +
               ", space='" + std::string(o.space->name) + "', obs='" + observation::name_of(o.obs) + "')";
      });
  describe(vector, [](const VectorEnvHandle& h) -> const env::Env& { return h.env->env(0); });
}

}  // namespace lookat::python
