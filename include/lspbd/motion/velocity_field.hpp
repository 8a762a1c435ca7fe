#pragma once
// The velocity field near the goal (paper section 2.3, eq. 9-10): inside a sphere of radius R around the
// goal the model's velocity is replaced by V = k (P - P_goal), with k fixed when the motion enters, from the
// entry velocity V_in and position P_in, so that the motion converges smoothly instead of trembling.
#include <Eigen/Core>

namespace lspbd {

//! How eq. 10, k = V_in / (P_in - P_goal), is read.
enum class VelocityFieldMode {
  Radial,   //!< scalar k = -|V_in| / |P_in - P_goal|: the radial field of the paper's Fig. 2; speed continuous
  PerAxis,  //!< k_j = V_in,j / (P_in,j - P_goal,j): velocity vector continuous; an unusable k_j falls back
};

//! "radial", "per-axis"; and back (throws InvalidArgument).
[[nodiscard]] const char* to_string(VelocityFieldMode mode) noexcept;
[[nodiscard]] VelocityFieldMode velocity_field_mode_from_string(const char* name);

//! Velocity field settings.
struct VelocityFieldParams {
  double radius = 0.0;  //!< R, position units; 0 turns the field off
  VelocityFieldMode mode = VelocityFieldMode::Radial;
  //! Smallest decay rate |k|, 1/s: a motion that enters almost at rest still reaches the goal in bounded
  //! time (ln(R / tol) / min_rate at most). 0 disables the floor.
  double min_rate = 0.5;
};

//! The field's state along one motion. Preallocated; update() and advance() allocate and throw nothing.
class VelocityField {
 public:
  VelocityField() = default;
  //! Checks the parameters (InvalidArgument) and sizes the gains for `dim` positions.
  VelocityField(const VelocityFieldParams& params, Eigen::Index dim);

  [[nodiscard]] bool enabled() const noexcept { return params_.radius > 0; }
  //! True once the motion has entered the sphere; k stays fixed from then on.
  [[nodiscard]] bool active() const noexcept { return active_; }
  //! Per-axis mode only: true when at least one axis gain was unusable and took the radial gain.
  [[nodiscard]] bool fell_back() const noexcept { return fell_back_; }
  //! The gains fixed at entry (all equal in the radial mode), 1/s; negative.
  [[nodiscard]] const Eigen::VectorXd& gains() const noexcept { return k_; }
  [[nodiscard]] const VelocityFieldParams& params() const noexcept { return params_; }

  void reset() noexcept {
    active_ = false;
    fell_back_ = false;
  }

  //! If not yet active and |x - goal| < R, enters: fixes k from the entry state (eq. 10). Returns active().
  bool update(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& v_in,
              const Eigen::Ref<const Eigen::VectorXd>& goal) noexcept;

  //! Moves x along V = k (x - goal) (eq. 9) for dt, solved exactly (x - goal scales by exp(k dt), so it
  //! decreases monotonically for any dt and never overshoots); v gets V at the new x.
  void advance(Eigen::Ref<Eigen::VectorXd> x, Eigen::Ref<Eigen::VectorXd> v,
               const Eigen::Ref<const Eigen::VectorXd>& goal, double dt) const noexcept;

  //! V = k (x - goal) (eq. 9) at x.
  void velocity(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& goal,
                Eigen::Ref<Eigen::VectorXd> v) const noexcept;

 private:
  VelocityFieldParams params_;
  Eigen::VectorXd k_;
  bool active_ = false;
  bool fell_back_ = false;
};

}  // namespace lspbd
