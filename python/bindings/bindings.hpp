#pragma once
// One registration function per lspbd header; module.cpp calls them in dependency order.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <nlohmann/json.hpp>

namespace lspbd::python {
namespace py = pybind11;

void bind_demonstrations(py::module_& m);  // demonstrations.hpp, io.hpp
void bind_lssvm(py::module_& m);           // kernel.hpp, lssvm.hpp, model_file.hpp
void bind_motion_model(py::module_& m);    // motion_model.hpp
void bind_velocity_field(py::module_& m);  // velocity_field.hpp
void bind_reproduction(py::module_& m);    // reproduction.hpp
void bind_geometry(py::module_& m);        // geometry.hpp
void bind_task(py::module_& m);            // kinesthetic.hpp, task.hpp
void bind_metrics(py::module_& m);         // metrics.hpp
void bind_experiment(py::module_& m);      // experiment.hpp
void bind_lasa(py::module_& m);            // lasa.hpp, gmr.hpp, stable_ds.hpp, model_selection.hpp

//! nlohmann::json -> a Python object (through the json module: exact for doubles, which it writes in
//! their shortest round-trip form).
inline py::object to_python(const nlohmann::json& j) { return py::module_::import("json").attr("loads")(j.dump()); }
inline nlohmann::json from_python(const py::object& o) {
  return nlohmann::json::parse(py::module_::import("json").attr("dumps")(o).cast<std::string>());
}

}  // namespace lspbd::python
