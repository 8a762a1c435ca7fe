// A LASA handwriting shape (bring your own copy of the dataset: its licence forbids redistribution):
// a first-order DS from demos 1-4, reproduced from the starts of demos 5-7. Skips when the data is absent.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <lspbd/io/io.hpp>
#include <lspbd/reproduce/reproduction.hpp>
#include <lspbd/motion/lssvm_model.hpp>

int main(int argc, char** argv) {
  const char* env = std::getenv("LSPBD_LASA_DIR");
  const std::filesystem::path dir = argc > 1 ? argv[1] : env ? env : "../shared/data/lasa";
  const auto file = dir / "CShape.mat";
  if (!std::filesystem::exists(file)) {
    std::printf("skipped: %s not found (set LSPBD_LASA_DIR to your copy of the LASA dataset)\n", file.c_str());
    return 0;
  }
  auto all = lspbd::read_demonstrations(file);
  lspbd::Demonstrations train_set{all.names, {all.demos.begin(), all.demos.begin() + 4}};
  const auto model = lspbd::train(train_set, {lspbd::ModelType::FirstOrderDs, {5.0, 100.0}, std::nullopt, 2});
  lspbd::ReproductionOptions options;
  options.velocity_field.radius = 5;  // mm
  int converged = 0;
  for (size_t k = 4; k < all.demos.size(); ++k) {
    const auto run = lspbd::reproduce(*model, all.demos[k].x.row(0).transpose(), options);
    std::printf("CShape demo %d: %s, %.2f mm from the target after %.2f s\n", all.demos[k].id,
                lspbd::to_string(run.status), run.final_error, run.trajectory.t(run.trajectory.t.size() - 1));
    converged += run.status == lspbd::Status::Converged;
  }
  return converged > 0 ? 0 : 1;
}
