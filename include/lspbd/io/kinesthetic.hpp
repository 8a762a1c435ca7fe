#pragma once
// A seeded generator of kinesthetic demonstrations that imitates a person dragging the arm by hand: a smooth
// path through via points (jittered per draw: no two demonstrations are alike), an uneven speed that starts
// and ends at rest, sensor noise, and the repeated aiming at the target that makes an unguarded
// reproduction tremble and stop short of it (paper section 2.3, Fig. 3).
//
// On request it adds the artefacts of a real recording: hand tremor, jittered timestamps, sample dropouts
// of four kinds, and a length unit other than the task's. They are all off by default, and with them off
// a seed draws the same demonstrations, bit for bit, as before they existed. Each artefact draws from its
// own random stream: turning one on leaves the path, the noise and every other artefact as they were.
#include <Eigen/Core>
#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "lspbd/io/demonstrations.hpp"

namespace lspbd {

//! What a recording does for the samples of a dropout.
enum class DropoutKind {
  Gap,    //!< the samples are missing; the timestamps show the gap
  Skip,   //!< the samples are missing and the timestamps renumbered: the position jumps within one period
  Hold,   //!< the position is frozen at the last good sample, the timestamps go on; then it jumps
  Spike,  //!< the samples are displaced by one large random offset, then back
  Mixed,  //!< each dropout draws one of the four above
};
[[nodiscard]] const char* to_string(DropoutKind kind) noexcept;
//! Inverse of to_string ("gap", "skip", "hold", "spike", "mixed"); throws InvalidArgument naming them.
[[nodiscard]] DropoutKind dropout_kind_from_string(std::string_view name);

struct KinestheticGenerator {
  std::vector<std::vector<Eigen::Vector3d>> paths;  //!< via points of each demonstration; the last is the target
  double rate = 100.0;                              //!< recording rate, Hz
  double speed = 30.0;                              //!< mean speed along the path, units/s
  double speed_variation = 0.3;                     //!< relative amplitude of the smooth speed changes (0..0.7)
  double ramp = 2.0;                                //!< s to start from rest and to come to rest
  //! sd of each inner via point's displacement per draw, per axis, units (a hand varies less in height)
  Eigen::Vector3d via_jitter = Eigen::Vector3d(1.0, 5.0, 5.0);
  double noise = 0.2;                           //!< sensor noise sd, units
  std::vector<double> tremble{15.0, 8.0, 4.0};  //!< amplitudes of the re-aims at the target (overshoot first)
  double tremble_duration = 1.2;                //!< s per re-aim
  double hold = 0.5;                            //!< s held at the target at the end
  unsigned seed = 1;                            //!< the draw written to the task's demonstration file

  // The artefacts of a real recording; every one off by default.
  //! Hand tremor, sd per axis, units: per demonstration 2 or 3 sinusoids at 6-12 Hz, random amplitudes and
  //! a random phase per axis, on every sample (the last one too: the hand holds the arm to the end).
  double tremor = 0.0;
  //! sd of the recorded timestamps around the true, uniform sampling times, s (the positions are those of
  //! the true times). The first stamp stays 0; each stamp is kept >= 0.2 nominal periods after the one
  //! before it.
  double timestamp_jitter = 0.0;
  int dropouts = 0;                           //!< sample dropouts per demonstration (0 = none)
  std::array<int, 2> dropout_samples{3, 15};  //!< samples per dropout, [min, max], drawn uniformly
  DropoutKind dropout_kind = DropoutKind::Mixed;
  //! A spike's displacement, units, [min, max]: drawn uniformly, in a random direction.
  std::array<double, 2> spike_offset{25.0, 150.0};
  //! Every written position (noise and tremor included) is multiplied by it: 0.001 writes a task stated
  //! in mm in metres, the same recording as at 1 for the same seed.
  double length_scale = 1.0;
};

//! Demonstrations drawn with `seed`; columns named `names` (3). Deterministic for a given seed.
[[nodiscard]] Demonstrations generate_demonstrations(const KinestheticGenerator& g, unsigned seed,
                                                     const std::vector<std::string>& names);

//! One dropout of a drawn recording, as it was made.
struct GeneratedDropout {
  DropoutKind kind = DropoutKind::Gap;  //!< never Mixed: the kind drawn
  //! Gap, Skip: the index (in the written demonstration) of the first sample after the missing ones;
  //! Hold, Spike: the index of the first frozen or displaced sample.
  Eigen::Index sample = 0;
  int samples = 0;  //!< samples missing, frozen or displaced
};

//! The demonstrations and, per demonstration, the dropouts made in it (in time order).
struct GeneratedRecording {
  Demonstrations demos;
  std::vector<std::vector<GeneratedDropout>> dropouts;
};

//! generate_demonstrations with the record of the dropouts it made (the same demonstrations).
[[nodiscard]] GeneratedRecording generate_recording(const KinestheticGenerator& g, unsigned seed,
                                                    const std::vector<std::string>& names);

}  // namespace lspbd
