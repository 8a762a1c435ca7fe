#pragma once
// Kinesthetic demonstrations: L trajectories, each with sample times and n-D positions, optionally with
// recorded velocities and accelerations (as in the LASA files). Derivatives follow the paper (text under
// eq. 6): backward differences xdot_i = (x_i - x_{i-1}) / (t_i - t_{i-1}), and the same again for xddot.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace lspbd {

//! One demonstrated trajectory. Rows are samples.
struct Demonstration {
  int id = 0;             //!< the demo's id in its source file
  Eigen::VectorXd t;      //!< N sample times, s, strictly increasing
  Eigen::MatrixXd x;      //!< N x d positions, user units
  Eigen::MatrixXd xdot;   //!< N x d recorded velocities, or empty (then differenced)
  Eigen::MatrixXd xddot;  //!< N x d recorded accelerations, or empty (then differenced)

  [[nodiscard]] Eigen::Index samples() const noexcept { return t.size(); }
};

//! The demonstrator's pace as recorded (at the recording's rate, after repair and smoothing), kept through
//! downsampling: a model learnt at a lower training rate still reproduces at the recorded rate and pace.
struct RecordedPace {
  double sample_period = 0;     //!< s, the recording's median sampling period
  double peak_speed = 0;        //!< units/s
  double acceleration_p99 = 0;  //!< units/s^2, the 99th percentile of |acceleration| over the samples
};

//! The pace of `demos`: the largest speed and the 99th percentile of the acceleration's norm, from central
//! differences over about 50 ms (a few samples at 100 Hz: noise is not pace), and the median sampling period.
//! A set of demonstrations of one task, all in the same coordinates.
struct Demonstrations {
  std::vector<std::string> names;  //!< d position column names
  std::vector<Demonstration> demos;
  //! The positions' length unit ("mm", "m", ...; "" when not stated). Only reported: every default derived
  //! from the demonstrations is relative to their own scale, so no rule depends on it.
  std::string unit;
  //! Set by training from the recording before downsampling (measure_pace); unset: the pace of these samples.
  std::optional<RecordedPace> recorded_pace;

  [[nodiscard]] Eigen::Index dim() const noexcept { return static_cast<Eigen::Index>(names.size()); }
  //! Mean over all demos of (t_last - t_first) / (N - 1), s.
  [[nodiscard]] double mean_sampling_period() const;
  //! Longest demo duration, s.
  [[nodiscard]] double longest_duration() const;
  //! Mean of the demos' last positions (the default goal).
  [[nodiscard]] Eigen::VectorXd mean_final_position() const;
  //! Throws InvalidArgument naming the demo and sample when the set is not usable
  //! (no demos, < 3 samples, sizes, non-finite values, t not strictly increasing).
  void validate() const;
};

//! The pace of `demos`: the largest speed and the 99th percentile of the acceleration's norm, from central
//! differences over about 50 ms (a few samples at 100 Hz: noise is not pace), and the median sampling period.
[[nodiscard]] RecordedPace measure_pace(const Demonstrations& demos);

//! A length unit a file may state: 1-16 ASCII letters, digits or '_' ("mm", "m", "in").
[[nodiscard]] bool is_unit_name(std::string_view name) noexcept;

//! Keeps samples 0, factor, 2 factor, ... of one demonstration, with its recorded derivatives (if any);
//! throws InvalidArgument for a factor < 1.
[[nodiscard]] Demonstration downsample(const Demonstration& d, int factor);
//! Every demonstration downsampled (a uniform training rate), recorded derivatives dropped: training
//! differences the kept samples at the new rate.
[[nodiscard]] Demonstrations downsample(const Demonstrations& demos, int factor);
//! Downsampled to `rate` Hz (the nearest whole factor of the recording rate); rate <= 0: as recorded.
[[nodiscard]] Demonstrations at_training_rate(const Demonstrations& recorded, double rate);

//! Aligned kinematic samples of one demonstration after differencing: row k holds t, x, xdot, xddot of
//! the same sample. Columns of derivatives beyond the requested order are empty.
struct Kinematics {
  Eigen::VectorXd t;
  Eigen::MatrixXd x;
  Eigen::MatrixXd xdot;
  Eigen::MatrixXd xddot;
};

//! Samples of `demo` with derivatives up to `order` (0, 1 or 2), then every `stride`-th sample kept.
//! Backward differences leave the first `order` samples without a value: they are dropped. Recorded
//! derivatives are used as they are, and then no sample is dropped.
[[nodiscard]] Kinematics differentiate(const Demonstration& demo, int order, int stride = 1);

}  // namespace lspbd
