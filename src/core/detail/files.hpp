#pragma once
// The checks every reader makes before opening a file, so that they all say the same thing.
#include <cstdint>
#include <filesystem>

namespace lspbd::detail {

// Throws InputError "<file>: no such file" or "<file>: is a directory, not a file"; returns the size in bytes
// (0 when it cannot be read).
std::uintmax_t check_input_file(const std::filesystem::path& path);

}  // namespace lspbd::detail
