// Python bindings of the policy's evaluation (eval/policy_actor.h): rollouts of
// a loaded policy on the code path of lookat eval, so that the same seeds give
// the same outcome and steps. Part of the policy extension (libtorch).
#include <pybind11/stl.h>

#include "eval/policy_actor.h"
#include "policy/policy.h"
#include "python/bindings.h"

namespace lookat::python {

void bind_eval_policy(py::module_& m) {
  m.def("evaluate_policy", [](policy::Policy& net, const std::vector<std::uint64_t>& seeds, int workers,
                              const std::string& viewpoint, const std::string& image, const std::string& donor,
                              const std::shared_ptr<Robot>& robot) {
          const robot::RobotModel& model = model_of(robot);
          return evaluate_actor(eval::actor_of(net, model, seeds, "the policy"), model, seeds, workers, viewpoint, image, donor);
        }, py::arg("policy"), py::arg("seeds"), py::arg("workers") = 1, py::arg("viewpoint") = "follow",
        py::arg("image") = "seen", py::arg("donor") = "", py::arg("robot") = nullptr, "Rollouts of a loaded PolicyCore, as lookat eval runs them (use lookat.evaluate).");
}

}  // namespace lookat::python
