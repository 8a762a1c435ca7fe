// The README's example: learn the bundled 2-D task with the second-order DS and reproduce it from a new start.
#include <cstdio>
#include <lspbd/io/io.hpp>
#include <lspbd/reproduce/reproduction.hpp>
#include <lspbd/motion/lssvm_model.hpp>

int main(int argc, char** argv) {
  const char* file = argc > 1 ? argv[1] : "examples/demos_2d.csv";
  auto demos = lspbd::read_demonstrations(file);  // demo,t,x,y
  auto model = lspbd::train(demos, {lspbd::ModelType::SecondOrderDs, {/*sigma*/ 60, /*C*/ 1000}});
  lspbd::ReproductionOptions options;
  options.velocity_field.radius = 10;  // eq. 9-10, mm
  auto run = lspbd::reproduce(*model, Eigen::Vector2d(-120, 60), options);
  std::printf("%s, %.2f mm from the goal after %.2f s\n", lspbd::to_string(run.status), run.final_error,
              run.trajectory.t(run.trajectory.t.size() - 1));
  return run.status == lspbd::Status::Converged ? 0 : 1;
}
