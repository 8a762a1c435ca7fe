// `lspbd lasa`: the LASA handwriting benchmark (protocol seds) on the user's copy of the dataset.
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "lspbd/benchmark/lasa.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/io/io.hpp"

namespace lspbd::cli {
namespace {
struct LasaArgs {
  std::string data, out, shapes = "all", methods = "all", protocol = "seds", figures = "auto";
  int threads = 0, start_grid = 10, gmr_max = 10;
  bool quiet = false;
};

void run_lasa(const LasaArgs& a) {
  OutputStage::check_folder(a.out);  // before the benchmark: a bad target costs nothing
  if (a.protocol != "seds") throw InvalidArgument("--protocol: '" + a.protocol + "' is not known (expected seds)");
  check_figures_mode(a.figures);
  const std::filesystem::path dir(a.data);
  const std::vector<std::string> available = lasa_shapes_in(dir);
  std::vector<std::string> shapes = a.shapes == "all" ? available : split_names(a.shapes);
  LasaOptions opt;
  if (a.methods != "all") {
    opt.methods = split_names(a.methods);
    for (const auto& m : opt.methods) {
      try {
        (void)lasa_method(m);  // fail on a typo before any work
      } catch (const InvalidArgument& e) {
        throw InvalidArgument(std::string("--methods: ") + e.what());
      }
    }
  }
  opt.threads = a.threads;
  opt.protocol.start_grid = a.start_grid;
  opt.gmr_max_components = a.gmr_max;
  if (!a.quiet) opt.progress = [](const std::string& line) { std::cerr << "lasa: " << line << "\n"; };
  // Load every shape first, so a typo in --shapes fails before any work.
  std::vector<LasaShape> loaded;
  for (const auto& s : shapes) loaded.push_back(load_lasa_shape(dir, s, opt.protocol));
  std::vector<ShapeResult> results;
  for (const auto& s : loaded) results.push_back(run_lasa_shape(s, opt));

  const std::filesystem::path out(a.out);
  OutputStage stage;  // every file of the run, or none (and no folder) on an error or a signal
  stage.in_parallel(static_cast<int>(results.size()), a.threads,  // 50 MB of text a shape: in parallel
                    [&](int i) { write_lasa_rollouts(stage, out, results[static_cast<size_t>(i)]); });
  nlohmann::json j = to_json(results, opt);
  j["data"] = std::filesystem::absolute(dir).string();
  stage.file(out / "results.json", j.dump(1) + "\n");
  const std::string md = lasa_summary_markdown(results, opt);
  stage.file(out / "summary.md", md);
  stage.commit();
  std::cout << md << "\nresults: " << (out / "results.json").string() << ", " << (out / "summary.md").string()
            << ", rollouts in " << (out / "rollouts").string() << "\n";
  make_figures(a.figures, "lasa", out);
}
}  // namespace

void add_lasa_command(CLI::App& app) {
  auto a = std::make_shared<LasaArgs>();
  auto* cmd = app.add_subcommand("lasa", "Benchmark the methods on the LASA handwriting dataset (your own copy)");
  set_example(cmd, "lspbd lasa --data $LSPBD_LASA_DIR --shapes Angle,CShape --out out/lasa");
  cmd->add_option("--data", a->data, "folder with the LASA .mat files (e.g. $LSPBD_LASA_DIR)")->required();
  cmd->add_option("--out", a->out, "output directory: results.json, summary.md, rollouts/, figures/")->required();
  cmd->add_option("--shapes", a->shapes, "all, or a list such as Angle,CShape")->capture_default_str();
  cmd->add_option("--methods", a->methods,
                  "all (ds1, ds1-vf, ds2, prior-ds1, stable-ds1, gmr), or a list of model kinds (lspbd models), "
                  "each also as <kind>-vf (with the velocity field)")
      ->capture_default_str();
  cmd->add_option("--protocol", a->protocol, "evaluation protocol (seds)")->capture_default_str();
  cmd->add_option("--start-grid", a->start_grid, "grid convergence: N x N starts")
      ->check(whole_range(1, 100))
      ->capture_default_str();
  cmd->add_option("--gmr-max-components", a->gmr_max, "gmr: BIC chooses the number of components in 1..this")
      ->check(whole_range(1, 64))
      ->capture_default_str();
  cmd->add_option("--threads", a->threads, "worker threads (default: every core)")->check(whole_range(0, 256));
  cmd->add_option("--figures", a->figures, "auto (if matplotlib is there), on, off")->capture_default_str();
  cmd->add_flag("--quiet", a->quiet, "no progress lines on stderr");
  cmd->callback([a] { run_lasa(*a); });
}

}  // namespace lspbd::cli
