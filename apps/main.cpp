// lspbd command-line tool. Exit codes: 0 ok, 2 usage, 3 bad input, 1 internal error.
#include <malloc.h>

#include <iostream>

#include "commands.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/io/cleanup.hpp"

int main(int argc, char** argv) {
  // Model selection allocates and frees kernel matrices of tens of MB many times over; glibc would map each
  // afresh (or trim the heap after it) and page-fault every byte in again: a third of `train`'s selection time.
  // Kept on the heap up to 256 MiB, the pages are reused; the peak stays what the largest fit needs.
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  lspbd::remove_staged_outputs_on_signals();  // SIGINT/SIGTERM leave no temporary file or half-made folder
  CLI::App app{"lspbd: teach a robot arm a task from a few demonstrations (LS-SVM programming by demonstration)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "lspbd 0.1.0");
  lspbd::cli::add_lssvm_commands(app);
  lspbd::cli::add_train_command(app);
  lspbd::cli::add_models_command(app);
  lspbd::cli::add_predict_command(app);
  lspbd::cli::add_reproduce_command(app);
  lspbd::cli::add_generate_demos_command(app);
  lspbd::cli::add_experiment_command(app);
  lspbd::cli::add_tune_command(app);
  lspbd::cli::add_lasa_command(app);
  lspbd::cli::add_view_command(app);
#ifdef LSPBD_WITH_ROBOT
  lspbd::cli::add_arm_commands(app);
  lspbd::cli::add_simulate_command(app);
#endif
  lspbd::cli::add_completion_command(app);
  lspbd::cli::strict_numbers(app);
  // CLI11 would report a missing required option before an unknown one, and never suggests a name.
  if (const std::string wrong = lspbd::cli::check_names(app, argc, argv); !wrong.empty()) {
    std::cerr << "lspbd: error: " << wrong << "\n";
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  } catch (const lspbd::Error& e) {
    std::cerr << "lspbd: error: " << e.what() << "\n";
    return 3;
  } catch (const std::exception& e) {
    std::cerr << "lspbd: internal error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
