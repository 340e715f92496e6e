// The policy extension `lookat._lookat_policy`: the trained diffusion policy
// (policy.cpp) and its evaluation (eval_policy.cpp), on Debian's libtorch.
// Kept out of the core extension so that `import lookat` loads no libtorch
// beside a user's own torch; lookat.Policy imports it when first asked for.
#include <pybind11/pybind11.h>

#include "python/bindings.h"

PYBIND11_MODULE(_lookat_policy, m) {
  m.doc() = "lookat's trained diffusion policy and its evaluation (libtorch), beside lookat._lookat.";
  // Robot, the observation dicts' types: registered by the core extension.
  pybind11::module_::import("lookat._lookat");
  lookat::python::bind_policy(m);
  lookat::python::bind_eval_policy(m);
}
