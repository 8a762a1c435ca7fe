#include "lspbd/reproduce/reproduction.hpp"

#include <vector>

namespace lspbd {
using Eigen::Index;
using Eigen::VectorXd;

Reproduction reproduce(const MotionModel& model, const Eigen::Ref<const VectorXd>& start,
                       const ReproductionOptions& options) {
  MotionGenerator gen(model, options);
  gen.reset(start);
  const Index n = model.dim();
  std::vector<double> t, x, v, a;
  auto record = [&] {
    t.push_back(gen.time());
    x.insert(x.end(), gen.position().data(), gen.position().data() + n);
    v.insert(v.end(), gen.velocity().data(), gen.velocity().data() + n);
    a.insert(a.end(), gen.acceleration().data(), gen.acceleration().data() + n);
  };
  record();
  Reproduction r;
  while (gen.status() == Status::Running) {
    gen.step();
    record();
    r.max_speed = std::max(r.max_speed, gen.velocity().norm());
    r.max_acceleration = std::max(r.max_acceleration, gen.acceleration().norm());
    r.entered_velocity_field = r.entered_velocity_field || gen.velocity_field().active();
  }
  const auto rows = static_cast<Index>(t.size());
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  r.trajectory.t = Eigen::Map<const VectorXd>(t.data(), rows);
  r.trajectory.x = Eigen::Map<const RowMajor>(x.data(), rows, n);
  r.trajectory.xdot = Eigen::Map<const RowMajor>(v.data(), rows, n);
  r.trajectory.xddot = Eigen::Map<const RowMajor>(a.data(), rows, n);
  r.status = gen.status();
  r.fault_reason = gen.fault_reason();
  r.final_error = gen.error();
  r.steps = gen.steps();
  return r;
}

}  // namespace lspbd
