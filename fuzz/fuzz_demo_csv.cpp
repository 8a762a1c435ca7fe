// The demonstration CSV reader on arbitrary bytes.
#include "fuzz_util.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/io/io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = lspbd::fuzz::scratch_file("demos.csv", data, size);
  try {
    const lspbd::Demonstrations d = lspbd::read_demonstrations_csv(path);
    d.validate();  // what the reader returns is always a valid set
    for (const auto& demo : d.demos) (void)lspbd::differentiate(demo, 2);
  } catch (const lspbd::Error&) {
  }
  return 0;
}
