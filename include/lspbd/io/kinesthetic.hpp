#pragma once
// A seeded generator of kinesthetic demonstrations that imitates a person dragging the arm by hand: a smooth
// path through via points (jittered per draw: no two demonstrations are alike), an uneven speed that starts
// and ends at rest, sensor noise, and the repeated aiming at the target that makes an unguarded
// reproduction tremble and stop short of it (paper section 2.3, Fig. 3).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "lspbd/io/demonstrations.hpp"

namespace lspbd {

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
};

//! Demonstrations drawn with `seed`; columns named `names` (3). Deterministic for a given seed.
[[nodiscard]] Demonstrations generate_demonstrations(const KinestheticGenerator& g, unsigned seed,
                                                     const std::vector<std::string>& names);

}  // namespace lspbd
