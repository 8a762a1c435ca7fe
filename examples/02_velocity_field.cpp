// The velocity field (eq. 9-10) on the paper's replica: from each demonstration's start, the second-order DS
// stops short of the target without it (the tremble of the demonstrations) and reaches it with it.
#include <cstdio>
#include <lspbd/reproduce/reproduction.hpp>
#include <lspbd/task/task.hpp>
#include <lspbd/motion/lssvm_model.hpp>

int main(int argc, char** argv) {
  const auto task = lspbd::load_task(argc > 1 ? argv[1] : "examples/paper_task.yaml");
  const auto demos = lspbd::task_demonstrations(task);  // 2 demos at the 2 Hz training rate
  const auto model = lspbd::train(demos, task.model);   // ds2, sigma 300, C 16
  int ok = 0;
  for (const auto& demo : demos.demos) {
    for (double radius : {0.0, 40.0}) {
      lspbd::ReproductionOptions options = task.reproduction;
      options.velocity_field.radius = radius;
      const auto run = lspbd::reproduce(*model, demo.x.row(0).transpose(), options);
      std::printf("demo %d, field R = %2.0f mm: %-9s %6.2f mm from the target\n", demo.id, radius,
                  lspbd::to_string(run.status), run.final_error);
      ok += (radius > 0) == (run.status == lspbd::Status::Converged);
    }
  }
  return ok == 2 * static_cast<int>(demos.demos.size()) ? 0 : 1;
}
