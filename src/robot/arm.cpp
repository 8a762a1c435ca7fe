#include "lspbd/robot/arm.hpp"

#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/LU>
#include <cmath>
#include <cstring>
#include <functional>
#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>
#include <map>
#include <mutex>
#include <random>
#include <set>

#include "core/detail/files.hpp"
#include "core/detail/format.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/core/parse.hpp"
#include "lspbd/io/io.hpp"

namespace lspbd::robot {
using detail::cat;

struct Arm::Impl {
  KDL::Chain chain;
  // Solvers keep a reference to `chain`: Impl lives on the heap, so moving the Arm keeps it valid.
  std::unique_ptr<KDL::ChainFkSolverPos_recursive> fk;
  std::unique_ptr<KDL::ChainJntToJacSolver> jac;
  mutable KDL::JntArray q;
  mutable KDL::Frame frame;
  mutable std::vector<KDL::Frame> frames;  // every segment's tip from one forward pass (sized once: no allocation)
  mutable KDL::Jacobian J;
  std::unique_ptr<KDL::ChainDynParam> dyn;
  std::unique_ptr<KDL::ChainIdSolver_RNE> rne;  // C qd + g in one pass (qdd = 0, no external wrench)
  mutable KDL::JntArray qd, coriolis, gravity, qdd0, bias;
  mutable KDL::Wrenches f0;
  mutable KDL::JntSpaceInertiaMatrix H;
  std::vector<int> joint_segment;  // per joint: the index of its segment in the chain
  explicit Impl(KDL::Chain c) : chain(std::move(c)) {
    fk = std::make_unique<KDL::ChainFkSolverPos_recursive>(chain);
    jac = std::make_unique<KDL::ChainJntToJacSolver>(chain);
    dyn = std::make_unique<KDL::ChainDynParam>(chain, KDL::Vector(0, 0, -9.81));
    rne = std::make_unique<KDL::ChainIdSolver_RNE>(chain, KDL::Vector(0, 0, -9.81));
    const unsigned n = chain.getNrOfJoints();
    qdd0 = KDL::JntArray(n);
    bias = KDL::JntArray(n);
    f0.assign(chain.getNrOfSegments(), KDL::Wrench::Zero());
    q = KDL::JntArray(n);
    qd = KDL::JntArray(n);
    coriolis = KDL::JntArray(n);
    gravity = KDL::JntArray(n);
    H = KDL::JntSpaceInertiaMatrix(n);
    J = KDL::Jacobian(n);
    frames.resize(chain.getNrOfSegments());
    for (unsigned s = 0; s < chain.getNrOfSegments(); ++s)
      if (chain.getSegment(s).getJoint().getType() != KDL::Joint::None) joint_segment.push_back(static_cast<int>(s));
  }
};

namespace {

// KDL's Eigen storage was allocated by liborocos-kdl, built with Eigen's defaults (16-byte alignment);
// lspbd is built for AVX with 32-byte alignment, so its code must not assume KDL's buffers are aligned:
// every access goes through an unaligned map (an aligned AVX load of them faults).
Eigen::Map<Eigen::VectorXd, Eigen::Unaligned> view(KDL::JntArray& a) { return {a.data.data(), a.data.size()}; }

// urdfdom reports parse errors through console_bridge; collect them for our message instead of stderr.
class Collect : public console_bridge::OutputHandler {
 public:
  std::string text;
  void log(const std::string& t, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) text += (text.empty() ? "" : "; ") + t;
  }
};
std::mutex console_mutex;  // console_bridge's handler is global

// Nesting depth and element count of an XML text, found without recursion: TinyXML and urdfdom parse and
// free recursively, so a file nested 200,000 deep would overflow the stack before any check could run.
std::string xml_shape_problem(const std::string& xml) {
  long depth = 0;
  size_t i = 0;
  const auto skip_to = [&](const char* end, size_t from) {
    const size_t k = xml.find(end, from);
    return k == std::string::npos ? xml.size() : k + std::strlen(end);
  };
  while ((i = xml.find('<', i)) != std::string::npos) {
    if (xml.compare(i, 4, "<!--") == 0) {
      i = skip_to("-->", i + 4);
    } else if (xml.compare(i, 9, "<![CDATA[") == 0) {
      i = skip_to("]]>", i + 9);
    } else if (xml.compare(i, 2, "<?") == 0 || xml.compare(i, 2, "<!") == 0) {
      i = skip_to(">", i + 2);
    } else if (xml.compare(i, 2, "</") == 0) {
      --depth;
      i = skip_to(">", i + 2);
    } else {
      size_t j = i + 1;
      for (char quote = 0; j < xml.size(); ++j) {  // the tag's '>', not one inside an attribute's value
        const char c = xml[j];
        if (quote)
          quote = c == quote ? 0 : quote;
        else if (c == '"' || c == '\'')
          quote = c;
        else if (c == '>')
          break;
      }
      if (j >= xml.size()) break;  // unterminated: the parser reports it
      if (xml[j - 1] != '/' && ++depth > kMaxUrdfDepth)
        return cat("its XML is nested more than ", kMaxUrdfDepth, " elements deep (the limit)");
      i = j + 1;
    }
  }
  return {};
}

// "<kind> '<name>'" of the joint or link an element belongs to, for messages.
std::string owner(const TiXmlElement* e) {
  for (const TiXmlNode* n = e; n; n = n->Parent()) {
    const TiXmlElement* el = n->ToElement();
    if (el && (el->ValueStr() == "joint" || el->ValueStr() == "link")) {
      const char* name = el->Attribute("name");
      return cat(el->ValueStr(), " '", name ? name : "?", "'");
    }
  }
  return "the robot";
}

// The attribute `attr` of `e` as `count` strict finite numbers within +-bound (absent: ""). urdfdom reads
// 1e308 or an axis 0 0 0 as given, and the kinematics then divide by zero or overflow.
std::string numbers_problem(const TiXmlElement* e, const char* attr, int count, double bound, const char* unit,
                            double* out = nullptr) {
  const char* text = e->Attribute(attr);
  if (!text) return {};
  std::vector<std::string_view> fields;
  const std::string_view all(text);
  for (size_t k = 0; k < all.size();) {
    const size_t b = all.find_first_not_of(" \t\r\n", k);
    if (b == std::string_view::npos) break;
    const size_t en = std::min(all.find_first_of(" \t\r\n", b), all.size());
    fields.push_back(all.substr(b, en - b));
    k = en;
  }
  const std::string what = cat(owner(e), ": ", e->ValueStr(), " ", attr, " ", lspbd::quoted(all));
  if (static_cast<int>(fields.size()) != count) return cat(what, " is not ", count, count > 1 ? " numbers" : " number");
  for (int k = 0; k < count; ++k) {
    const auto v = to_real(fields[static_cast<size_t>(k)]);
    if (!v) return cat(what, " is not ", count > 1 ? "finite numbers" : "a finite number");
    if (std::abs(*v) > bound) return cat(what, " has a value beyond +-", bound, " ", unit, " (the limit)");
    if (out) out[k] = *v;
  }
  return {};
}

// Every number of the robot's elements, in range (before urdfdom reads them); recursion is bounded by
// kMaxUrdfDepth, checked first.
std::string values_problem(const TiXmlElement* e) {
  const std::string& tag = e->ValueStr();
  std::string p;
  if (tag == "origin") {
    if (p = numbers_problem(e, "xyz", 3, kMaxUrdfMagnitude, "m"); !p.empty()) return p;
    if (p = numbers_problem(e, "rpy", 3, kMaxUrdfMagnitude, "rad"); !p.empty()) return p;
  } else if (tag == "axis") {
    // urdfdom leaves the axis at 0 0 0 when <axis> has no xyz (1 0 0 only when <axis> is absent).
    double a[3] = {0, 0, 0};
    if (p = numbers_problem(e, "xyz", 3, kMaxUrdfMagnitude, "", a); !p.empty()) return p;
    const TiXmlElement* joint = e->Parent() ? e->Parent()->ToElement() : nullptr;
    const char* type = joint ? joint->Attribute("type") : nullptr;
    // A movable joint's axis is normalised: a zero one is no direction (KDL would divide by zero).
    if (type && std::string(type) != "fixed" && std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]) < 1e-9)
      return e->Attribute("xyz") ? cat(owner(e), ": its axis is zero (xyz ", lspbd::quoted(e->Attribute("xyz")),
                                       "); give the joint's direction")
                                 : cat(owner(e), ": its <axis> has no xyz; give the joint's direction");
  } else if (tag == "limit") {
    for (const char* attr : {"lower", "upper", "velocity", "effort"})
      if (p = numbers_problem(e, attr, 1, kMaxUrdfJointLimit, "(rad, m, rad/s or N m)"); !p.empty()) return p;
  } else if (tag == "mass") {
    if (p = numbers_problem(e, "value", 1, kMaxUrdfInertial, "kg"); !p.empty()) return p;
  } else if (tag == "inertia") {
    for (const char* attr : {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"})
      if (p = numbers_problem(e, attr, 1, kMaxUrdfInertial, "kg m^2"); !p.empty()) return p;
  }
  for (const TiXmlElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement())
    if (p = values_problem(c); !p.empty()) return p;
  return {};
}

// urdfdom links parents and children by shared_ptr; a joint graph with a cycle (a link its own parent,
// or A -> B -> A) makes a cycle of them that is never freed, whether the parse fails or not. So the joint
// graph is checked first, with the XML library urdfdom itself reads with, after the file's shape (depth,
// joint count) and its numbers. Returns "" or the problem.
std::string urdf_problem(const std::string& xml) {
  if (std::string p = xml_shape_problem(xml); !p.empty()) return p;
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  const TiXmlElement* robot = doc.Error() ? nullptr : doc.FirstChildElement("robot");
  if (!robot) return {};  // urdfdom reports it, and builds no graph
  int joints = 0, links = 0;
  for (const TiXmlElement* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) ++joints;
  for (const TiXmlElement* l = robot->FirstChildElement("link"); l; l = l->NextSiblingElement("link")) ++links;
  if (joints > kMaxUrdfJoints || links > kMaxUrdfJoints + 1)
    return cat("it has ", joints, " joints and ", links, " links, more than the limit of ", kMaxUrdfJoints, " joints");
  if (std::string p = values_problem(robot); !p.empty()) return p;
  std::map<std::string, std::vector<std::string>> children;
  for (const TiXmlElement* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    const TiXmlElement* p = j->FirstChildElement("parent");
    const TiXmlElement* c = j->FirstChildElement("child");
    const char* pl = p ? p->Attribute("link") : nullptr;
    const char* cl = c ? c->Attribute("link") : nullptr;
    if (!pl || !cl) continue;  // urdfdom reports a joint without parent or child
    const char* name = j->Attribute("name");
    if (std::string(pl) == cl) return cat("joint '", name ? name : "?", "' has link '", pl, "' as its own parent");
    children[pl].push_back(cl);
  }
  std::map<std::string, int> state;  // 1: on the current path, 2: done (depth <= kMaxUrdfJoints)
  std::string cycle;
  std::function<bool(const std::string&)> visit = [&](const std::string& l) {
    state[l] = 1;
    for (const auto& c : children[l]) {
      if (state[c] == 1) return cycle = c, true;
      if (state[c] == 0 && visit(c)) return true;
    }
    state[l] = 2;
    return false;
  };
  for (const auto& [l, _] : children)
    if (state[l] == 0 && visit(l)) return cat("the joints form a cycle through link '", cycle, "'");
  return {};
}

KDL::Frame to_kdl(const urdf::Pose& p) {
  return KDL::Frame(KDL::Rotation::Quaternion(p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w),
                    KDL::Vector(p.position.x, p.position.y, p.position.z));
}

KDL::RigidBodyInertia to_kdl(const urdf::InertialSharedPtr& i) {
  if (!i) return KDL::RigidBodyInertia::Zero();
  const KDL::Frame origin = to_kdl(i->origin);
  // KDL wants the inertia about the centre of mass in the link frame's orientation.
  const KDL::RotationalInertia about_com(i->ixx, i->iyy, i->izz, i->ixy, i->ixz, i->iyz);
  return origin.M * KDL::RigidBodyInertia(i->mass, origin.p, about_com);
}

}  // namespace

Arm::Arm() = default;
Arm::~Arm() = default;
Arm::Arm(Arm&&) noexcept = default;
Arm& Arm::operator=(Arm&&) noexcept = default;
Arm::Arm(const Arm& o)
    : impl_(std::make_unique<Impl>(o.impl_->chain)),
      limits_(o.limits_),
      joint_links_(o.joint_links_),
      base_(o.base_),
      tip_(o.tip_) {}
Arm& Arm::operator=(const Arm& o) {
  if (this != &o) *this = Arm(o);
  return *this;
}

Arm Arm::from_urdf(const std::filesystem::path& urdf, const std::string& tip_link, const std::string& base_link) {
  const std::string file = urdf.string();
  detail::check_input_file(urdf);
  return from_urdf_string(read_file(urdf), tip_link, base_link, file);
}

Arm Arm::from_urdf_string(const std::string& xml, const std::string& tip_link, const std::string& base_link,
                          const std::string& where) {
  if (const std::string problem = urdf_problem(xml); !problem.empty())
    throw InputError(cat(where, ": not a valid URDF (", problem, ")"));
  urdf::ModelInterfaceSharedPtr model;
  Collect collect;
  {
    std::lock_guard<std::mutex> lock(console_mutex);
    console_bridge::useOutputHandler(&collect);
    model = urdf::parseURDF(xml);
    console_bridge::restorePreviousOutputHandler();
  }
  if (!model)
    throw InputError(cat(where, ": not a valid URDF", collect.text.empty() ? "" : " (", collect.text,
                         collect.text.empty() ? "" : ")"));
  const auto tip = model->getLink(tip_link);
  if (!tip) throw InputError(cat(where, ": the URDF has no link '", tip_link, "'"));
  const std::string base = base_link.empty() ? model->getRoot()->name : base_link;
  if (!model->getLink(base)) throw InputError(cat(where, ": the URDF has no link '", base, "'"));
  // Walk up from the tip to the base, then build the chain downwards.
  std::vector<urdf::LinkConstSharedPtr> path;
  for (auto l = tip; l && l->name != base; l = l->getParent()) {
    if (!l->parent_joint) throw InputError(cat(where, ": link '", tip_link, "' does not descend from '", base, "'"));
    path.push_back(l);
  }
  KDL::Chain chain;
  Arm arm;
  for (auto it = path.rbegin(); it != path.rend(); ++it) {
    const auto& j = (*it)->parent_joint;
    const KDL::Frame origin = to_kdl(j->parent_to_joint_origin_transform);
    const KDL::Vector axis = origin.M * KDL::Vector(j->axis.x, j->axis.y, j->axis.z);
    KDL::Joint kj;
    switch (j->type) {
      case urdf::Joint::REVOLUTE:
      case urdf::Joint::CONTINUOUS:
        kj = KDL::Joint(j->name, origin.p, axis, KDL::Joint::RotAxis);
        break;
      case urdf::Joint::PRISMATIC:
        kj = KDL::Joint(j->name, origin.p, axis, KDL::Joint::TransAxis);
        break;
      case urdf::Joint::FIXED:
        kj = KDL::Joint(j->name, KDL::Joint::Fixed);
        break;
      default:
        throw InputError(cat(where, ": joint '", j->name, "' is neither revolute, prismatic nor fixed"));
    }
    if (j->type != urdf::Joint::FIXED) {
      // Checked before urdfdom too (values_problem); kept here so that no path gives KDL a zero axis.
      if (!(axis.Norm() > 1e-9)) throw InputError(cat(where, ": joint '", j->name, "' has a zero axis"));
      const bool continuous = j->type == urdf::Joint::CONTINUOUS;
      if (!continuous && !j->limits) throw InputError(cat(where, ": joint '", j->name, "' has no <limit>"));
      const double lo = continuous ? -1e9 : j->limits->lower, hi = continuous ? 1e9 : j->limits->upper;
      const double vel = j->limits ? j->limits->velocity : 0, eff = j->limits ? j->limits->effort : 0;
      if (!(lo < hi)) throw InputError(cat(where, ": joint '", j->name, "' has lower limit >= upper"));
      if (!(vel > 0)) throw InputError(cat(where, ": joint '", j->name, "' needs a velocity limit > 0"));
      arm.limits_.names.push_back(j->name);
      arm.joint_links_.push_back((*it)->name);
      auto push = [](Eigen::VectorXd& v, double x) {
        v.conservativeResize(v.size() + 1);
        v(v.size() - 1) = x;
      };
      push(arm.limits_.lower, lo);
      push(arm.limits_.upper, hi);
      push(arm.limits_.velocity, vel);
      push(arm.limits_.effort, eff);
    }
    // The segment's tip frame is the joint origin: KDL poses the joint at origin.p and rotates the rest.
    chain.addSegment(KDL::Segment((*it)->name, kj, origin, to_kdl((*it)->inertial)));
  }
  if (chain.getNrOfJoints() < 1)
    throw InputError(cat(where, ": no movable joint between '", base, "' and '", tip_link, "'"));
  if (chain.getNrOfJoints() > static_cast<unsigned>(kMaxJoints))
    throw InputError(cat(where, ": ", chain.getNrOfJoints(), " joints is more than the supported ", kMaxJoints));
  arm.impl_ = std::make_unique<Impl>(std::move(chain));
  arm.base_ = base;
  arm.tip_ = tip_link;
  return arm;
}

int Arm::dof() const noexcept { return static_cast<int>(impl_->chain.getNrOfJoints()); }

void Arm::forward(const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Isometry3d& tip) const noexcept {
  view(impl_->q) = q;
  impl_->fk->JntToCart(impl_->q, impl_->frame);
  const KDL::Frame& f = impl_->frame;
  for (int r = 0; r < 3; ++r) {
    tip.translation()(r) = f.p(r);
    for (int c = 0; c < 3; ++c) tip.linear()(r, c) = f.M(r, c);
  }
  tip.makeAffine();
}

Eigen::Isometry3d Arm::forward(const Eigen::Ref<const Eigen::VectorXd>& q) const {
  if (q.size() != dof()) throw InvalidArgument(cat("arm: ", q.size(), " joint values for ", dof(), " joints"));
  Eigen::Isometry3d T;
  forward(q, T);
  return T;
}

void Arm::jacobian(const Eigen::Ref<const Eigen::VectorXd>& q, Jacobian& J) const noexcept {
  view(impl_->q) = q;
  impl_->jac->JntToJac(impl_->q, impl_->J);
  J = Eigen::Map<const Eigen::Matrix<double, 6, Eigen::Dynamic>, Eigen::Unaligned>(impl_->J.data.data(), 6,
                                                                                   impl_->J.data.cols());
}

void Arm::dynamics(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd,
                   JointMatrix& M, JointVector& c, JointVector& g) const noexcept {
  const Eigen::Index n = dof();
  view(impl_->q) = q;
  view(impl_->qd) = qd;
  impl_->dyn->JntToMass(impl_->q, impl_->H);
  impl_->dyn->JntToCoriolis(impl_->q, impl_->qd, impl_->coriolis);
  impl_->dyn->JntToGravity(impl_->q, impl_->gravity);
  M = Eigen::Map<const Eigen::MatrixXd, Eigen::Unaligned>(impl_->H.data.data(), n, n);
  c = view(impl_->coriolis);
  g = view(impl_->gravity);
}

void Arm::dynamics(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd,
                   JointMatrix& M, JointVector& h) const noexcept {
  const Eigen::Index n = dof();
  view(impl_->q) = q;
  view(impl_->qd) = qd;
  impl_->dyn->JntToMass(impl_->q, impl_->H);
  impl_->rne->CartToJnt(impl_->q, impl_->qd, impl_->qdd0, impl_->f0, impl_->bias);
  M = Eigen::Map<const Eigen::MatrixXd, Eigen::Unaligned>(impl_->H.data.data(), n, n);
  h = view(impl_->bias);
}

// One forward pass gives every segment's frame; the frame where segment s starts is its parent's tip.
namespace {
KDL::Frame segment_start(const std::vector<KDL::Frame>& frames, int s) noexcept {
  return s == 0 ? KDL::Frame::Identity() : frames[static_cast<size_t>(s - 1)];
}
}  // namespace

void Arm::point_jacobian(const Eigen::Ref<const Eigen::VectorXd>& q, int joint, const Eigen::Vector3d& p,
                         PointJacobian& J) const noexcept {
  const int n = dof();
  J.setZero(3, n);
  view(impl_->q) = q;
  impl_->fk->JntToCart(impl_->q, impl_->frames);
  for (int j = 0; j <= joint && j < n; ++j) {
    const int s = impl_->joint_segment[static_cast<size_t>(j)];
    const KDL::Frame parent = segment_start(impl_->frames, s);  // its joint's axis and origin are given in this frame
    const KDL::Joint& kj = impl_->chain.getSegment(static_cast<unsigned>(s)).getJoint();
    const KDL::Vector a = parent.M * kj.JointAxis(), o = parent * kj.JointOrigin();
    const Eigen::Vector3d axis(a.x(), a.y(), a.z()), origin(o.x(), o.y(), o.z());
    if (kj.getType() == KDL::Joint::TransAxis)
      J.col(j) = axis;
    else
      J.col(j) = axis.cross(p - origin);
  }
}

void Arm::joint_origins(const Eigen::Ref<const Eigen::VectorXd>& q,
                        Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxJoints + 1>& origins) const noexcept {
  const int n = dof();
  origins.resize(3, n + 1);
  view(impl_->q) = q;
  impl_->fk->JntToCart(impl_->q, impl_->frames);
  for (int j = 0; j < n; ++j) {
    const int s = impl_->joint_segment[static_cast<size_t>(j)];
    const KDL::Vector o =
        segment_start(impl_->frames, s) * impl_->chain.getSegment(static_cast<unsigned>(s)).getJoint().JointOrigin();
    origins.col(j) = Eigen::Vector3d(o.x(), o.y(), o.z());
  }
  const KDL::Vector& tip = impl_->frames.back().p;
  origins.col(n) = Eigen::Vector3d(tip.x(), tip.y(), tip.z());
}

std::vector<std::pair<std::string, Eigen::Isometry3d>> Arm::link_poses(
    const Eigen::Ref<const Eigen::VectorXd>& q) const {
  if (q.size() != dof()) throw InvalidArgument(cat("arm: ", q.size(), " joint values for ", dof(), " joints"));
  std::vector<std::pair<std::string, Eigen::Isometry3d>> out;
  view(impl_->q) = q;
  for (unsigned s = 0; s < impl_->chain.getNrOfSegments(); ++s) {
    KDL::Frame f;
    impl_->fk->JntToCart(impl_->q, f, static_cast<int>(s) + 1);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    for (int r = 0; r < 3; ++r) {
      T.translation()(r) = f.p(r);
      for (int c = 0; c < 3; ++c) T.linear()(r, c) = f.M(r, c);
    }
    out.emplace_back(impl_->chain.getSegment(s).getName(), T);
  }
  return out;
}

bool Arm::within_limits(const Eigen::Ref<const Eigen::VectorXd>& q, double tol) const noexcept {
  return ((q.array() >= limits_.lower.array() - tol) && (q.array() <= limits_.upper.array() + tol)).all();
}

Eigen::Vector3d orientation_error(const Eigen::Matrix3d& target, const Eigen::Matrix3d& current) noexcept {
  const Eigen::AngleAxisd aa(target * current.transpose());
  return aa.angle() * aa.axis();
}

IkResult Arm::inverse(const Eigen::Isometry3d& target, const Eigen::Ref<const Eigen::VectorXd>& seed,
                      const IkOptions& o) const {
  if (seed.size() != dof())
    throw InvalidArgument(cat("arm IK: the seed has ", seed.size(), " values for ", dof(), " joints"));
  // Weights: metres and radians alike (the default LMA weights 0.01 the orientation).
  Eigen::Matrix<double, 6, 1> L;
  L << 1, 1, 1, 1, 1, 1;
  KDL::ChainIkSolverPos_LMA solver(impl_->chain, L, 1e-12, o.max_iterations, 1e-15);
  KDL::Frame goal;
  for (int r = 0; r < 3; ++r) {
    goal.p(r) = target.translation()(r);
    for (int c = 0; c < 3; ++c) goal.M(r, c) = target.linear()(r, c);
  }
  std::mt19937_64 rng(o.seed);
  IkResult best;
  double best_cost = INFINITY;
  KDL::JntArray init(static_cast<unsigned>(dof())), out(static_cast<unsigned>(dof()));
  for (int s = 0; s <= o.restarts; ++s) {
    if (s == 0) {
      view(init) = seed;
    } else {
      for (int j = 0; j < dof(); ++j)
        init.data(j) = std::uniform_real_distribution<double>(limits_.lower(j), limits_.upper(j))(rng);
    }
    solver.CartToJnt(init, goal, out);
    // Revolute joints may land a turn away from their range: bring them back when that fits.
    Eigen::VectorXd qs = view(out);
    // LMA stops on small increments with the orientation near 1e-7 rad; a few Gauss-Newton steps on the
    // 6-D error finish the job (quadratic convergence from there).
    for (int it = 0; it < 8; ++it) {
      const Eigen::Isometry3d T = forward(qs);
      Eigen::Matrix<double, 6, 1> e;
      e.head<3>() = target.translation() - T.translation();
      e.tail<3>() = orientation_error(target.linear(), T.linear());
      if (e.norm() < 1e-14) break;
      Jacobian J(6, dof());
      jacobian(qs, J);
      const Eigen::Matrix<double, 6, 6> A = J * J.transpose() + 1e-12 * Eigen::Matrix<double, 6, 6>::Identity();
      qs += J.transpose() * A.ldlt().solve(e);
    }
    for (int j = 0; j < dof(); ++j) {
      if (!(std::abs(qs(j)) < 1e4)) continue;  // a diverged solve: subtracting turns would never end
      while (qs(j) > limits_.upper(j) && qs(j) - 2 * M_PI >= limits_.lower(j)) qs(j) -= 2 * M_PI;
      while (qs(j) < limits_.lower(j) && qs(j) + 2 * M_PI <= limits_.upper(j)) qs(j) += 2 * M_PI;
    }
    const Eigen::Isometry3d T = forward(qs);
    const double pe = (T.translation() - target.translation()).norm();
    const double oe = orientation_error(target.linear(), T.linear()).norm();
    const bool inside = within_limits(qs);
    const bool ok = inside && pe <= o.position_tolerance && oe <= o.orientation_tolerance;
    const double cost = pe + oe + (inside ? 0 : 1e3);
    if (cost < best_cost) {
      best_cost = cost;
      best.q = qs;
      best.position_error = pe;
      best.orientation_error = oe;
      best.ok = ok;
    }
    best.starts = s + 1;
    if (ok) break;
  }
  return best;
}

double Arm::manipulability(const Eigen::Ref<const Eigen::VectorXd>& q) const {
  if (q.size() != dof()) throw InvalidArgument(cat("arm: ", q.size(), " joint values for ", dof(), " joints"));
  Jacobian J(6, dof());
  jacobian(q, J);
  const double det = (J * J.transpose()).determinant();
  return std::sqrt(std::max(0.0, det));
}

}  // namespace lspbd::robot
