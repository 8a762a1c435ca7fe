#pragma once
// Small statistics every layer needs.
#include <vector>

namespace lspbd {

//! Median of a set of numbers (0 for none; the mean of the two middle ones for an even count).
[[nodiscard]] double median(std::vector<double> v);
//! The q-quantile (q in [0, 1]) by linear interpolation between order statistics (0 for none).
[[nodiscard]] double quantile(std::vector<double> v, double q);

}  // namespace lspbd
