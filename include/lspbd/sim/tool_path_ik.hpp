#pragma once
// A Cartesian tool path (a reproduction's trajectory, task frame) to joints for the paper's arm, the tool
// pointing down: what `lspbd arm ik` writes. Each sample is tracked from the last one's joints by the control
// loop's differential IK, with the same null-space terms (posture, joint limits) and, by default, every link
// kept clear of the task's obstacles (moving ones where they are at the sample's time), so that the joints
// are the ones the arm would follow, not a fresh solution per point.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "lspbd/core/geometry.hpp"
#include "lspbd/robot/controller.hpp"

namespace lspbd::sim {

struct ToolPathIkOptions {
  bool avoid_links = true;  //!< every link kept clear of the obstacles (LinkAvoidanceParams)
  robot::LinkAvoidanceParams links{};
  robot::DiffIkParams ik{};
  double dt = 0.001;    //!< s: one tracking step (the control period)
  int max_steps = 500;  //!< per sample: correction steps after the path's own pace (each halves the error)
  double reach = 1e-7;  //!< m: a sample is reached when the tool is this close to it (KDL's IK tolerance)
};

struct ToolPathIk {
  Eigen::MatrixXd q;               //!< one row of joints per sample
  std::vector<bool> reachable;     //!< the tool reached the sample (within `reach`), inside the limits
  Eigen::VectorXd position_error;  //!< m, per sample
  Eigen::VectorXd limit_margin;    //!< rad, per sample: the smallest distance of a joint from its limits
  Eigen::VectorXd manipulability;  //!< per sample
  Eigen::VectorXd link_clearance;  //!< task units, per sample: the smallest over the links (+inf: none)
  //! Per link (the one joint j moves): its smallest clearance over the path, task units (+inf without obstacles)
  std::vector<std::pair<std::string, double>> link_clearance_min;
  long slowed_steps = 0;  //!< tracking steps the tool was slowed (or stopped) to keep a link clear
};

//! Joints for the tool at each row of X (task frame, task units: frame.unit m each), pointing down. A new run
//! (the first row, or where `start` changes) starts from the IK of its first point near the preferred
//! posture; `t` (s), when given, sets the pace (the steps of dt between samples, with the path's velocity fed
//! forward, as the control loop runs it) and places moving obstacles. `obstacles`: the task's, task frame.
//! Throws InvalidArgument on sizes or a non-finite point.
[[nodiscard]] ToolPathIk tool_path_ik(const robot::Arm& arm, const Eigen::MatrixXd& X, const robot::TaskFrame& frame,
                                      const std::vector<Obstacle>& obstacles,
                                      const std::optional<Eigen::VectorXd>& t = std::nullopt,
                                      const std::optional<Eigen::VectorXd>& start = std::nullopt,
                                      const ToolPathIkOptions& options = {});

}  // namespace lspbd::sim
