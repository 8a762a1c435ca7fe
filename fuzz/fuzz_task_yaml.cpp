// The task-file reader on arbitrary bytes (beside a valid demonstrations file).
#include <fstream>

#include "fuzz_util.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/task/task.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const bool demos = [] {
    std::ofstream("/dev/shm/lspbd-fuzz-demos.csv") << "demo,t,x,y,z\n1,0,0,0,0\n1,1,1,1,1\n1,2,2,2,2\n";
    return true;
  }();
  (void)demos;
  const std::string path = lspbd::fuzz::scratch_file("task.yaml", data, size);
  try {
    const lspbd::Task t = lspbd::load_task(path, lspbd::TaskLoad::AllowMissingDemos);
    (void)t;
  } catch (const lspbd::Error&) {
  }
  return 0;
}
