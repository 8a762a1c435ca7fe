#pragma once
// Motion models learned from demonstrations (paper section 2.1): the position recursion xi_{i+1} = f(xi_i)
// (eq. 1), the first-order DS xdot = f(x) (eq. 2), and the paper's second-order DS
// [x, xdot] -> [xdot, xddot] (eq. 2, 7). Every model is learned in a frame at the goal, so the goal can be
// moved at run time without retraining: the public evaluate() converts to and from that frame once, and
// each model only computes f in the goal frame.
#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "lspbd/core/limits.hpp"
#include "lspbd/io/demonstrations.hpp"
#include "lspbd/learn/lssvm.hpp"

namespace lspbd {

class Wsaqf;  // learn/clf.hpp

//! Which formalism a model encodes.
enum class ModelType {
  PositionRecursion,  //!< eq. 1: next position from the current one; step = the training sampling period
  FirstOrderDs,       //!< eq. 2: xdot = f(x)
  SecondOrderDs,      //!< eq. 2, 7: [xdot, xddot] = f(x, xdot), integrated by eq. 8
};

//! "position", "ds1", "ds2".
[[nodiscard]] const char* to_string(ModelType type) noexcept;
//! Inverse of to_string; throws InvalidArgument naming the accepted values.
[[nodiscard]] ModelType model_type_from_string(const std::string& name);

//! How an LS-SVM model is trained (train() in lssvm_model.hpp; other kinds: learn_model in registry.hpp).
struct TrainOptions {
  ModelType type = ModelType::SecondOrderDs;
  LssvmParams lssvm{};                   //!< sigma (position units; for ds2 it spans [x, xdot] alike) and C
  std::optional<Eigen::VectorXd> goal;   //!< default: the mean of the demos' last positions
  int stride = 1;                        //!< keep every stride-th sample after differencing
  std::optional<NystromOptions> approx;  //!< a fixed-size (Nystrom) LS-SVM instead of the exact one
};

//! What the demonstrations said about scale and timing, kept with the model for reproduction defaults.
struct DemoSummary {
  double sample_period = 0;     //!< mean sampling period of the demos, s (before the stride)
  int stride = 1;               //!< training stride
  double longest_duration = 0;  //!< longest demo, s
  double mean_speed = 0;        //!< mean speed along the demos, units/s
  double extent = 0;            //!< largest distance of a demo sample from the goal, units
  //! The demonstrator's pace, from the positions differenced at the training samples (0: unknown, a model file
  //! written without them): the largest speed, units/s, and the 99th percentile of |acceleration|, units/s^2.
  //! A reproduction's default limits are set from these (ReproductionOptions::pace).
  double peak_speed = 0;
  double acceleration_p99 = 0;
  //! The recording's sampling period when training downsampled it (0: the demos were learnt as recorded):
  //! a DS reproduction's default step, so that it runs at the rate the demonstrator was recorded at.
  double recorded_period = 0;
  std::string unit;  //!< the demonstrations' length unit ("" when not stated); reported, never a rule's input
};

//! A trained motion model. Immutable; const members are thread-safe.
class MotionModel {
 public:
  virtual ~MotionModel() = default;

  [[nodiscard]] ModelType type() const noexcept { return type_; }
  [[nodiscard]] Eigen::Index dim() const noexcept { return static_cast<Eigen::Index>(names_.size()); }
  //! dim() for the position recursion and the first-order DS, 2 dim() for the second-order DS.
  [[nodiscard]] Eigen::Index state_dim() const noexcept;
  //! f's output size: dim() (next position or xdot) or 2 dim() ([xdot, xddot]).
  [[nodiscard]] Eigen::Index output_dim() const noexcept { return state_dim(); }
  [[nodiscard]] const std::vector<std::string>& names() const noexcept { return names_; }
  //! The goal the model was trained towards (absolute coordinates).
  [[nodiscard]] const Eigen::VectorXd& goal() const noexcept { return goal_; }
  [[nodiscard]] const DemoSummary& demos() const noexcept { return summary_; }
  //! Step of the position recursion: the training sampling period (sample_period * stride), s.
  [[nodiscard]] double recursion_step() const noexcept { return summary_.sample_period * summary_.stride; }

  //! Input column names in absolute coordinates (ds2: positions then d_<name>).
  [[nodiscard]] std::vector<std::string> input_names() const;
  //! Output column names (position: next_<name>; ds1: d_<name>; ds2: d_<name> then dd_<name>).
  [[nodiscard]] std::vector<std::string> output_names() const;

  //! f at `state` (absolute coordinates, size state_dim()) towards `goal` (size dim()), into `out`
  //! (size output_dim()): the next position in absolute coordinates, or the derivatives.
  //! Allocates nothing, throws nothing; sizes are the caller's to get right (asserted in debug).
  void evaluate(const Eigen::Ref<const Eigen::VectorXd>& state, const Eigen::Ref<const Eigen::VectorXd>& goal,
                Eigen::Ref<Eigen::VectorXd> out) const noexcept;
  //! The same towards the trained goal.
  void evaluate(const Eigen::Ref<const Eigen::VectorXd>& state, Eigen::Ref<Eigen::VectorXd> out) const noexcept {
    evaluate(state, goal_, out);
  }
  //! f at `state` towards `goal` into `out`, as evaluate, and f's directional derivative along `direction`
  //! (size state_dim()), d/dh f(state + h direction) at h = 0 = J_f direction, into `dout` (size output_dim()).
  //! Analytic where the model has it (the LS-SVM kinds and stable-ds1/prior-ds1: one pass, the kernel's exp
  //! shared); otherwise a central difference whose step along `direction` is `fd_step` long (state units), three
  //! evaluations. Allocates nothing, throws nothing; sizes are the caller's (asserted in debug).
  void evaluate_with_derivative(const Eigen::Ref<const Eigen::VectorXd>& state,
                                const Eigen::Ref<const Eigen::VectorXd>& goal,
                                const Eigen::Ref<const Eigen::VectorXd>& direction, double fd_step,
                                Eigen::Ref<Eigen::VectorXd> out, Eigen::Ref<Eigen::VectorXd> dout) const noexcept;
  //! The rate (1/s) at which the model guarantees |x - goal| to shrink at least, from every start: 0 when it
  //! guarantees none. The reproduction's default time limit covers the time this rate takes.
  [[nodiscard]] virtual double guaranteed_rate() const noexcept { return 0.0; }
  //! Whether the model has a Lyapunov function V of the position (V(goal) = 0, V > 0 elsewhere, radially
  //! unbounded) that its flow decreases: the stable kinds' learned CLF. The generator then checks every executed
  //! step against it (docs/design.md, "The guarantee at every executed step").
  [[nodiscard]] virtual bool has_lyapunov() const noexcept { return false; }
  //! The learned CLF itself (goal frame), when the model's V is one (nullptr otherwise): what LearnSettings::clf
  //! takes to learn another model with the same V.
  [[nodiscard]] virtual const Wsaqf* lyapunov_function() const noexcept { return nullptr; }
  //! V at `position` (absolute, size dim()) towards `goal`, and its gradient into `grad` (size dim()); 0 with a
  //! zero gradient when has_lyapunov() is false. Allocates nothing, throws nothing.
  double lyapunov(const Eigen::Ref<const Eigen::VectorXd>& position, const Eigen::Ref<const Eigen::VectorXd>& goal,
                  Eigen::Ref<Eigen::VectorXd> grad) const noexcept;
  //! Whether the model has its own discrete step (step()); the generator then uses it instead of eq. 8.
  [[nodiscard]] virtual bool has_step() const noexcept { return false; }
  //! The model's own step of dt > 0 from `state` [x, xdot] (absolute coordinates) towards `goal`, into `next`
  //! (size state_dim()), for a second-order model whose continuous field has a discretisation that keeps its
  //! guarantee exactly (stable-ds2: the velocity error shrinks by exp(-K dt) per step, however steep f is).
  //! Such a model's f_xdot is its state's xdot. `memo` (size state_dim()) is the model's to keep what one step
  //! can reuse from the last (stable-ds2: f at the next position); pass `memo_valid` true only if the last
  //! step wrote it towards the same goal and `state`'s position is that step's `next` position, unchanged.
  //! Returns has_step(); `next` and `memo` are untouched when it is false. Allocates nothing, throws nothing.
  bool step(const Eigen::Ref<const Eigen::VectorXd>& state, const Eigen::Ref<const Eigen::VectorXd>& goal, double dt,
            Eigen::Ref<Eigen::VectorXd> next, Eigen::Ref<Eigen::VectorXd> memo, bool memo_valid) const noexcept;
  //! f at every row of X (absolute coordinates), towards the trained goal. Throws on a size mismatch.
  [[nodiscard]] Eigen::MatrixXd evaluate_rows(const Eigen::Ref<const Eigen::MatrixXd>& X) const;

  //! The model as JSON (the "model" part of a model file).
  [[nodiscard]] virtual nlohmann::json to_json() const;

 protected:
  MotionModel(ModelType type, std::vector<std::string> names, Eigen::VectorXd goal, DemoSummary summary);
  //! f in the goal frame: s_G is the state with the goal subtracted from its positions.
  virtual void compute(const Eigen::Ref<const Eigen::VectorXd>& s_G,
                       Eigen::Ref<Eigen::VectorXd> out) const noexcept = 0;
  //! f and its directional derivative along `direction` in the goal frame. The default is the central
  //! difference (f(s + h d) - f(s - h d)) / 2h with h |d| = fd_step (zero for d = 0), so that any model works
  //! where a derivative is needed; models with an analytic derivative override it.
  virtual void compute_with_derivative(const Eigen::Ref<const Eigen::VectorXd>& s_G,
                                       const Eigen::Ref<const Eigen::VectorXd>& direction, double fd_step,
                                       Eigen::Ref<Eigen::VectorXd> out,
                                       Eigen::Ref<Eigen::VectorXd> dout) const noexcept;
  //! V and its gradient in the goal frame (called only when has_lyapunov()).
  virtual double compute_lyapunov(const Eigen::Ref<const Eigen::VectorXd>& x_G,
                                  Eigen::Ref<Eigen::VectorXd> grad) const noexcept;
  //! step() in the goal frame: s_G and next_G have the goal subtracted from their positions. Called only when
  //! has_step(); the default (never called) leaves next_G untouched.
  virtual void compute_step(const Eigen::Ref<const Eigen::VectorXd>& s_G, double dt, Eigen::Ref<Eigen::VectorXd> next_G,
                            Eigen::Ref<Eigen::VectorXd> memo, bool memo_valid) const noexcept;

 private:
  ModelType type_;
  std::vector<std::string> names_;
  Eigen::VectorXd goal_;
  DemoSummary summary_;
};

//! Training pairs of a formalism in the goal frame, all demos concatenated (see docs/design.md):
//! position x_i -> x_{i+1} (i = 0..n-2), ds1 x_i -> xdot_i (i = 1..n-1), ds2 [x_i, xdot_i] -> [xdot_i, xddot_i]
//! (i = 2..n-1), where n counts the samples kept after the stride. block[k] is the demo index of pair k.
struct TrainingPairs {
  Eigen::MatrixXd X;
  Eigen::MatrixXd Y;
  std::vector<int> block;
};
[[nodiscard]] TrainingPairs training_pairs(const Demonstrations& demos, ModelType type,
                                           const Eigen::Ref<const Eigen::VectorXd>& goal, int stride = 1);

//! The summary kept with a model trained on `demos` towards `goal` with `stride`.
[[nodiscard]] DemoSummary summarise_demos(const Demonstrations& demos, const Eigen::Ref<const Eigen::VectorXd>& goal,
                                          int stride);

//! What every trainer checks first: the demos (validate()), the stride (>= 1), and the goal (default: the
//! mean of the demos' last positions; one finite entry per dimension). Returns the goal; throws InvalidArgument.
[[nodiscard]] Eigen::VectorXd checked_training_goal(const Demonstrations& demos,
                                                    const std::optional<Eigen::VectorXd>& goal, int stride);

inline constexpr const char* kMotionModelFormat = "lspbd-motion-model";
inline constexpr int kMotionModelVersion = 1;

//! Saves atomically as a versioned JSON file; `training` (an object, or null for none) is kept beside the model
//! as the file's "training" key: how the model was made (what the recording's repair found, what was chosen),
//! for the user, never read back into the model.
void save_motion_model(const std::filesystem::path& path, const MotionModel& model,
                       const nlohmann::json* training = nullptr);
//! Loads a file written by save_motion_model (the kind from its "kind" key, or for older files from
//! "learner" and "model_type"; see registry.hpp); throws InputError naming the file and key.
[[nodiscard]] std::unique_ptr<MotionModel> load_motion_model(const std::filesystem::path& path);
//! A model from its JSON object (MotionModel::to_json()); `where` prefixes error messages.
[[nodiscard]] std::unique_ptr<MotionModel> motion_model_from_json(const nlohmann::json& model,
                                                                  const std::string& where);

}  // namespace lspbd
