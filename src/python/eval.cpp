// Python bindings of eval/: closed-loop rollouts of a loaded policy (the code
// path of lookat eval: the same seeds give the same outcome and steps) or of
// any Python callable, on worker threads (lookat.evaluate wraps them).
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <cmath>

#include "eval/rollouts.h"
#include "policy/policy.h"
#include "python/bindings.h"

namespace lookat::python {

ObsLayout layout_of(const policy::Policy& net);  // python/policy.cpp

namespace {

py::dict run(const eval::Actor& actor, const robot::RobotModel& model, const std::vector<std::uint64_t>& seeds,
             int workers, const std::string& viewpoint) {
  const eval::Viewpoint vp = eval::parse_viewpoint(viewpoint);
  std::vector<eval::Rollout> rollouts;
  {
    py::gil_scoped_release release;
    eval::run_rollouts(
        actor, model, seeds, workers, vp, nullptr,
        [&](const eval::Rollout& r, eval::Recording&) { rollouts.push_back(r); }, [] { return false; });
  }
  std::sort(rollouts.begin(), rollouts.end(), [](const auto& a, const auto& b) { return a.seed < b.seed; });
  const eval::Outcome o = eval::outcome_of(rollouts);
  py::list records;
  for (const eval::Rollout& r : rollouts) {
    py::dict d;
    d["seed"] = r.seed;
    d["success"] = r.success;
    d["steps"] = r.steps;
    d["ik_failures"] = r.ik_failures;
    d["target_in_view"] = std::isnan(r.target_in_view) ? py::object(py::none()) : py::float_(r.target_in_view);
    records.append(d);
  }
  py::dict s;
  s["task"] = actor.task;
  s["space"] = std::string(actor.space->name);
  s["episodes"] = o.episodes;
  s["success_rate"] = o.success_rate;
  s["success_ci95"] = py::make_tuple(o.success_ci95.first, o.success_ci95.second);
  s["paper_episode_limit"] = eval::kPaperEpisodeLimit;
  s["success_rate_within_paper_limit"] = o.success_rate_paper_limit;
  s["duration_mean_steps"] = o.successes ? py::object(py::float_(o.duration_mean_steps)) : py::object(py::none());
  s["duration_std_steps"] = o.successes ? py::object(py::float_(o.duration_std_steps)) : py::object(py::none());
  s["visible_fraction"] = std::isnan(o.visible_fraction) ? py::object(py::none()) : py::float_(o.visible_fraction);
  s["viewpoint"] = eval::to_string(vp);
  s["rollouts"] = records;
  return s;
}

const robot::RobotModel& model_or_default(const std::shared_ptr<Robot>& robot) {
  static const robot::RobotModel standard = robot::default_model();
  return robot ? robot->model : standard;
}

}  // namespace

void bind_eval(py::module_& m) {
  m.def("evaluate_policy", [](policy::Policy& net, const std::vector<std::uint64_t>& seeds, int workers,
                              const std::string& viewpoint, const std::shared_ptr<Robot>& robot) {
          const robot::RobotModel& model = model_or_default(robot);
          return run(eval::actor_of(net, model, seeds, "the policy"), model, seeds, workers, viewpoint);
        }, py::arg("policy"), py::arg("seeds"), py::arg("workers") = 1, py::arg("viewpoint") = "follow",
        py::arg("robot") = nullptr, "Rollouts of a loaded PolicyCore, as lookat eval runs them (use lookat.evaluate).");
  m.def("evaluate_callable", [](py::function policy, const std::string& task, const std::string& space,
                                const std::vector<std::uint64_t>& seeds, const std::string& obs,
                                const std::string& camera, int image_size, int n_obs_steps, int frame_stride,
                                int workers, const std::string& viewpoint, const std::shared_ptr<Robot>& robot) {
          const robot::RobotModel& model = model_or_default(robot);
          eval::Actor a;
          a.task = task;
          a.space = &spaces::by_name(space);
          a.obs = observation::parse_obs_mode(obs);
          a.camera = sim::parse_view(camera);
          a.image_width = a.image_height = image_size;
          a.n_obs_steps = n_obs_steps;
          a.frame_stride = frame_stride;
          const long extra_dim = [&] {
            // The world's object state or visible keypoints, whose sizes the task gives.
            const sim::World world(task, model, {8, 8, false});
            if (a.obs == observation::ObsMode::privileged) return static_cast<long>(world.object_labels().size());
            if (observation::uses_visible(a.obs)) return static_cast<long>(world.visible_labels().size());
            return 0L;
          }();
          const ObsLayout layout = layout_of(*a.space, a.obs, a.camera, image_size, image_size, extra_dim);
          a.act = [policy, layout, dim = a.space->dim](const std::vector<observation::Observation>& history,
                                                       std::uint64_t) {
            py::gil_scoped_acquire gil;
            py::list frames;
            for (const observation::Observation& o : history) frames.append(observation_dict({&o}, layout, false));
            const auto answer = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(policy(frames));
            if (!answer || answer.ndim() != 2 || answer.shape(1) != dim || answer.shape(0) < 1) {
              throw py::value_error("the policy must answer an array of actions of shape (k, " + std::to_string(dim) +
                                    "), k >= 1");
            }
            std::vector<Eigen::VectorXd> actions;
            for (py::ssize_t i = 0; i < answer.shape(0); ++i) {
              actions.emplace_back(Eigen::Map<const Eigen::VectorXd>(answer.data(i, 0), dim));
              require_finite(actions.back(), "the policy's actions");
            }
            return actions;
          };
          return run(a, model, seeds, workers, viewpoint);
        }, py::arg("policy"), py::arg("task"), py::arg("space"), py::arg("seeds"), py::arg("obs") = "image",
        py::arg("camera") = "ego", py::arg("image_size") = 96, py::arg("n_obs_steps") = 2, py::arg("frame_stride") = 1,
        py::arg("workers") = 1, py::arg("viewpoint") = "follow", py::arg("robot") = nullptr,
        "Rollouts of a Python callable: history (list of n_obs_steps observation dicts) -> actions (k, dim).");
}

}  // namespace lookat::python
