#pragma once
// How faithfully a model reproduces what was demonstrated: the reproduction from each demonstration's own
// start against that demonstration (mean closest-point distance, whatever the timing), measured against how
// far the demonstrator's own repetitions lie apart (the distance from the demonstration to its nearest sibling).
// A ratio of 1 is a reproduction as close to a demonstration as another demonstration of the same motion.
// Leave-one-demonstration-out (lodo_fidelity) learns without the demonstration it then follows: the figure
// training selects by and reports as the fidelity to expect from a new start.
#include <Eigen/Core>
#include <functional>
#include <memory>
#include <vector>

#include "lspbd/io/demonstrations.hpp"
#include "lspbd/motion/motion_model.hpp"
#include "lspbd/reproduce/options.hpp"

namespace lspbd {

struct FidelityOptions {
  //! How each demonstration's start is reproduced; a velocity field radius of 0 takes suggested_field_radius,
  //! as `lspbd reproduce` does.
  ReproductionOptions reproduction{};
  int threads = 0;  //!< 0: every core (the result does not depend on it)
  //! lodo_fidelity: at most this many demonstrations are left out, spread evenly over them (0: every one).
  int max_folds = 0;
  //! Each demonstration's distance to its nearest sibling (sibling_distances of the same demonstrations), when
  //! the caller has them already: ranking candidates on the same demonstrations needs them once. Empty: computed.
  std::vector<double> siblings;
};

//! One demonstration's figures, position units.
struct DemoFidelity {
  int demo = 0;            //!< index into the demonstrations
  double distance = 0;     //!< mean closest-point distance from the reproduction to the demonstration
  double sibling = 0;      //!< mean closest-point distance from the demonstration to its nearest sibling
  bool converged = false;  //!< the reproduction converged
};

struct FidelityScore {
  std::vector<DemoFidelity> demos;
  //! Mean over the demonstrations of distance / sibling (+inf when a sibling distance is 0, NaN when none).
  [[nodiscard]] double ratio() const noexcept;
  //! Mean distance, position units.
  [[nodiscard]] double distance() const noexcept;
  //! Every reproduction converged.
  [[nodiscard]] bool all_converged() const noexcept;
};

//! For each demonstration, the mean closest-point distance to its nearest sibling (one demonstration: 0).
[[nodiscard]] std::vector<double> sibling_distances(const Demonstrations& demos, int threads = 0);

//! The trained model from each demonstration's start toward the model's goal. Throws InvalidArgument on a
//! dimension mismatch.
[[nodiscard]] FidelityScore reproduction_fidelity(const MotionModel& model, const Demonstrations& demos,
                                                  const FidelityOptions& options = {});

//! A model learnt without each demonstration in turn (`learn` on the others), from that demonstration's start:
//! the fidelity to expect from a start no demonstration began at. Needs at least 2 demonstrations.
using DemoLearner = std::function<std::unique_ptr<MotionModel>(const Demonstrations&)>;
[[nodiscard]] FidelityScore lodo_fidelity(const DemoLearner& learn, const Demonstrations& demos,
                                          const FidelityOptions& options = {});

}  // namespace lspbd
