#pragma once
// Training as a user meets it (`lspbd train`, Python's lspbd.train_pipeline): recorded demonstrations in,
// a checked model out, every choice stated. Each step has a default a new user can rely on:
//   1. preprocessing (smoothing, rest trimming, goal alignment: preprocess.hpp), on;
//   2. the training rate, by the stated rule (suggest_training_rate) unless given;
//   3. the model kind, `stable-ds1` (it converges from every start) unless given;
//   4. sigma and C, by leave-one-demonstration-out over the default grid unless given;
//   4b. for the stable kinds, a guaranteed rate: the CLF makes |x - goal| decay at least at half the demos'
//       median rate |xdot| / |x - goal| (convergence_rate_factor 1; the library's 0.1, kept by the LASA
//       benchmark, lets the learned field creep near the goal: stalls 2-8 mm short on noisy 3-D reaches);
//   5. a check that reproduces from every demo's start and a ring around it (convergence_check.hpp).
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "lspbd/evaluate/convergence_check.hpp"
#include "lspbd/evaluate/fidelity.hpp"
#include "lspbd/motion/registry.hpp"
#include "lspbd/preprocess/preprocess.hpp"

namespace lspbd {

inline constexpr const char* kDefaultModelKind = "stable-ds1";

//! Step 4c: among a few (sigma, C) around the leave-one-demonstration-out choice of step 4 (which scores
//! velocities), the one whose reproductions follow held-out demonstrations best (lodo_fidelity: learnt
//! without a demonstration, reproduced from its start, measured against it). Only when sigma and C are chosen
//! (not given) and the kind reports them.
struct FidelityCandidate {
  double sigma = 1, C = 1;  //!< factors of step 4's sigma and C
  double rate = 1;          //!< stable kinds: the convergence rate factor (LearnSettings::convergence_rate_factor)
};
struct FidelitySelection {
  bool enabled = true;
  //! The candidates; the first is step 4's choice itself at the default rate. The rate is left as given when the
  //! user gives one. A rate of 1 makes V decay at the demos' median rate, which bends a motion that closes in
  //! slower than that (an L-shaped path's first leg) toward the goal; 0.3 and 0.1 leave it to the demos.
  std::vector<FidelityCandidate> candidates{{1, 1, 1}, {1, 1, 0.3}, {1, 1, 0.1}, {0.5, 10, 0.3}, {1, 10, 0.3}};
  int max_folds = 0;  //!< demonstrations left out per candidate, spread evenly (0: every one)
};

struct TrainingOptions {
  std::string kind = kDefaultModelKind;  //!< a registry name (`lspbd models`)
  //! sigma, C unset: chosen by leave-one-demonstration-out; convergence_rate_factor unset: 1, below.
  LearnSettings learn{};
  bool preprocess = true;             //!< false: the recording as it is (every step below off)
  PreprocessOptions preprocessing{};  //!< each step switchable
  //! Hz; unset: suggest_training_rate; 0: as recorded.
  std::optional<double> training_rate;
  //! With preprocessing: velocities by central differences over the training period at the recorded rate (no
  //! backward difference's half-period lag); false: the paper's backward differences at the training rate.
  bool central_velocities = true;
  FidelitySelection fidelity{};
  bool check = true;  //!< reproduce from the demos' starts and rings after training
  //! The check's settings; a velocity field radius of 0 takes suggested_field_radius, as `lspbd reproduce` does.
  ConvergenceCheckOptions checking{};
};

struct TrainingResult {
  std::unique_ptr<MotionModel> model;
  Demonstrations demos;      //!< what was learned from (preprocessed, at the training rate)
  double training_rate = 0;  //!< Hz (the recorded rate when not downsampled)
  bool rate_by_rule = false;
  PreprocessReport preprocessing;
  LearnReport learning;
  std::optional<ConvergenceCheck> check;
  //! The held-out fidelity of the chosen settings (step 4c; empty when not run), position units.
  std::optional<FidelityScore> fidelity;
  //! What was done and chosen, one line each, for the user (what a command prints on stderr).
  std::vector<std::string> lines;
  //! One line per failed start of the check (empty when every start converged, or no check).
  std::vector<std::string> warnings;
  //! Wall time of each step, seconds: "preprocess", the kind's own (LearnReport::seconds), "learn" in all, "check".
  std::vector<std::pair<std::string, double>> seconds;
};

//! What the model file keeps of a training (save_motion_model's `training`): the lines, the warnings, the
//! preprocessing's repairs and trims, the held-out fidelity per demonstration, and the unit.
[[nodiscard]] nlohmann::json training_json(const TrainingResult& result);

//! Runs the steps above on `recorded`. Throws InvalidArgument / NumericalError (bad demos or options).
[[nodiscard]] TrainingResult train_from_recording(const Demonstrations& recorded, const TrainingOptions& options = {});

}  // namespace lspbd
