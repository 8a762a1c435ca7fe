#pragma once
// One registration function per lspbd header; module.cpp calls them in dependency order.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "lspbd/motion/motion_model.hpp"

namespace lspbd::python {
namespace py = pybind11;

void bind_demonstrations(py::module_& m);  // demonstrations.hpp, io.hpp
void bind_lssvm(py::module_& m);           // kernel.hpp, lssvm.hpp, model_file.hpp
void bind_motion_model(py::module_& m);    // motion_model.hpp, lssvm_model.hpp
void bind_registry(py::module_& m);        // registry.hpp
void bind_velocity_field(py::module_& m);  // velocity_field.hpp
void bind_reproduction(py::module_& m);    // reproduction.hpp
void bind_geometry(py::module_& m);        // geometry.hpp
void bind_task(py::module_& m);            // kinesthetic.hpp, task.hpp
void bind_metrics(py::module_& m);         // metrics.hpp
void bind_experiment(py::module_& m);      // experiment.hpp
void bind_lasa(py::module_& m);            // lasa.hpp, gmr.hpp, stable_ds.hpp, model_selection.hpp
void bind_perception(py::module_& m);      // perception/*.hpp, task/sensors.hpp
void bind_arm(py::module_& m);             // sim/tool_path_ik.hpp (with the arm layer: LSPBD_PYTHON_ARM)

//! nlohmann::json -> a Python object (through the json module: exact for doubles, which it writes in
//! their shortest round-trip form).
inline py::object to_python(const nlohmann::json& j) { return py::module_::import("json").attr("loads")(j.dump()); }
inline nlohmann::json from_python(const py::object& o) {
  return nlohmann::json::parse(py::module_::import("json").attr("dumps")(o).cast<std::string>());
}

//! Pickling of a concrete motion model through its model-file JSON (every kind round-trips exactly).
template <class Model>
auto json_pickle() {
  return py::pickle([](const Model& s) { return s.to_json().dump(); },
                    [](const std::string& state) {
                      std::unique_ptr<MotionModel> model =
                          motion_model_from_json(nlohmann::json::parse(state), "pickle");
                      auto* typed = dynamic_cast<Model*>(model.get());
                      if (!typed) throw py::value_error("pickle: the state is a model of another class");
                      (void)model.release();
                      return std::shared_ptr<Model>(typed);
                    });
}

}  // namespace lspbd::python
