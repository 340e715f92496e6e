// Python bindings of env/: a task as an environment, stepped with actions of a
// state-action space (lookat.make_env wraps it in the Gymnasium API).
#include <pybind11/stl.h>

#include <cmath>

#include "env/env.h"
#include "env/vector_env.h"
#include "observation/mode.h"
#include "python/bindings.h"

namespace lookat::python {
namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

struct EnvHandle {
  std::shared_ptr<Robot> robot;  // the Env keeps a reference to its model
  std::unique_ptr<env::Env> env;
};

struct VectorEnvHandle {
  std::shared_ptr<Robot> robot;
  std::unique_ptr<env::VectorEnv> env;
  int image_size = 0;
};

env::EnvOptions env_options(const std::string& task, const std::string& space, const std::string& obs,
                            const std::string& camera, int image_size, int frame_stride, int max_steps,
                            std::shared_ptr<Robot>& robot);

observation::ObsMode parse_obs(const std::string& name) {
  for (const auto& [text, mode] : observation::kObsModeNames) {
    if (name == text) return mode;
  }
  throw py::value_error("obs must be image, privileged or visible, got '" + name + "'");
}

py::array_t<std::uint8_t> image_array(const std::vector<std::uint8_t>& rgb, int height, int width) {
  py::array_t<std::uint8_t> a({height, width, 3});
  std::copy(rgb.begin(), rgb.end(), a.mutable_data());
  return a;
}

// (observation dict, reward, terminated, truncated, info dict)
py::tuple step_tuple(const EnvHandle& h, const env::EnvStep& s) {
  py::dict obs;
  obs["state"] = s.observation.state;
  if (!s.observation.rgb.empty()) {
    const int size = h.env->options().image_size;
    obs["image"] = image_array(s.observation.rgb, size, size);
  }
  py::dict info;
  info["is_success"] = s.success;
  info["steps"] = s.steps;
  info["ik_converged"] = s.ik_converged;
  info["target_in_view"] = std::isnan(s.target_visible_fraction) ? py::object(py::none()) : py::bool_(s.target_in_view);
  info["target_visible_fraction"] = s.target_visible_fraction;
  return py::make_tuple(obs, s.reward, s.terminated, s.truncated, info);
}


env::EnvOptions env_options(const std::string& task, const std::string& space, const std::string& obs,
                            const std::string& camera, int image_size, int frame_stride, int max_steps,
                            std::shared_ptr<Robot>& robot) {
  if (!robot) robot = std::make_shared<Robot>(Robot{robot::default_model()});
  env::EnvOptions o;
  o.task = task;
  o.model = &robot->model;
  o.space = &spaces::by_name(space);
  o.obs = parse_obs(obs);
  o.camera = sim::parse_view(camera);
  o.image_size = image_size;
  o.frame_stride = frame_stride;
  o.max_steps = max_steps;
  return o;
}

// The answers of all environments as arrays with a leading axis of num_envs.
py::tuple batched_tuple(const std::vector<env::EnvStep>& steps, int image_size) {
  const long n = static_cast<long>(steps.size());
  const long state_dim = steps.front().observation.state.size();
  py::array_t<double> states({n, state_dim});
  py::array_t<double> rewards(n), fractions(n);
  py::array_t<bool> terminated(n), truncated(n), success(n), in_view(n), converged(n);
  py::array_t<long> step_counts(n);
  const bool images = !steps.front().observation.rgb.empty();
  py::array_t<std::uint8_t> rgb = images ? py::array_t<std::uint8_t>({n, static_cast<long>(image_size),
                                                                      static_cast<long>(image_size), 3L})
                                         : py::array_t<std::uint8_t>();
  for (long i = 0; i < n; ++i) {
    const env::EnvStep& s = steps[static_cast<size_t>(i)];
    std::copy(s.observation.state.data(), s.observation.state.data() + state_dim, states.mutable_data(i, 0));
    if (images) std::copy(s.observation.rgb.begin(), s.observation.rgb.end(), rgb.mutable_data(i, 0, 0, 0));
    rewards.mutable_at(i) = s.reward;
    terminated.mutable_at(i) = s.terminated;
    truncated.mutable_at(i) = s.truncated;
    success.mutable_at(i) = s.success;
    in_view.mutable_at(i) = s.target_in_view;
    fractions.mutable_at(i) = s.target_visible_fraction;
    converged.mutable_at(i) = s.ik_converged;
    step_counts.mutable_at(i) = s.steps;
  }
  py::dict obs;
  obs["state"] = states;
  if (images) obs["image"] = rgb;
  py::dict info;
  info["is_success"] = success;
  info["steps"] = step_counts;
  info["ik_converged"] = converged;
  info["target_in_view"] = in_view;
  info["target_visible_fraction"] = fractions;
  return py::make_tuple(obs, rewards, terminated, truncated, info);
}

}  // namespace

void bind_env(py::module_& m) {
  py::class_<EnvHandle>(m, "EnvCore", R"(A task as an environment (use lookat.make_env, which adds the Gymnasium API).

reset(seed) and step(action) return (observation, reward, terminated, truncated, info): observation is
{"state": float64 (state_dim,), "image": uint8 (H, W, 3) in image mode}; info holds is_success, steps,
ik_converged, target_in_view (None without a camera) and target_visible_fraction.)")
      .def(py::init([](const std::string& task, const std::string& space, const std::string& obs,
                       const std::string& camera, int image_size, int frame_stride, int max_steps,
                       std::shared_ptr<Robot> robot) {
             const env::EnvOptions o = env_options(task, space, obs, camera, image_size, frame_stride, max_steps, robot);
             return EnvHandle{robot, std::make_unique<env::Env>(o)};
           }),
           py::arg("task"), py::arg("space") = "L_E", py::arg("obs") = "image", py::arg("camera") = "ego",
           py::arg("image_size") = 96, py::arg("frame_stride") = 1, py::arg("max_steps") = 0,
           py::arg("robot") = nullptr)
      .def("reset", [](EnvHandle& h, std::uint64_t seed) {
             env::EnvStep s;
             {
               py::gil_scoped_release release;
               s = h.env->reset(seed);
             }
             return step_tuple(h, s);
           }, py::arg("seed"), "Starts the episode of this seed (the same seed, the same episode).")
      .def("step", [](EnvHandle& h, const Array& action) {
             const Eigen::VectorXd a = vector_from(action, h.env->action_dim(), "action");
             env::EnvStep s;
             {
               py::gil_scoped_release release;
               s = h.env->step(a);
             }
             return step_tuple(h, s);
           }, py::arg("action"), "One action in the space, reached over frame_stride control steps.")
      .def("render", [](EnvHandle& h, const std::string& camera, int width, int height) {
             sim::Image image;
             {
               py::gil_scoped_release release;
               image = h.env->render(sim::parse_view(camera), width, height);
             }
             return image_array(image.rgb, image.height, image.width);
           }, py::arg("camera") = "static:overview", py::arg("width") = 256, py::arg("height") = 256,
           "An RGB picture (uint8, H x W x 3) from a camera of the scene.")
      .def_property_readonly("action_dim", [](const EnvHandle& h) { return h.env->action_dim(); })
      .def_property_readonly("state_dim", [](const EnvHandle& h) { return h.env->state_dim(); })
      .def_property_readonly("state_labels", [](const EnvHandle& h) { return h.env->state_labels(); })
      .def_property_readonly("max_steps", [](const EnvHandle& h) { return h.env->max_steps(); },
                             "Control steps before an episode is truncated.")
      .def_property_readonly("action_bounds", [](const EnvHandle& h) {
             const spaces::Bounds b = h.env->action_bounds();
             return py::make_tuple(b.lower, b.upper);
           }, "(lower, upper): every reachable action lies within them.")
      .def_property_readonly("image_size", [](const EnvHandle& h) { return h.env->options().image_size; })
      .def_property_readonly("control_hz", [](const EnvHandle&) { return sim::kControlHz; })
      .def("__repr__", [](const EnvHandle& h) {
        const env::EnvOptions& o = h.env->options();
        return "lookat.EnvCore(task='" + o.task + "', space='" + std::string(o.space->name) + "', camera='" +
               sim::view_name(o.camera) + "', image_size=" + std::to_string(o.image_size) + ")";
      });

  py::class_<VectorEnvHandle>(m, "VectorEnvCore", R"(num_envs environments of one task stepped together on worker
threads (use lookat.make_vec_env). reset(seeds) and step(actions (num_envs, dim)) return arrays with a leading
axis of num_envs; an environment whose episode ended is reset at the next step (its action ignored) with its
seed + num_envs, and that step answers its new first observation.)")
      .def(py::init([](const std::string& task, int num_envs, const std::string& space, const std::string& obs,
                       const std::string& camera, int image_size, int frame_stride, int max_steps, int threads,
                       std::shared_ptr<Robot> robot) {
             const env::EnvOptions o = env_options(task, space, obs, camera, image_size, frame_stride, max_steps, robot);
             return VectorEnvHandle{robot, std::make_unique<env::VectorEnv>(o, num_envs, threads), image_size};
           }),
           py::arg("task"), py::arg("num_envs"), py::arg("space") = "L_E", py::arg("obs") = "image",
           py::arg("camera") = "ego", py::arg("image_size") = 96, py::arg("frame_stride") = 1, py::arg("max_steps") = 0,
           py::arg("threads") = 0, py::arg("robot") = nullptr)
      .def("reset", [](VectorEnvHandle& h, const std::vector<std::uint64_t>& seeds) {
             std::vector<env::EnvStep> steps;
             {
               py::gil_scoped_release release;
               steps = h.env->reset(seeds);
             }
             return batched_tuple(steps, h.image_size);
           }, py::arg("seeds"), "Resets environment i to seeds[i].")
      .def("step", [](VectorEnvHandle& h, const py::array_t<double, py::array::c_style | py::array::forcecast>& actions) {
             const int n = h.env->num_envs(), dim = h.env->env(0).action_dim();
             if (actions.ndim() != 2 || actions.shape(0) != n || actions.shape(1) != dim) {
               throw py::value_error("actions must be a float64 array of shape (" + std::to_string(n) + ", " +
                                     std::to_string(dim) + ")");
             }
             std::vector<Eigen::VectorXd> rows;
             for (int i = 0; i < n; ++i) rows.emplace_back(Eigen::Map<const Eigen::VectorXd>(actions.data(i, 0), dim));
             std::vector<env::EnvStep> steps;
             {
               py::gil_scoped_release release;
               steps = h.env->step(rows);
             }
             return batched_tuple(steps, h.image_size);
           }, py::arg("actions"), "One action per environment, on the worker threads.")
      .def_property_readonly("num_envs", [](const VectorEnvHandle& h) { return h.env->num_envs(); })
      .def_property_readonly("seeds", [](const VectorEnvHandle& h) { return h.env->seeds(); },
                             "Each environment's current episode's seed.")
      .def_property_readonly("action_dim", [](const VectorEnvHandle& h) { return h.env->env(0).action_dim(); })
      .def_property_readonly("state_dim", [](const VectorEnvHandle& h) { return h.env->env(0).state_dim(); })
      .def_property_readonly("action_bounds", [](const VectorEnvHandle& h) {
             const spaces::Bounds b = h.env->env(0).action_bounds();
             return py::make_tuple(b.lower, b.upper);
           })
      .def("__repr__", [](const VectorEnvHandle& h) {
        return "lookat.VectorEnvCore(num_envs=" + std::to_string(h.env->num_envs()) + ")";
      });
}

}  // namespace lookat::python
