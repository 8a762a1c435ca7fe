#include "lspbd/task/experiment.hpp"

#include "bindings.hpp"

namespace lspbd::python {

void bind_experiment(py::module_& m) {
  py::class_<ExperimentConfig>(m, "ExperimentConfig")
      .def(py::init<>())
      .def_readwrite("name", &ExperimentConfig::name)
      .def_readwrite("about", &ExperimentConfig::about)
      .def_readwrite("model", &ExperimentConfig::model)
      .def_readwrite("model_kind", &ExperimentConfig::model_kind, "a registry kind (empty: model's LS-SVM)")
      .def_readwrite("reproduction", &ExperimentConfig::reproduction)
      .def_readwrite("model_of", &ExperimentConfig::model_of,
                     "an earlier configuration whose model on each draw this one reuses (same kind and settings; "
                     "stable-ds2 on stable-ds1 builds around it); empty: its own training");
  m.def("paper_configs", &paper_configs, py::arg("task"), "The paper's configurations (section 3.2) on a task.");
  m.def("task_space", &task_space, py::arg("task"));
  m.def(
      "run_experiment",
      [](const Task& task, const std::vector<ExperimentConfig>& configs, int draws, int threads) {
        ExperimentResult r;
        {
          py::gil_scoped_release release;
          r = run_experiment(task, configs, ExperimentOptions{draws, threads, {}});
        }
        py::dict out;
        out["results"] = to_python(to_json(r, task));
        out["summary"] = summary_markdown(r, task);
        return out;
      },
      py::arg("task"), py::arg("configs"), py::kw_only(), py::arg("draws") = 10, py::arg("threads") = 0,
      "Runs the configurations over `draws` demonstration draws; returns {'results': <results.json as a dict>, "
      "'summary': <summary.md>}.");
}

}  // namespace lspbd::python
