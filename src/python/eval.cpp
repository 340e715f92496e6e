// Python bindings of eval/: closed-loop rollouts of any Python callable, on
// worker threads, and the summary both extensions answer (a loaded policy's
// evaluation is in eval_policy.cpp, the policy extension's; lookat.evaluate
// wraps both).
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <cmath>

#include "eval/rollouts.h"
#include "python/bindings.h"

namespace lookat::python {

py::dict evaluate_actor(const eval::Actor& actor, const robot::RobotModel& model, const std::vector<std::uint64_t>& seeds,
             int workers, const std::string& viewpoint, const std::string& image, const std::string& donor) {
  const eval::Ablation ablation{eval::parse_viewpoint(viewpoint), eval::parse_image_content(image)};
  const eval::DonorRollouts donors = donor.empty() ? eval::DonorRollouts{} : eval::load_donor_rollouts(donor, actor.task);
  std::vector<eval::Rollout> rollouts;
  Interrupt interrupt;
  {
    py::gil_scoped_release release;
    eval::run_rollouts(
        actor, model, seeds, workers, ablation, &donors, nullptr,
        [&](const eval::Rollout& r, eval::Recording&) { rollouts.push_back(r); },
        [&] { return interrupt.requested(); });
  }
  interrupt.raise_if_requested();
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
  s["viewpoint"] = eval::to_string(ablation.viewpoint);
  s["image"] = eval::to_string(ablation.image);
  s["rollouts"] = records;
  return s;
}

void bind_eval(py::module_& m) {
  m.def("evaluate_callable", [](py::function policy, const std::string& task, const std::string& space,
                                const std::vector<std::uint64_t>& seeds, const std::string& obs,
                                const std::string& camera, int image_size, int n_obs_steps, int frame_stride,
                                int workers, const std::string& viewpoint, const std::string& image,
                                const std::string& donor, const std::shared_ptr<Robot>& robot, bool pass_noise_seed) {
          const robot::RobotModel& model = model_of(robot);
          eval::Actor a;
          a.task = task;
          a.space = &spaces::by_name(space);
          a.obs = observation::parse_obs_mode(obs);
          a.camera = sim::parse_view(camera);
          a.image_width = a.image_height = image_size;
          a.n_obs_steps = n_obs_steps;
          a.frame_stride = frame_stride;
          a.act = [policy, space = a.space, mode = a.obs, camera = a.camera, image_size, pass_noise_seed](
                      const std::vector<observation::Observation>& history, std::uint64_t noise_seed) {
            // Beyond agent_pos, the state holds the task's objects or visible keypoints.
            const long dim = space->dim, extra_dim = history.front().state.size() - dim;
            const ObsLayout layout = layout_of(*space, mode, camera, image_size, image_size, extra_dim);
            py::gil_scoped_acquire gil;
            py::list frames;
            for (const observation::Observation& o : history) frames.append(observation_dict({&o}, layout, false));
            const auto answer = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(
                pass_noise_seed ? policy(frames, py::arg("noise_seed") = noise_seed) : policy(frames));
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
          return evaluate_actor(a, model, seeds, workers, viewpoint, image, donor);
        }, py::arg("policy"), py::arg("task"), py::arg("space"), py::arg("seeds"), py::arg("obs") = "image",
        py::arg("camera") = "ego", py::arg("image_size") = 96, py::arg("n_obs_steps") = 2, py::arg("frame_stride") = 1,
        py::arg("workers") = 1, py::arg("viewpoint") = "follow", py::arg("image") = "seen", py::arg("donor") = "",
        py::arg("robot") = nullptr, py::arg("pass_noise_seed") = false,
        "Rollouts of a Python callable: history (list of n_obs_steps observation dicts) -> actions (k, dim); with\n"
        "pass_noise_seed, called as policy(history, noise_seed=rollout_noise_seed(seed, chunk)).");
  m.def("rollout_noise_seed", &eval::rollout_noise_seed, py::arg("seed"), py::arg("chunk"),
        "The noise seed lookat eval gives a policy for the chunk-th request for actions (0, 1, ...) of the rollout of\n"
        "`seed`: a loop written by hand that passes it to Policy.predict(noise_seeds=[...]) draws the same noise.");
}

}  // namespace lookat::python
