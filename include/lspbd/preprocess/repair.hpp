#pragma once
// Recording repair, before any smoothing: a kinesthetic recording as it comes has uneven timestamps and
// dropouts, which differencing turns into velocity spikes no model can follow. Each defect is found from the
// demonstration's own statistics (speeds as multiples of its own robust speeds, periods as multiples of its own
// median period: the same decisions for the same recording in millimetres or in metres), repaired on the real
// time axis, and reported. Rules, thresholds and why: docs/design.md, "Recording repair".
#include <Eigen/Core>
#include <string>
#include <vector>

#include "lspbd/io/demonstrations.hpp"

namespace lspbd {

//! A step (sample i-1 to i) is implausible when its speed |dx| / max(dt, local period) exceeds all of
//! `speed_factor` x the demo's high speed, `local_factor` x the local median step speed, and its length exceeds
//! `noise_factor` x the noise of one step. Every threshold is a ratio: nothing depends on the unit.
struct RepairParams {
  double speed_factor = 2.0;  //!< k1: x the demo's high speed (95th percentile of step speeds over its moving part)
  double local_factor = 3.0;  //!< k2: x the median step speed of the `window` steps on each side
  double noise_factor = 5.0;  //!< x the noise of one step (per axis from the MAD of the second differences)
  double gap_factor = 2.5;    //!< k3: a time step above this x the local median period is a gap
  int window = 10;            //!< steps on each side for the local statistics (median speed and period, mean period)
  //! The moving part (where the high speed is taken): from the first sample this share of the demo's extent
  //! away from its start to the last one as far from its end.
  double moving_share = 0.05;
  int max_spike = 20;  //!< samples: the longest excursion that returns and counts as a spike
  int max_hold = 30;   //!< samples: the longest frozen run looked for before a jump
  //! A step of a hold is shorter than this x the median step of the `window` steps before the run.
  double still_share = 0.3;
  //! s on each side of a repaired interval that the bridge across it is fitted to (a quintic in t; 2-4 periods
  //! of the hand's 6-12 Hz tremor, so that it averages out).
  double fit_window = 0.35;
  double max_fill_share = 0.2;  //!< a repaired interval longer than this x the demo's duration refuses the demo
  int min_samples = 20;         //!< demos with fewer samples are not searched for defects (too few statistics)
  bool resample = true;         //!< resample onto a uniform grid at the median period (when the stamps are uneven)
  //! Relative spread of the periods below which the stamps count as uniform (left as they are: no resampling).
  double uniform_tolerance = 1e-6;
};

//! What kind of defect (docs/design.md): a time gap, samples lost with the stamps renumbered (skip), the position
//! frozen then jumping (hold), or samples displaced and coming back (spike).
enum class DefectKind { gap, skip, hold, spike };
[[nodiscard]] const char* defect_name(DefectKind kind) noexcept;

//! One defect found in a recording. Indices and times are the recording's as given.
struct Defect {
  DefectKind kind = DefectKind::gap;
  //! The first sample after the gap or the lost ones (gap, skip); the first frozen (hold) or displaced one (spike).
  Eigen::Index index = 0;
  double time = 0;       //!< s, the recorded stamp of sample `index`
  double size = 0;       //!< units: the jump (skip, hold), the farthest excursion (spike), the move across a gap
  int samples = 0;       //!< missing (gap, skip: estimated), frozen (hold) or displaced (spike) samples
  double lost_time = 0;  //!< s without samples (gap: dt - a period; skip: added back to every later stamp)
  std::string action;    //!< what was done, in words ("7 samples' time restored, interpolated")
};

//! One line for the user: "skip at t = 2.41 s (71.2 units in one sample): 7 samples' time restored, interpolated".
[[nodiscard]] std::string describe(const Defect& defect);

//! What repair_recording found and did for one demonstration.
struct RepairReport {
  int demo = 0;                  //!< the demo's id
  std::vector<Defect> defects;   //!< in time order
  double period = 0;             //!< s, the recorded median period (the grid's period when resampled, to rounding)
  double jitter = 0;             //!< s, the robust spread of the recorded periods (1.4826 x MAD about `period`)
  double high_speed = 0;         //!< units/s, the demo's high speed (95th percentile over its moving part)
  bool resampled = false;        //!< the output lies on a uniform grid that differs from the stamps
  Eigen::Index samples_in = 0;   //!< samples recorded
  Eigen::Index samples_out = 0;  //!< samples returned
};

//! The demonstration with its defects repaired: dropped samples (hold, spike) and missing ones (gap, skip) filled
//! on the real time axis (skips' lost time restored) from a quintic fitted to both sides, cubic Hermite between
//! the other samples; and, when the stamps are uneven or anything was repaired, the whole demo resampled onto a
//! uniform grid from its first to its last stamp at (nearest to) its median period. A clean recording with
//! uniform stamps is returned as it is. Recorded derivatives, if any, are interpolated linearly. Throws
//! InvalidArgument (naming the demo and the time) for a defect that cannot be repaired: a repaired interval over
//! `max_fill_share` of the demo's duration, or a jump the motion around it does not explain. `report`, when
//! given, receives what was found.
[[nodiscard]] Demonstration repair_recording(const Demonstration& demo, const RepairParams& params = {},
                                             RepairReport* report = nullptr);

}  // namespace lspbd
