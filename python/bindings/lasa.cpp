#include "lspbd/benchmark/lasa.hpp"

#include "bindings.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/motion/gmr.hpp"
#include "lspbd/learn/model_selection.hpp"
#include "lspbd/motion/stable_ds.hpp"
#include "lspbd/motion/stable_ds2.hpp"

namespace lspbd::python {

void bind_lasa(py::module_& m) {
  py::class_<GmrMotionModel, MotionModel, std::shared_ptr<GmrMotionModel>>(m, "GmrMotionModel",
                                                                           "GMM over [x, xdot] + GMR, a ds1.")
      .def_property_readonly("components", [](const GmrMotionModel& g) { return g.gmm().components(); })
      .def_property_readonly("weights", [](const GmrMotionModel& g) { return g.gmm().weights; })
      .def_property_readonly("means", [](const GmrMotionModel& g) { return g.gmm().means; })
      .def_property_readonly("covariances", [](const GmrMotionModel& g) { return g.gmm().covariances; })
      .def(json_pickle<GmrMotionModel>());
  m.def(
      "train_gmr",
      [](const Demonstrations& d, int min_components, int max_components, std::optional<Eigen::VectorXd> goal,
         unsigned seed) {
        GmrTrainOptions o;
        o.min_components = min_components;
        o.max_components = max_components;
        o.goal = std::move(goal);
        o.em.seed = seed;
        py::gil_scoped_release release;
        return std::shared_ptr<GmrMotionModel>(train_gmr(d, o));
      },
      py::arg("demos"), py::kw_only(), py::arg("min_components") = 1, py::arg("max_components") = 10,
      py::arg("goal") = py::none(), py::arg("seed") = 1, "GMM by EM with K chosen by BIC, then GMR xdot = E[xdot|x].");

  py::class_<StableDsModel, MotionModel, std::shared_ptr<StableDsModel>>(
      m, "StableDsModel", "ds1: linear attractor + no-bias LS-SVM residual, optionally CLF-corrected.")
      .def_property_readonly("attractor", &StableDsModel::attractor)
      .def_property_readonly("residual", &StableDsModel::residual, py::return_value_policy::reference_internal)
      .def_property_readonly("has_clf", [](const StableDsModel& s) { return s.clf().has_value(); })
      .def(
          "clf_value",
          [](const StableDsModel& s, const Eigen::VectorXd& x_G) {
            if (!s.clf()) throw py::value_error("this model has no CLF");
            if (x_G.size() != s.dim()) throw py::value_error("clf_value: x has the wrong size");
            Eigen::VectorXd g(s.dim());
            const double v = s.clf()->value_gradient(x_G, g);
            return py::make_tuple(v, g);
          },
          py::arg("x"), "(V, grad V) of the learned CLF at x, in the goal frame.")
      .def(json_pickle<StableDsModel>());
  m.def(
      "train_stable_ds",
      [](const Demonstrations& d, bool prior, bool clf, std::optional<double> sigma, std::optional<double> C,
         std::optional<Eigen::VectorXd> goal, int threads) {
        StableDsOptions o;
        o.prior = prior;
        o.clf = clf;
        if (sigma || C) {
          if (!(sigma && C)) throw py::value_error("train_stable_ds: give both sigma and C, or neither");
          o.lssvm = LssvmParams{*sigma, *C, false};
        }
        o.goal = std::move(goal);
        o.threads = threads;
        py::gil_scoped_release release;
        StableDsReport rep;
        std::shared_ptr<StableDsModel> model = train_stable_ds(d, o, &rep);
        return std::make_pair(model, rep);
      },
      py::arg("demos"), py::kw_only(), py::arg("prior") = true, py::arg("clf") = false, py::arg("sigma") = py::none(),
      py::arg("C") = py::none(), py::arg("goal") = py::none(), py::arg("threads") = 0,
      "Trains the stabilised DS; sigma and C by leave-one-demonstration-out unless given. Returns (model, report).");
  py::class_<StableDs2Model, MotionModel, std::shared_ptr<StableDs2Model>>(
      m, "StableDs2Model", "ds2 whose velocity tracks a stable ds1 exactly: xddot = -K (xdot - f) + J_f xdot.")
      .def_property_readonly("gain", &StableDs2Model::gain)
      .def_property_readonly("velocity_model", &StableDs2Model::velocity_model, py::return_value_policy::reference_internal)
      .def(json_pickle<StableDs2Model>());
  py::class_<StableDsReport>(m, "StableDsReport")
      .def_readonly("lssvm", &StableDsReport::lssvm)
      .def_readonly("lodo_rms", &StableDsReport::lodo_rms)
      .def_readonly("on_edge", &StableDsReport::on_edge)
      .def_readonly("margin", &StableDsReport::margin)
      .def_readonly("violated_share", &StableDsReport::violated_share)
      .def_readonly("clf_terms", &StableDsReport::clf_terms);

  m.def(
      "select_by_block_cv",
      [](const Eigen::Ref<const Eigen::MatrixXd>& X, const Eigen::Ref<const Eigen::MatrixXd>& Y,
         const std::vector<int>& block, std::vector<double> sigmas, std::vector<double> Cs, bool bias, int threads,
         const std::string& method, const std::string& search, int screen_samples) {
        GridSearchOptions o;
        if (search == "refine") {
          o.search = GridStrategy::Refine;
        } else if (search == "grid") {
          o.search = GridStrategy::Grid;
        } else {
          throw lspbd::InvalidArgument("select_by_block_cv: search must be refine or grid, got '" + search + "'");
        }
        o.screen_samples = screen_samples;
        if (method == "auto") {
          o.method = GridCv::Auto;
        } else if (method == "per-point") {
          o.method = GridCv::PerPoint;
        } else if (method == "shared-eigen") {
          o.method = GridCv::SharedEigen;
        } else {
          throw lspbd::InvalidArgument("select_by_block_cv: method must be auto, per-point or shared-eigen, got '" +
                                       method + "'");
        }
        o.sigmas = std::move(sigmas);
        o.Cs = std::move(Cs);
        o.bias = bias;
        o.threads = threads;
        GridSearchResult r;
        {
          py::gil_scoped_release release;
          r = select_by_block_cv(X, Y, block, o);
        }
        py::list pts;
        for (const auto& p : r.points) pts.append(py::make_tuple(p.params.sigma, p.params.C, p.score));
        py::dict d;
        d["best"] = r.best;
        d["best_score"] = r.best_score;
        d["on_edge"] = r.on_edge;
        d["points"] = pts;
        d["screen_stride"] = r.screen_stride;
        return d;
      },
      py::arg("X"), py::arg("Y"), py::arg("block"), py::kw_only(), py::arg("sigmas"), py::arg("Cs"),
      py::arg("bias") = true, py::arg("threads") = 0, py::arg("method") = "auto", py::arg("search") = "refine",
      py::arg("screen_samples") = GridSearchOptions{}.screen_samples,
      "sigma and C by leave-one-block-out error over a grid that grows past an edge; {best, best_score, on_edge, "
      "points: [(sigma, C, score)] (the exactly scored ones), screen_stride}. method: 'per-point' (refits or the "
      "closed form at every point), 'shared-eigen' (one eigendecomposition of K per sigma serves every C) or 'auto' "
      "(the cheaper by a cost model). search: 'refine' (the grid on every k-th sample of each block, k the least "
      "leaving at most screen_samples, then exact descents from its minima) or 'grid' (every point exactly).");

  m.def("velocity_rmse", &velocity_rmse, py::arg("pred"), py::arg("ref"),
        "Mean over rows of sqrt(mean over columns of (pred - ref)^2).");
  m.def("velocity_direction_error", &velocity_direction_error, py::arg("pred"), py::arg("ref"),
        "e_dot: mean |1 - cos angle|, rows with a zero vector skipped.");
  m.def("dtw_distance", &dtw_distance, py::arg("a"), py::arg("b"), "DTW distance (summed Euclidean costs).");
  m.def("swept_error_area", &swept_error_area, py::arg("a"), py::arg("b"), "Swept error area of two paths.");
  m.def(
      "load_lasa_shape",
      [](const std::filesystem::path& dir, const std::string& name) {
        const LasaShape s = load_lasa_shape(dir, name);
        return py::make_tuple(s.train, s.test, s.goal);
      },
      py::arg("dir"), py::arg("name"), "(train, test, goal) of a LASA shape under protocol seds.");
}

}  // namespace lspbd::python
