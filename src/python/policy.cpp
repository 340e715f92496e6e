// Python bindings of policy/: a trained policy loaded from a run directory or
// an exported policy, predicting chunks of actions from observation histories
// in the dict convention of python/observation.cpp (lookat.Policy wraps it).
#include <pybind11/stl.h>

#include "policy/policy.h"
#include "python/bindings.h"

namespace lookat::python {
namespace {

ObsLayout policy_layout(const policy::Policy& net) {
  const bool images = observation::uses_image(net.config().obs);
  return layout_of(net.space(), net.config().obs, sim::parse_view(net.camera()), images ? net.image_width() : 0,
                   images ? net.image_height() : 0, net.state_dim() - net.space().dim);
}

}  // namespace

void bind_policy(py::module_& m) {
  py::class_<policy::Policy>(m, "PolicyCore", R"(A trained diffusion policy (use lookat.Policy.load).

predict(history, noise_seeds=None): history is a list of n_obs_steps observations, oldest first, each as an
environment answers it (one environment's dict, or a vector environment's with a leading axis of N); answers
the next n_action_steps actions in the policy's space, (n_action_steps, dim) or (N, n_action_steps, dim).
With one noise seed per environment all its noise comes from that seed.)")
      .def(py::init([](const std::string& path, const std::string& checkpoint) {
             require_exists(path, "no run directory or exported policy; lookat train or lookat export writes one");
             py::gil_scoped_release release;
             return std::make_unique<policy::Policy>(path, checkpoint);
           }),
           py::arg("path"), py::arg("checkpoint") = "latest")
      .def("predict", [](policy::Policy& net, const py::list& history, const py::object& noise_seeds) {
             const int n_obs = net.config().n_obs_steps;
             if (static_cast<int>(history.size()) != n_obs) {
               throw py::value_error("history must hold n_obs_steps = " + std::to_string(n_obs) +
                                     " observations, oldest first, got " + std::to_string(history.size()));
             }
             const ObsLayout layout = policy_layout(net);
             const bool batched = [&] {
               const py::dict first = history[0].cast<py::dict>();
               if (!first.contains("agent_pos")) throw py::key_error("the observation has no 'agent_pos'");
               return py::array::ensure(first["agent_pos"]).ndim() == 2;
             }();
             std::vector<std::vector<observation::Observation>> histories;
             for (const py::handle& frame : history) {
               const std::vector<observation::Observation> at = observations_from(frame.cast<py::dict>(), layout, batched);
               if (histories.empty()) histories.resize(at.size());
               if (at.size() != histories.size()) throw py::value_error("the history's observations disagree in N");
               for (size_t i = 0; i < at.size(); ++i) histories[i].push_back(at[i]);
             }
             std::vector<std::uint64_t> seeds;
             if (!noise_seeds.is_none()) {
               seeds = noise_seeds.cast<std::vector<std::uint64_t>>();
               if (seeds.size() != histories.size()) {
                 throw py::value_error("noise_seeds must hold one seed per environment (" +
                                       std::to_string(histories.size()) + ")");
               }
             }
             std::vector<std::vector<Eigen::VectorXd>> chunks;
             {
               py::gil_scoped_release release;
               chunks = net.act(histories, seeds);
             }
             const long n = static_cast<long>(chunks.size()), k = static_cast<long>(chunks.front().size());
             const long dim = net.space().dim;
             return rows<double>(n, {k, dim}, batched, [&](long i, double* out) {
               for (long j = 0; j < k; ++j) std::copy_n(chunks[i][j].data(), dim, out + j * dim);
             });
           }, py::arg("history"), py::arg("noise_seeds") = py::none(),
           "The next n_action_steps actions for an observation history (see the class's doc).")
      .def_property_readonly("task", &policy::Policy::task)
      .def_property_readonly("space", [](const policy::Policy& p) { return std::string(p.space().name); })
      .def_property_readonly("obs", [](const policy::Policy& p) { return observation::name_of(p.config().obs); })
      .def_property_readonly("camera", &policy::Policy::camera)
      .def_property_readonly("image_size", [](const policy::Policy& p) {
             return py::make_tuple(p.image_height(), p.image_width());
           }, "(height, width); (0, 0) without images.")
      .def_property_readonly("n_obs_steps", [](const policy::Policy& p) { return p.config().n_obs_steps; })
      .def_property_readonly("n_action_steps", [](const policy::Policy& p) { return p.config().n_action_steps; })
      .def_property_readonly("horizon", [](const policy::Policy& p) { return p.config().horizon; })
      .def_property_readonly("frame_stride", [](const policy::Policy& p) { return p.config().frame_stride; })
      .def_property_readonly("state_dim", &policy::Policy::state_dim)
      .def_property_readonly("epoch", &policy::Policy::epoch)
      .def_property_readonly("train_seeds", &policy::Policy::train_seeds, "Seeds of its training demonstrations.")
      .def_property_readonly("robot_model_hash", &policy::Policy::robot_model_hash)
      .def("__repr__", [](const policy::Policy& p) {
        return "lookat.PolicyCore(task='" + p.task() + "', space='" + std::string(p.space().name) + "', obs='" +
               observation::name_of(p.config().obs) + "', camera='" + p.camera() + "', epoch=" +
               std::to_string(p.epoch()) + ")";
      });
}

}  // namespace lookat::python
