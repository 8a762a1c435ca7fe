#pragma once
// The old private names of the public pool (lspbd/core/parallel.hpp), for src/benchmark/lasa.cpp until its
// split lands; new code includes the public header.
#include "lspbd/core/parallel.hpp"

namespace lspbd::detail {
using lspbd::in_parallel_for;
using lspbd::parallel_for;
}  // namespace lspbd::detail
