// Python bindings of data/: the episodes of a dataset written by lookat
// collect, teleop or eval --save-rollouts, as numpy arrays.
#include <pybind11/stl.h>

#include "data/dataset.h"
#include "python/bindings.h"

namespace lookat::python {

namespace {

template <typename Row>
py::array_t<double> matrix(const std::vector<Row>& rows_in, long width) {
  return rows<double>(static_cast<long>(rows_in.size()), {width}, true, [&](long i, double* out) {
    std::copy_n(rows_in[static_cast<size_t>(i)].data(), width, out);
  });
}

py::dict episode_dict(const data::Episode& e) {
  py::dict d;
  d["seed"] = e.seed;
  d["success"] = e.success;
  d["source"] = e.source;
  d["camera"] = e.camera;
  d["qpos"] = matrix(e.qpos, robot::kConfigDim);
  d["actions"] = matrix(e.actions, robot::kConfigDim);
  d["object"] = matrix(e.object, e.object.empty() ? 0 : static_cast<long>(e.object.front().size()));
  d["visible"] = e.visible.empty() ? py::object(py::none())
                                   : py::object(matrix(e.visible, static_cast<long>(e.visible.front().size())));
  if (!e.rgb.empty()) {
    py::array_t<std::uint8_t> rgb({static_cast<long>(e.length()), static_cast<long>(e.image_height),
                                   static_cast<long>(e.image_width), 3L});
    std::copy(e.rgb.begin(), e.rgb.end(), rgb.mutable_data());
    d["images"] = rgb;
  } else {
    d["images"] = py::none();
  }
  if (!e.chunks.empty()) {
    py::dict chunks;
    chunks["space"] = e.chunks.space;
    chunks["steps"] = e.chunks.steps;
    py::array_t<double> a({static_cast<long>(e.chunks.steps.size()), static_cast<long>(e.chunks.horizon),
                           static_cast<long>(e.chunks.dim)});
    std::copy(e.chunks.actions.begin(), e.chunks.actions.end(), a.mutable_data());
    chunks["actions"] = a;
    d["chunks"] = chunks;
  } else {
    d["chunks"] = py::none();
  }
  return d;
}

}  // namespace

void bind_data(py::module_& m) {
  py::class_<data::DatasetReader>(m, "DatasetCore", R"(A lookat dataset (HDF5, robomimic's layout); use lookat.Dataset.

episode(i, images=True) -> dict: seed, success, source, camera, qpos (T, 17), actions (T, 17) (the commanded
configurations), object (T, k), visible (T, 4k) or None, images (T, H, W, 3) uint8 or None, chunks (rollouts:
space, steps (N,), actions (N, horizon, dim)) or None. Every space's states and actions derive from qpos and
actions: lookat.spaces.encode.)")
      .def(py::init([](const std::string& path) {
             require_exists(path, "no dataset; lookat collect writes one");
             py::gil_scoped_release release;
             return std::make_unique<data::DatasetReader>(path);
           }),
           py::arg("path"))
      .def("episode", [](const data::DatasetReader& r, int i, bool images) {
             if (i < 0 || i >= r.info().num_demos) {
               throw py::index_error("episode " + std::to_string(i) + " is not in the dataset (it has " +
                                     std::to_string(r.info().num_demos) + ")");
             }
             data::Episode e;
             {
               py::gil_scoped_release release;
               e = r.episode(i, images);
             }
             return episode_dict(e);
           }, py::arg("i"), py::arg("images") = true, "Episode i as a dict of arrays (images=False: without images).")
      .def("__len__", [](const data::DatasetReader& r) { return r.info().num_demos; })
      .def_property_readonly("task", [](const data::DatasetReader& r) { return r.info().task; })
      .def_property_readonly("camera", [](const data::DatasetReader& r) { return r.info().camera; })
      .def_property_readonly("total_steps", [](const data::DatasetReader& r) { return r.info().total_steps; })
      .def_property_readonly("image_size", [](const data::DatasetReader& r) {
             return py::make_tuple(r.info().image_height, r.info().image_width);
           }, "(height, width); (0, 0) without images.")
      .def_property_readonly("control_hz", [](const data::DatasetReader& r) { return r.info().control_hz; })
      .def_property_readonly("object_labels", [](const data::DatasetReader& r) { return r.info().object_labels; })
      .def_property_readonly("visible_labels", [](const data::DatasetReader& r) { return r.info().visible_labels; })
      .def_property_readonly("env_args", [](const data::DatasetReader& r) { return r.info().env_args; },
                             "What remakes its episodes (JSON text).")
      .def_property_readonly("version", [](const data::DatasetReader& r) { return r.info().version; })
      .def("__repr__", [](const data::DatasetReader& r) {
        return "lookat.DatasetCore(task='" + r.info().task + "', episodes=" + std::to_string(r.info().num_demos) +
               ", camera='" + r.info().camera + "')";
      });
}

}  // namespace lookat::python
