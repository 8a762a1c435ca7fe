#pragma once
// The check after training: does the model reproduce from where the user will start it? Reproductions from
// every demonstration's own start and from a ring of starts around each, toward the model's goal; the ones
// that do not converge are named, so that a command can warn before the user finds out on the robot.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "lspbd/io/demonstrations.hpp"
#include "lspbd/motion/motion_model.hpp"
#include "lspbd/reproduce/options.hpp"

namespace lspbd {

struct ConvergenceCheckOptions {
  int ring_points = 8;             //!< starts on the ring around each demo's start (0: the starts alone)
  double ring_radius_share = 0.1;  //!< ring radius = this share of the start's distance from the goal
  ReproductionOptions reproduction{};  //!< how each start is reproduced (defaults from the model)
  int threads = 0;                 //!< 0: every core
};

//! One start of the check and how its reproduction ended.
struct StartCheck {
  std::string label;  //!< "demo 3 start", "demo 3 ring 5/8"
  Eigen::VectorXd start;
  Status status = Status::Running;
  double final_error = 0;  //!< units
};

struct ConvergenceCheck {
  std::vector<StartCheck> starts;
  [[nodiscard]] int failed() const noexcept;  //!< starts that did not converge
  //! One line per failed start ("demo 3 ring 5/8 at (1, 2, 3): stalled 12.4 from the goal"), none when all converged.
  [[nodiscard]] std::vector<std::string> warnings() const;
};

//! Reproduces from each demo's first position and from `ring_points` starts around it: in 2-D on the circle
//! around the start; in 3-D and up on a circle in the plane through the start normal to its direction to the
//! goal (every ring start at least as far from the goal as the start itself). Throws InvalidArgument
//! on bad options or demos of another dimension.
[[nodiscard]] ConvergenceCheck check_convergence(const MotionModel& model, const Demonstrations& demos,
                                                 const ConvergenceCheckOptions& options = {});

}  // namespace lspbd
