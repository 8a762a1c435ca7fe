#include "lspbd/motion/motion_model.hpp"

#include "bindings.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/motion/lssvm_model.hpp"

namespace lspbd::python {

void bind_motion_model(py::module_& m) {
  py::enum_<ModelType>(m, "ModelType", "The formalism a motion model encodes.")
      .value("PositionRecursion", ModelType::PositionRecursion, "eq. 1")
      .value("FirstOrderDs", ModelType::FirstOrderDs, "eq. 2")
      .value("SecondOrderDs", ModelType::SecondOrderDs, "eq. 2, 7, 8");
  m.def("model_type_from_string", &model_type_from_string, py::arg("name"), "'position', 'ds1' or 'ds2'.");

  py::class_<TrainOptions>(m, "TrainOptions")
      .def(py::init([](ModelType type, double sigma, double C, std::optional<Eigen::VectorXd> goal, int stride) {
             return TrainOptions{type, {sigma, C}, std::move(goal), stride};
           }),
           py::arg("type") = ModelType::SecondOrderDs, py::arg("sigma") = 1.0, py::arg("C") = 1.0,
           py::arg("goal") = py::none(), py::arg("stride") = 1)
      .def_readwrite("type", &TrainOptions::type)
      .def_readwrite("lssvm", &TrainOptions::lssvm)
      .def_readwrite("goal", &TrainOptions::goal)
      .def_readwrite("stride", &TrainOptions::stride);

  py::class_<DemoSummary>(m, "DemoSummary")
      .def_readonly("sample_period", &DemoSummary::sample_period)
      .def_readonly("stride", &DemoSummary::stride)
      .def_readonly("longest_duration", &DemoSummary::longest_duration)
      .def_readonly("mean_speed", &DemoSummary::mean_speed)
      .def_readonly("extent", &DemoSummary::extent)
      .def_readonly("peak_speed", &DemoSummary::peak_speed)
      .def_readonly("acceleration_p99", &DemoSummary::acceleration_p99)
      .def_readonly("unit", &DemoSummary::unit);

  py::class_<MotionModel, std::shared_ptr<MotionModel>>(m, "MotionModel",
                                                        "A trained motion model in a goal frame (immutable).")
      .def_property_readonly("type", &MotionModel::type)
      .def_property_readonly("dim", &MotionModel::dim)
      .def_property_readonly("state_dim", &MotionModel::state_dim)
      .def_property_readonly("output_dim", &MotionModel::output_dim)
      .def_property_readonly("names", &MotionModel::names)
      .def_property_readonly("goal", &MotionModel::goal)
      .def_property_readonly("demos", &MotionModel::demos)
      .def_property_readonly("recursion_step", &MotionModel::recursion_step)
      .def_property_readonly("input_names", &MotionModel::input_names)
      .def_property_readonly("output_names", &MotionModel::output_names)
      .def("evaluate_rows", &MotionModel::evaluate_rows, py::arg("X"),
           "f at every row of X (absolute coordinates; ds2: positions then velocities).")
      .def(
          "evaluate_into",
          [](const MotionModel& s, const Eigen::Ref<const Eigen::VectorXd>& state, Eigen::Ref<Eigen::VectorXd> out,
             std::optional<Eigen::VectorXd> goal) {
            if (state.size() != s.state_dim() || out.size() != s.output_dim() || (goal && goal->size() != s.dim()))
              throw py::value_error("evaluate_into: state, out (and goal) have the wrong sizes");
            s.evaluate(state, goal ? *goal : s.goal(), out);
          },
          py::arg("state"), py::arg("out").noconvert(), py::arg("goal") = py::none(),
          "f(state) into `out` in place, toward `goal` (default: the trained goal).")
      .def("to_json", [](const MotionModel& s) { return to_python(s.to_json()); });

  py::class_<LssvmMotionModel, MotionModel, std::shared_ptr<LssvmMotionModel>>(m, "LssvmMotionModel")
      .def_property_readonly("regressor", &LssvmMotionModel::regressor, py::return_value_policy::reference_internal)
      .def(json_pickle<LssvmMotionModel>());

  m.def(
      "train",
      [](const Demonstrations& demos, const TrainOptions& options) {
        py::gil_scoped_release release;
        return std::shared_ptr<LssvmMotionModel>(train(demos, options));
      },
      py::arg("demos"), py::arg("options"), "Train an LS-SVM motion model.");
  m.def(
      "train",
      [](const Demonstrations& demos, const std::string& type, double sigma, double C,
         std::optional<Eigen::VectorXd> goal, int stride) {
        const TrainOptions o{model_type_from_string(type), {sigma, C}, std::move(goal), stride};
        py::gil_scoped_release release;
        return std::shared_ptr<LssvmMotionModel>(train(demos, o));
      },
      py::arg("demos"), py::kw_only(), py::arg("type"), py::arg("sigma"), py::arg("C"), py::arg("goal") = py::none(),
      py::arg("stride") = 1, "train(demos, type='ds2', sigma=60, C=1000): the same as `lspbd train`.");

  py::class_<TrainingPairs>(m, "TrainingPairs")
      .def_readonly("X", &TrainingPairs::X)
      .def_readonly("Y", &TrainingPairs::Y)
      .def_readonly("block", &TrainingPairs::block);
  m.def("training_pairs", &training_pairs, py::arg("demos"), py::arg("type"), py::arg("goal"), py::arg("stride") = 1);
  m.def(
      "save_motion_model",
      [](const std::filesystem::path& path, const MotionModel& model) { save_motion_model(path, model); },
      py::arg("path"), py::arg("model"));
  m.def(
      "load_motion_model",
      [](const std::filesystem::path& p) { return std::shared_ptr<MotionModel>(load_motion_model(p)); },
      py::arg("path"));
}

}  // namespace lspbd::python
