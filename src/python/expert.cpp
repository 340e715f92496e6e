// Python bindings of expert/: the scripted expert driving an environment from
// its reset, the same plan (from the seed) and the same commands as lookat
// collect's, one control step at a time (lookat.Expert wraps it).
#include "expert/expert.h"

#include "python/bindings.h"

namespace lookat::python {

namespace {

struct ExpertHandle {
  py::object env_core;  // keeps the EnvCore (and its world) alive
  EnvHandle* env;
  std::unique_ptr<expert::Expert> expert;
  bool begun = false;
};

}  // namespace

void bind_expert(py::module_& m) {
  py::class_<ExpertHandle>(m, "ExpertCore", R"(The scripted expert of lookat collect on an EnvCore (use lookat.Expert).

begin(seed) plans the episode of the environment just reset with that seed; act() gives the configuration (17
numbers) to command for the next control step (EnvCore.step_command), as collect records it; finished says the
demonstration is over (the plan ran out, or the task succeeded tail_s ago). With a camera other than ego, the
viewpoint arm stays parked, as collect does for the fixed-camera baselines.)")
      .def(py::init([](py::object env_core, double max_joint_speed, double tail_s) {
             EnvHandle& env = env_core.cast<EnvHandle&>();
             expert::Settings settings;
             settings.max_joint_speed = max_joint_speed;
             settings.tail_s = tail_s;
             settings.park_viewpoint = env.env->options().camera != sim::View::ego;
             auto e = std::make_unique<expert::Expert>(env.env->world().model(), settings);
             return ExpertHandle{env_core, &env, std::move(e)};
           }),
           py::arg("env"), py::arg("max_joint_speed") = expert::Settings{}.max_joint_speed,
           py::arg("tail_s") = expert::Settings{}.tail_s)
      .def("begin", [](ExpertHandle& h, std::uint64_t seed) {
             py::gil_scoped_release release;
             h.expert->begin(h.env->env->world(), seed);
             h.begun = true;
           }, py::arg("seed"), "Plans the episode of the environment just reset with this seed.")
      .def("act", [](ExpertHandle& h) {
             if (!h.begun) throw py::value_error("the expert has no plan: reset the environment and call begin(seed)");
             robot::Config c;
             {
               py::gil_scoped_release release;
               c = h.expert->act(h.env->env->world());
             }
             return Eigen::VectorXd(c);
           }, "The configuration to command for the next control step (float64 (17,)).")
      .def_property_readonly("finished", [](const ExpertHandle& h) {
             return h.begun && h.expert->finished(h.env->env->world());
           })
      .def_property_readonly("ik_failures", [](const ExpertHandle& h) { return h.expert->ik_failures(); })
      .def("__repr__", [](const ExpertHandle& h) {
        return "lookat.ExpertCore(task='" + h.env->env->options().task + "')";
      });
}

}  // namespace lookat::python
