// The core extension `lookat._lookat`: one binding file per module of the
// library (robot, ik, spaces, observation, env, expert, data, eval), registered
// here; no libtorch (the trained policy is lookat._lookat_policy's). Python
// users import `lookat` (python/lookat/__init__.py), which re-exports these.
#include <pybind11/pybind11.h>

#include "python/bindings.h"

PYBIND11_MODULE(_lookat, m) {
  m.doc() = "lookat: the dual-arm robot, its End-Effector and Look-At IK, and the state-action spaces of the "
            "active-perception study, bound from the C++ library.";
  lookat::python::bind_robot(m);
  lookat::python::bind_ik(m.def_submodule("ik", "End-Effector and Look-At IK (NLopt SLSQP, analytic gradients)."));
  lookat::python::bind_spaces(m.def_submodule("spaces", "The seven state-action spaces of the paper, and M_C, M_E."));
  lookat::python::bind_env(m);
  lookat::python::bind_expert(m);
  lookat::python::bind_data(m);
  lookat::python::bind_eval(m);
}
