// Python's view of observation/: an observation as the dict LeRobot's
// gym_aloha convention gives it, and back. {"agent_pos": the robot state in
// the space, "pixels": {camera: uint8 H x W x 3}} in image mode, with
// "environment_state" (the task's objects) in privileged mode and "visible"
// (the keypoints the camera sees) in visible mode; batched, each with a
// leading axis. Copy rule: every array answered is a new numpy array, filled
// once from the C++ result; nothing aliases the simulator's memory.
#include <string>
#include <type_traits>

#include "python/bindings.h"

namespace lookat::python {
namespace {


const char* extra_key(observation::ObsMode mode) {
  return mode == observation::ObsMode::privileged ? "environment_state" : "visible";
}

template <typename T>
py::array_t<T, py::array::c_style | py::array::forcecast> field(const py::dict& obs, const char* key, long n,
                                                              std::vector<py::ssize_t> shape, bool batched) {
  if (!obs.contains(key)) throw py::key_error(std::string("the observation has no '") + key + "'");
  if constexpr (std::is_same_v<T, std::uint8_t>) {  // images are not silently cast from floats
    if (!py::isinstance<py::array>(obs[key]) || !py::array(obs[key]).dtype().is(py::dtype::of<std::uint8_t>())) {
      throw py::value_error(std::string("observation '") + key + "' must be a uint8 array (H, W, 3)");
    }
  }
  auto a = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(obs[key]);
  if (batched) shape.insert(shape.begin(), n);
  bool ok = a && a.ndim() == static_cast<py::ssize_t>(shape.size());
  for (size_t k = 0; ok && k < shape.size(); ++k) ok = a.shape(k) == shape[k];
  if (!ok) {
    std::string expected;
    for (size_t k = 0; k < shape.size(); ++k) expected += (k ? ", " : "") + std::to_string(shape[k]);
    throw py::value_error(std::string("observation '") + key + "' must have shape (" + expected + ")");
  }
  return a;
}

}  // namespace

ObsLayout layout_of(const spaces::Space& space, observation::ObsMode mode, sim::View camera, int image_width,
                    int image_height, long extra_dim) {
  return {space.dim, extra_dim, mode, sim::view_name(camera), image_width, image_height};
}

py::dict observation_dict(const std::vector<const observation::Observation*>& obs, const ObsLayout& l, bool batched) {
  const long n = static_cast<long>(obs.size());
  py::dict d;
  d["agent_pos"] = rows<double>(n, {l.agent_dim}, batched, [&](long i, double* out) {
    std::copy_n(obs[static_cast<size_t>(i)]->state.data(), l.agent_dim, out);
  });
  if (l.extra_dim > 0) {
    d[extra_key(l.mode)] = rows<double>(n, {l.extra_dim}, batched, [&](long i, double* out) {
      std::copy_n(obs[static_cast<size_t>(i)]->state.data() + l.agent_dim, l.extra_dim, out);
    });
  }
  if (observation::uses_image(l.mode)) {
    py::dict pixels;
    pixels[py::str(l.camera)] = rows<std::uint8_t>(n, {l.image_height, l.image_width, 3}, batched,
                                                   [&](long i, std::uint8_t* out) {
                                                     const auto& rgb = obs[static_cast<size_t>(i)]->rgb;
                                                     std::copy(rgb.begin(), rgb.end(), out);
                                                   });
    d["pixels"] = pixels;
  }
  return d;
}

std::vector<observation::Observation> observations_from(const py::dict& obs, const ObsLayout& l, bool batched) {
  long n = 1;
  const auto agent = [&] {
    if (!obs.contains("agent_pos")) throw py::key_error("the observation has no 'agent_pos'");
    if (batched) {
      const auto a = py::array::ensure(obs["agent_pos"]);
      if (!a || a.ndim() != 2) throw py::value_error("a batched observation's 'agent_pos' must have shape (N, dim)");
      n = a.shape(0);
    }
    return field<double>(obs, "agent_pos", n, {l.agent_dim}, batched);
  }();
  std::vector<observation::Observation> out(static_cast<size_t>(n));
  const long state_dim = l.agent_dim + l.extra_dim;
  for (long i = 0; i < n; ++i) {
    out[static_cast<size_t>(i)].state.resize(state_dim);
    std::copy_n(agent.data() + i * l.agent_dim, l.agent_dim, out[static_cast<size_t>(i)].state.data());
  }
  if (l.extra_dim > 0) {
    const auto extra = field<double>(obs, extra_key(l.mode), n, {l.extra_dim}, batched);
    for (long i = 0; i < n; ++i) {
      std::copy_n(extra.data() + i * l.extra_dim, l.extra_dim, out[static_cast<size_t>(i)].state.data() + l.agent_dim);
    }
  }
  for (const auto& o : out) require_finite(o.state, "the observation's state");
  if (observation::uses_image(l.mode)) {
    if (!obs.contains("pixels") || !py::isinstance<py::dict>(obs["pixels"])) {
      throw py::key_error("the observation has no 'pixels' dict (image mode)");
    }
    const py::dict pixels = obs["pixels"];
    const auto image = field<std::uint8_t>(pixels, l.camera.c_str(), n, {l.image_height, l.image_width, 3}, batched);
    const long size = static_cast<long>(l.image_height) * l.image_width * 3;
    for (long i = 0; i < n; ++i) out[static_cast<size_t>(i)].rgb.assign(image.data() + i * size, image.data() + (i + 1) * size);
  }
  return out;
}

}  // namespace lookat::python
