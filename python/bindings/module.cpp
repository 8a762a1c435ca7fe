// The compiled part of the `lspbd` Python package: `lspbd._lspbd`. C++ exceptions become lspbd.Error
// (a ValueError) and its subclasses, with the same messages.
#include "bindings.hpp"
#include "lspbd/core/error.hpp"

namespace py = pybind11;

PYBIND11_MODULE(_lspbd, m) {
  m.doc() = "lspbd: programming by demonstration with LS-SVM (C++ core)";
  static py::exception<lspbd::Error> error(m, "Error", PyExc_ValueError);
  static py::exception<lspbd::InputError> input_error(m, "InputError", error.ptr());
  static py::exception<lspbd::InvalidArgument> invalid_argument(m, "InvalidArgument", error.ptr());
  static py::exception<lspbd::NumericalError> numerical_error(m, "NumericalError", error.ptr());
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const lspbd::InputError& e) {
      input_error(e.what());
    } catch (const lspbd::InvalidArgument& e) {
      invalid_argument(e.what());
    } catch (const lspbd::NumericalError& e) {
      numerical_error(e.what());
    } catch (const lspbd::Error& e) {
      error(e.what());
    }
  });
  lspbd::python::bind_demonstrations(m);
  lspbd::python::bind_lssvm(m);
  lspbd::python::bind_motion_model(m);
  lspbd::python::bind_registry(m);
  lspbd::python::bind_velocity_field(m);
  lspbd::python::bind_geometry(m);
  lspbd::python::bind_reproduction(m);
  lspbd::python::bind_task(m);
  lspbd::python::bind_metrics(m);
  lspbd::python::bind_experiment(m);
  lspbd::python::bind_lasa(m);
  lspbd::python::bind_perception(m);
#ifdef LSPBD_PYTHON_ARM
  lspbd::python::bind_arm(m);
#endif
}
