// The LASA .mat reader (libmatio underneath) on arbitrary bytes.
#include "fuzz_util.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/io/io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = lspbd::fuzz::scratch_file("demos.mat", data, size);
  try {
    (void)lspbd::read_lasa_mat(path);
  } catch (const lspbd::Error&) {
  }
  return 0;
}
