#include "lspbd/learn/lssvm.hpp"

#include "bindings.hpp"
#include "lspbd/io/model_file.hpp"
#include "lspbd/learn/lssvm_file.hpp"

namespace lspbd::python {

void bind_lssvm(py::module_& m) {
  py::class_<LssvmParams>(m, "LssvmParams", "sigma: Gaussian kernel width (eq. 6); C: penalty (eq. 3).")
      .def(py::init([](double sigma, double C, bool bias) {
             return LssvmParams{sigma, C, bias};
           }),
           py::arg("sigma") = 1.0, py::arg("C") = 1.0, py::arg("bias") = true)
      .def_readwrite("sigma", &LssvmParams::sigma)
      .def_readwrite("C", &LssvmParams::C)
      .def_readwrite("bias", &LssvmParams::bias, "False: no bias term (f tends to 0 far from the data)")
      .def("__repr__", [](const LssvmParams& p) {
        return "LssvmParams(sigma=" + py::repr(py::float_(p.sigma)).cast<std::string>() +
               ", C=" + py::repr(py::float_(p.C)).cast<std::string>() + ")";
      });

  py::class_<LssvmFitInfo>(m, "LssvmFitInfo")
      .def_readonly("rcond", &LssvmFitInfo::rcond)
      .def_readonly("landmarks", &LssvmFitInfo::landmarks, "0: exact; m: a Nystrom fit with m landmarks");

  py::class_<Lssvm>(m, "Lssvm", "A trained LS-SVM regressor (eq. 4-6), immutable.")
      .def_static(
          "fit",
          [](const Eigen::Ref<const Eigen::MatrixXd>& X, const Eigen::Ref<const Eigen::MatrixXd>& Y, double sigma,
             double C, bool bias) {
            py::gil_scoped_release release;
            return Lssvm::fit(X, Y, {sigma, C, bias});
          },
          py::arg("X"), py::arg("Y"), py::kw_only(), py::arg("sigma"), py::arg("C"), py::arg("bias") = true,
          "Fit to X (N x d) and Y (N x m, or N). One Cholesky factorisation serves every output.")
      .def_static(
          "fit_nystrom",
          [](const Eigen::Ref<const Eigen::MatrixXd>& X, const Eigen::Ref<const Eigen::MatrixXd>& Y, double sigma,
             double C, Eigen::Index landmarks, unsigned seed) {
            py::gil_scoped_release release;
            return Lssvm::fit_nystrom(X, Y, {sigma, C}, {landmarks, seed});
          },
          py::arg("X"), py::arg("Y"), py::kw_only(), py::arg("sigma"), py::arg("C"), py::arg("landmarks") = 500,
          py::arg("seed") = 1,
          "Fixed-size LS-SVM: m landmarks (k-means++), Nystrom features, primal solve in O(N m^2).")
      .def("predict", py::overload_cast<const Eigen::Ref<const Eigen::MatrixXd>&>(&Lssvm::predict, py::const_),
           py::arg("X"), "f at every row of X (M x d) -> M x m.")
      .def(
          "predict_into",
          [](const Lssvm& s, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> out) {
            if (x.size() != s.input_dim() || out.size() != s.output_dim())
              throw py::value_error("predict_into: x must have input_dim and out output_dim entries");
            s.predict(x, out);
          },
          py::arg("x"), py::arg("out").noconvert(),
          "f(x) into the float64 array `out` in place (no copy, no allocation in C++).")
      .def_property_readonly("support", &Lssvm::support, py::return_value_policy::reference_internal,
                             "training inputs N x d (a read-only view)")
      .def_property_readonly("alpha", &Lssvm::alpha, py::return_value_policy::reference_internal,
                             "dual coefficients N x m (a read-only view)")
      .def_property_readonly("bias", &Lssvm::bias, py::return_value_policy::reference_internal)
      .def_property_readonly("params", &Lssvm::params)
      .def_property_readonly("fit_info", &Lssvm::fit_info)
      .def_property_readonly("input_dim", &Lssvm::input_dim)
      .def_property_readonly("output_dim", &Lssvm::output_dim)
      .def_property_readonly("size", &Lssvm::size)
      .def("to_json", [](const Lssvm& s) { return to_python(lssvm_to_json(s)); })
      .def_static(
          "from_json", [](const py::object& o) { return lssvm_from_json(from_python(o), "Lssvm.from_json"); },
          py::arg("data"))
      .def(py::pickle([](const Lssvm& s) { return lssvm_to_json(s).dump(); },
                      [](const std::string& j) { return lssvm_from_json(nlohmann::json::parse(j), "pickle"); }));

  m.def("loo_residuals", &loo_residuals, py::arg("X"), py::arg("Y"), py::arg("params"),
        "Closed-form leave-one-out residuals y_i - f^(-i)(x_i).");
  m.def(
      "block_residuals",
      [](const Eigen::Ref<const Eigen::MatrixXd>& X, const Eigen::Ref<const Eigen::MatrixXd>& Y,
         const std::vector<int>& block, const LssvmParams& p) { return block_residuals(X, Y, block, p); },
      py::arg("X"), py::arg("Y"), py::arg("block"), py::arg("params"),
      "Closed-form leave-one-block-out residuals (a block = a demonstration).");
  m.def(
      "block_residuals_for_each_C",
      [](const Eigen::Ref<const Eigen::MatrixXd>& X, const Eigen::Ref<const Eigen::MatrixXd>& Y,
         const std::vector<int>& block, double sigma, const std::vector<double>& Cs, bool bias, int threads) {
        BlockResidualsForEachC r;
        {
          py::gil_scoped_release release;
          r = block_residuals_for_each_C(X, Y, block, sigma, Cs, bias, threads);
        }
        py::list residuals;
        for (size_t k = 0; k < r.residuals.size(); ++k) {
          if (r.errors[k].empty()) {
            residuals.append(py::cast(r.residuals[k]));
          } else {
            residuals.append(py::none());
          }
        }
        return py::make_tuple(residuals, r.errors);
      },
      py::arg("X"), py::arg("Y"), py::arg("block"), py::arg("sigma"), py::arg("Cs"), py::kw_only(),
      py::arg("bias") = true, py::arg("threads") = 0,
      "Leave-one-block-out residuals at one sigma for every C in Cs from one eigendecomposition of K: "
      "(residuals, errors), residuals[k] None where errors[k] says why that C is numerically singular.");
  m.def("set_fit_threads", &set_fit_threads, py::arg("threads"),
        "Threads an exact fit may use (N >= 768, outside lspbd's parallel loops); 0 = OpenBLAS's own count. "
        "Process-wide.");
  m.def("fit_threads", &fit_threads, "The threads an exact fit uses now.");
  m.def("rms", &rms, py::arg("residuals"));
  m.def(
      "save_lssvm",
      [](const std::filesystem::path& p, const Lssvm& s, std::vector<std::string> in, std::vector<std::string> out) {
        save_lssvm(p, LssvmFile{s, std::move(in), std::move(out)});
      },
      py::arg("path"), py::arg("model"), py::arg("input_names"), py::arg("output_names"));
  m.def(
      "load_lssvm",
      [](const std::filesystem::path& p) {
        LssvmFile f = load_lssvm(p);
        return py::make_tuple(f.model, f.input_names, f.output_names);
      },
      py::arg("path"), "(model, input_names, output_names) of a file written by `lspbd lssvm fit`.");
}

}  // namespace lspbd::python
