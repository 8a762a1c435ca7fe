#pragma once
// Demonstration preprocessing, between reading and learning: kinesthetic recordings carry sensor noise
// (which differencing amplifies: by 1/dt for velocities, 1/dt^2 for accelerations), rest before the motion
// starts and after it ends (where the demonstrator's hand trembles at the target: the paper's section 2.3),
// and ends that miss the common goal by a few millimetres; as they come, they also have uneven stamps and
// dropouts (repair.hpp), repaired first. Each step can be switched off.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "lspbd/io/demonstrations.hpp"
#include "lspbd/preprocess/repair.hpp"

namespace lspbd {

//! Savitzky-Golay smoothing: every sample replaced by the value at its own time of the least-squares
//! polynomial of degree `order` over the `window` samples around it (shifted inward at the ends, so every
//! fit has `window` samples). Exact on polynomials up to `order`; uneven sampling handled (fits in t).
struct SmoothingParams {
  int window = 0;  //!< samples, odd, > order; 0: from the sample rate (smoothing_window)
  int order = 3;   //!< polynomial degree, >= 1
};

//! Positions of `demo` smoothed (velocities and accelerations recorded in the demo are dropped: they
//! would no longer match the positions). A demo too short for the automatic window is returned as it is.
//! Throws InvalidArgument on a bad explicit window or order.
[[nodiscard]] Demonstration smooth_positions(const Demonstration& demo, const SmoothingParams& params);

//! The stated window rule: the odd sample count closest to 0.15 s of samples, at least order + 2 (and 5),
//! at most a fifth of the demo's samples (rounded down to odd). 0.15 s keeps a human reach of 1-5 s (its
//! motion spans frequencies below about 2 Hz) while averaging 15 samples of noise at 100 Hz.
[[nodiscard]] int smoothing_window(const Demonstration& demo, int order);

//! Rest trimming: the leading samples within `rest_share` of the demo's extent (its largest distance from
//! its first position) of the first position are cut, and the trailing ones as close to the last position;
//! the last resting sample before the motion and the first after it stay, so it starts and ends at rest.
//! Displacement, not speed, decides: a resting hand's differenced speed jitters with the sensor noise.
struct TrimParams {
  double rest_share = 0.005;  //!< of the demo's extent; in [0, 0.5)
};

//! The demo without its rest at the start and end (a demo that would keep fewer than 3 samples is kept whole).
[[nodiscard]] Demonstration trim_rest(const Demonstration& demo, const TrimParams& params);

//! Moves the end of `demo` onto `goal` without moving its start: sample i is shifted by
//! s_i (goal - x_last), s_i the share of the demo's path length covered at sample i (0 at the start, 1 at
//! the end), so that the shift grows along the motion and every demo ends exactly at the common goal.
[[nodiscard]] Demonstration align_end(const Demonstration& demo, const Eigen::Ref<const Eigen::VectorXd>& goal);

//! The stated training-rate rule, for when the user gives none: about `samples_per_demo` samples over the
//! median demo's duration, never above the recorded rate, rounded to a whole Hz (at least 1). 100 samples
//! resolve a human reach (its motion is below about 2 Hz, so even a 5 s reach is sampled at 20 Hz, ten times
//! its content) and keep an exact LS-SVM over a few demos at a few hundred pairs; differencing over the longer
//! period also divides the velocity noise by the downsampling factor.
[[nodiscard]] double suggest_training_rate(const Demonstrations& demos, int samples_per_demo = 100);

//! What preprocess() does, in this order; each on by default and switchable off.
struct PreprocessOptions {
  //! First, on the recording as given: dropouts and outliers repaired, uneven stamps resampled (repair.hpp).
  bool repair = true;
  RepairParams repairing{};
  bool smooth = true;
  SmoothingParams smoothing{};
  bool trim = true;
  TrimParams trimming{};
  bool align_goal = true;
  //! The goal the ends are aligned to; default: where the demonstrators came to rest, the mean of the
  //! smoothed demos' last positions (before trimming).
  std::optional<Eigen::VectorXd> goal;
};

//! What preprocess() did, for the report a command prints.
struct PreprocessReport {
  //! Per demo, what the repair found and did (empty when not repaired).
  std::vector<RepairReport> repairs;
  int window = 0;                  //!< smoothing window used (samples; the first demo's)
  std::vector<int> trimmed_start;  //!< samples cut at the start, per demo
  std::vector<int> trimmed_end;    //!< and at the end
  std::vector<double> end_offset;  //!< distance from each demo's end to the goal before alignment, units
  Eigen::VectorXd goal;            //!< the goal the ends were aligned to (empty when not aligned)
  //! One line per step done ("smoothed: Savitzky-Golay, cubic, 15 samples (0.15 s)"), for the user: first one per
  //! demo with defects ("demo 3: skip at t = 2.41 s (71.2 units in one sample): 7 samples' time restored (0.07 s),
  //! interpolated") and a summary of the repair, when it found or changed anything.
  [[nodiscard]] std::vector<std::string> lines(const std::vector<std::string>& names) const;
};

//! Repairs, smooths, trims and aligns a set of demonstrations (validated first: InvalidArgument; a demo the repair
//! refuses: InvalidArgument naming it and the time).
[[nodiscard]] Demonstrations preprocess(const Demonstrations& demos, const PreprocessOptions& options,
                                        PreprocessReport* report = nullptr);

}  // namespace lspbd
