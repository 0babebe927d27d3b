#include "hw/kinematic_calibration.h"

#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <unsupported/Eigen/LevenbergMarquardt>

#include "io/atomic_file.h"
#include "io/error.h"

namespace bodyspace::hw {
namespace {

// The samples the fit uses, evenly spread over the log.
std::vector<int> Subsample(int n, int count) {
  std::vector<int> idx;
  if (n <= 0) return idx;
  const int m = std::min(n, count);
  idx.reserve(static_cast<std::size_t>(m));
  for (int k = 0; k < m; ++k) idx.push_back(static_cast<int>((static_cast<long long>(k) * n) / m));
  return idx;
}

// Residuals of the calibrated arm at the samples: per sample the TCP (and flange) position,
// predicted minus measured, m.
class PositionResiduals {
 public:
  PositionResiduals(const Arm& described, const io::BabbleLog& log, std::vector<int> samples,
                    std::vector<int> free, bool use_flange)
      : described_(described),
        log_(log),
        samples_(std::move(samples)),
        free_(std::move(free)),
        per_sample_(use_flange ? 6 : 3) {}

  int values() const { return per_sample_ * static_cast<int>(samples_.size()); }
  int inputs() const { return static_cast<int>(free_.size()); }

  Eigen::VectorXd Full(const Eigen::VectorXd& x) const {
    Eigen::VectorXd full = Eigen::VectorXd::Zero(kCalibrationParameters);
    for (int k = 0; k < inputs(); ++k) full[free_[k]] = x[k];
    return full;
  }

  void Evaluate(const Eigen::VectorXd& x, Eigen::VectorXd* r) const {
    const Arm built = ApplyDeviation(described_, ParametersToDeviation(Full(x)));
    r->resize(values());
    for (std::size_t s = 0; s < samples_.size(); ++s) {
      const int i = samples_[s];
      const RobotModel::EndPoints e = built.EndPointsInWorld(log_.q.row(i).transpose());
      const int o = per_sample_ * static_cast<int>(s);
      r->segment<3>(o) = e.tcp - log_.tcp.row(i).transpose();
      if (per_sample_ == 6) r->segment<3>(o + 3) = e.flange - log_.flange.row(i).transpose();
    }
  }

  // Central differences: the parameters are 1e-4 in size and the residuals smooth in them.
  void Jacobian(const Eigen::VectorXd& x, Eigen::MatrixXd* j) const {
    constexpr double kStep = 1e-6;
    j->resize(values(), inputs());
    Eigen::VectorXd plus, minus;
    for (int k = 0; k < inputs(); ++k) {
      Eigen::VectorXd xp = x, xm = x;
      xp[k] += kStep;
      xm[k] -= kStep;
      Evaluate(xp, &plus);
      Evaluate(xm, &minus);
      j->col(k) = (plus - minus) / (2.0 * kStep);
    }
  }

 private:
  const Arm& described_;
  const io::BabbleLog& log_;
  std::vector<int> samples_;
  std::vector<int> free_;
  int per_sample_;
};

struct LmFunctor : Eigen::DenseFunctor<double> {
  LmFunctor(const PositionResiduals& r, int* evaluations)
      : Eigen::DenseFunctor<double>(r.inputs(), r.values()), residuals(r), count(evaluations) {}
  int operator()(const InputType& x, ValueType& fvec) const {
    Eigen::VectorXd r;
    residuals.Evaluate(x, &r);
    fvec = r;
    ++*count;
    return 0;
  }
  int df(const InputType& x, JacobianType& fjac) const {
    Eigen::MatrixXd j;
    residuals.Jacobian(x, &j);
    fjac = j;
    return 0;
  }
  const PositionResiduals& residuals;
  int* count;
};

TcpErrorStats TcpResiduals(const Arm& arm, const io::BabbleLog& log,
                           const std::vector<int>& samples) {
  std::vector<double> e;
  e.reserve(samples.size());
  for (int i : samples) {
    e.push_back((arm.TcpInWorld(log.q.row(i).transpose()) - log.tcp.row(i).transpose()).norm());
  }
  return TcpErrorStatsOf(e);
}

const char* TerminationName(Eigen::LevenbergMarquardtSpace::Status status) {
  using namespace Eigen::LevenbergMarquardtSpace;
  switch (status) {
    case RelativeReductionTooSmall:
      return "relative reduction of the residual below tolerance";
    case RelativeErrorTooSmall:
      return "relative step below tolerance";
    case RelativeErrorAndReductionTooSmall:
      return "step and reduction below tolerance";
    case CosinusTooSmall:
      return "residual orthogonal to the Jacobian";
    case TooManyFunctionEvaluation:
      return "evaluation budget spent";
    case FtolTooSmall:
    case XtolTooSmall:
    case GtolTooSmall:
      return "at machine precision";
    default:
      return "stopped";
  }
}

}  // namespace

bool CalibrationOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (max_evaluations < 1) return fail("max_evaluations: must be >= 1");
  if (!(rank_tolerance > 0.0 && rank_tolerance < 1.0))
    return fail("rank_tolerance: must be in (0, 1)");
  if (identifiability_samples < 20) return fail("identifiability_samples: must be >= 20");
  if (max_samples < 20) return fail("max_samples: must be >= 20");
  return true;
}

std::string CalibrationParameterName(int k) {
  static const char* kPose[] = {"tx", "ty", "tz", "roll", "pitch", "yaw"};
  if (k < 6) return "j" + std::to_string(k + 1) + ".zero_offset";
  if (k < 42) return "j" + std::to_string((k - 6) / 6 + 1) + ".origin." + kPose[(k - 6) % 6];
  if (k < 48) return std::string("base.") + kPose[k - 42];
  static const char* kTool[] = {"tx", "ty", "tz", "tilt_x", "tilt_y"};
  return std::string("tool.") + kTool[k - 48];
}

Eigen::VectorXd DeviationToParameters(const io::ArmDeviation& d) {
  Eigen::VectorXd x(kCalibrationParameters);
  x.head<6>() = d.joint_zero_offsets;
  for (int i = 0; i < 6; ++i) {
    x.segment<3>(6 + 6 * i) = d.joint_origins[i].translation;
    x.segment<3>(9 + 6 * i) = d.joint_origins[i].rpy;
  }
  x.segment<3>(42) = d.base.translation;
  x.segment<3>(45) = d.base.rpy;
  x.segment<3>(48) = d.tool.translation;
  x.segment<2>(51) = d.tool.rpy.head<2>();
  return x;
}

io::ArmDeviation ParametersToDeviation(const Eigen::VectorXd& x) {
  io::ArmDeviation d;
  d.profile = "identified";
  d.joint_zero_offsets = x.head<6>();
  for (int i = 0; i < 6; ++i) {
    d.joint_origins[i].translation = x.segment<3>(6 + 6 * i);
    d.joint_origins[i].rpy = x.segment<3>(9 + 6 * i);
  }
  d.base.translation = x.segment<3>(42);
  d.base.rpy = x.segment<3>(45);
  d.tool.translation = x.segment<3>(48);
  d.tool.rpy = Eigen::Vector3d(x[51], x[52], 0.0);
  return d;
}

std::vector<int> IdentifiableParameters(const Arm& described, const io::BabbleLog& log,
                                        const CalibrationOptions& options) {
  std::vector<int> all(kCalibrationParameters);
  for (int k = 0; k < kCalibrationParameters; ++k) all[k] = k;
  const PositionResiduals r(described, log, Subsample(log.size(), options.identifiability_samples),
                            all, options.use_flange);
  Eigen::MatrixXd j;
  r.Jacobian(Eigen::VectorXd::Zero(kCalibrationParameters), &j);
  // Unit columns: metres and radians then weigh alike, and a parameter the data does not see
  // at all (a zero column) is dropped first.
  // A column that rounding alone makes non-zero (a joint's zero offset when every tracked point
  // lies on that joint's axis, as j6 with a TCP on the tool axis of an arm whose flange frame is
  // turned off link_6's) moves no point by a micrometre per unit: it counts as zero, else the
  // normalisation would make it look identifiable and the fit would wander along it freely.
  const double floor = 1e-6 * std::sqrt(static_cast<double>(j.rows()));
  for (int k = 0; k < j.cols(); ++k) {
    const double n = j.col(k).norm();
    if (n > floor) {
      j.col(k) /= n;
    } else {
      j.col(k).setZero();
    }
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(j);
  const Eigen::MatrixXd& packed = qr.matrixQR();
  const double largest = std::abs(packed(0, 0));
  std::vector<int> identified;
  for (int k = 0; k < std::min<int>(packed.rows(), packed.cols()); ++k) {
    if (std::abs(packed(k, k)) < options.rank_tolerance * largest) break;
    identified.push_back(qr.colsPermutation().indices()[k]);
  }
  std::sort(identified.begin(), identified.end());
  return identified;
}

CalibrationSummary CalibrateArm(const Arm& described, const io::BabbleLog& log,
                                const CalibrationOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw Error("invalid calibration options: " + error);
  Require(log.size() >= 20, described.name(),
          "a calibration needs at least 20 samples, the log has " + std::to_string(log.size()));
  CalibrationSummary summary;
  summary.arm = described.name();
  summary.identified = IdentifiableParameters(described, log, options);
  for (int k = 0; k < kCalibrationParameters; ++k) {
    if (!std::binary_search(summary.identified.begin(), summary.identified.end(), k)) {
      summary.dropped.push_back(k);
    }
  }
  const std::vector<int> samples = Subsample(log.size(), options.max_samples);
  summary.samples = static_cast<int>(samples.size());
  summary.before = TcpResiduals(described, log, samples);

  const PositionResiduals residuals(described, log, samples, summary.identified,
                                    options.use_flange);
  LmFunctor functor(residuals, &summary.evaluations);
  Eigen::LevenbergMarquardt<LmFunctor> lm(functor);
  lm.setMaxfev(options.max_evaluations);
  lm.setXtol(1e-12);
  lm.setFtol(1e-14);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(residuals.inputs());
  const Eigen::LevenbergMarquardtSpace::Status status = lm.minimize(x);
  summary.termination = TerminationName(status);
  summary.deviation = ParametersToDeviation(residuals.Full(x));
  summary.after = TcpResiduals(ApplyDeviation(described, summary.deviation), log, samples);
  return summary;
}

std::string CalibrationSummary::BriefReport() const {
  std::ostringstream s;
  s << "calibrate " << arm << ": " << identified.size() << " of " << kCalibrationParameters
    << " parameters identified on " << samples << " samples; TCP residual RMS "
    << Millimetres(before.rms) << " -> " << Millimetres(after.rms) << " mm, max "
    << Millimetres(before.max) << " -> " << Millimetres(after.max) << " mm (" << termination << ")";
  return s.str();
}

std::string CalibrationSummary::FullReport() const {
  std::ostringstream s;
  s << BriefReport() << "\n  residual evaluations: " << evaluations << "\n  identified:";
  for (int k : identified) s << " " << CalibrationParameterName(k);
  s << "\n  held at zero (redundant or not observable):";
  for (int k : dropped) s << " " << CalibrationParameterName(k);
  s << "\n";
  return s.str();
}

io::BabbleLog ResidualLog(const Arm& calibrated, const io::BabbleLog& log) {
  io::BabbleLog r = log;
  for (int i = 0; i < log.size(); ++i) {
    const RobotModel::EndPoints e = calibrated.EndPointsInWorld(log.q.row(i).transpose());
    r.tcp.row(i) = log.tcp.row(i) - e.tcp.transpose();
    r.flange.row(i) = log.flange.row(i) - e.flange.transpose();
  }
  return r;
}

namespace {

// The cell file's tool as URDF links: `bodyspace_tool` (its shapes) and `tcp` below it, both
// fixed to the mount. The mount joint is `bodyspace_tool`'s, where the tool error then goes.
template <typename ToPose>
void AddTool(const io::ToolDescription& tool, urdf::ModelInterface* model, const ToPose& to_pose) {
  const auto add_link = [&](const std::string& name, const std::string& parent,
                            const Eigen::Isometry3d& origin) {
    auto link = std::make_shared<urdf::Link>();
    link->name = name;
    auto joint = std::make_shared<urdf::Joint>();
    joint->name = parent + "-" + name;
    joint->type = urdf::Joint::FIXED;
    joint->parent_link_name = parent;
    joint->child_link_name = name;
    joint->parent_to_joint_origin_transform = to_pose(origin);
    link->parent_joint = joint;
    const urdf::LinkSharedPtr parent_link = model->links_.at(parent);
    link->setParent(parent_link);
    parent_link->child_links.push_back(link);
    parent_link->child_joints.push_back(joint);
    model->links_[name] = link;
    model->joints_[joint->name] = joint;
    return link;
  };
  const urdf::LinkSharedPtr body =
      add_link("bodyspace_tool", tool.mount, Eigen::Isometry3d::Identity());
  for (const io::ToolShape& shape : tool.collision) {
    auto collision = std::make_shared<urdf::Collision>();
    collision->name = shape.name;
    collision->origin = to_pose(shape.Origin());
    if (shape.kind == io::ToolShape::Kind::kBox) {
      auto box = std::make_shared<urdf::Box>();
      box->dim = urdf::Vector3(shape.size.x(), shape.size.y(), shape.size.z());
      collision->geometry = box;
    } else if (shape.kind == io::ToolShape::Kind::kCylinder) {
      auto cylinder = std::make_shared<urdf::Cylinder>();
      cylinder->radius = shape.radius;
      cylinder->length = shape.length;
      collision->geometry = cylinder;
    } else {
      auto sphere = std::make_shared<urdf::Sphere>();
      sphere->radius = shape.radius;
      collision->geometry = sphere;
    }
    body->collision_array.push_back(collision);
  }
  if (!body->collision_array.empty()) body->collision = body->collision_array.front();
  add_link("tcp", "bodyspace_tool", tool.MountFromTcp());
}

}  // namespace

std::string CalibratedUrdf(const std::string& urdf_path, const io::ArmDeviation& deviation,
                           const RobotLoadOptions& options) {
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(io::ReadFile(urdf_path));
  Require(model != nullptr, urdf_path, "not a valid URDF");
  // The checks of a chain.
  const RobotModel nominal = RobotModel::FromUrdfFile(urdf_path, options);
  auto to_iso = [](const urdf::Pose& p) {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z)
                     .normalized()
                     .toRotationMatrix();
    t.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
    return t;
  };
  auto to_pose = [](const Eigen::Isometry3d& t) {
    urdf::Pose p;
    p.position = urdf::Vector3(t.translation().x(), t.translation().y(), t.translation().z());
    const Eigen::Quaterniond q(t.linear());
    p.rotation = urdf::Rotation(q.x(), q.y(), q.z(), q.w());
    return p;
  };
  for (int i = 0; i < RobotModel::kNumJoints; ++i) {
    const urdf::JointSharedPtr joint = model->joints_.at(nominal.joint_names()[i]);
    const Eigen::Vector3d axis(joint->axis.x, joint->axis.y, joint->axis.z);
    Eigen::Isometry3d origin =
        to_iso(joint->parent_to_joint_origin_transform) * deviation.joint_origins[i].Transform();
    origin.rotate(Eigen::AngleAxisd(deviation.joint_zero_offsets[i], axis.normalized()));
    if (i == 0) origin = deviation.base.Transform() * origin;
    joint->parent_to_joint_origin_transform = to_pose(origin);
  }
  if (options.tool) AddTool(*options.tool, model.get(), to_pose);
  // The tool error moves everything the flange carries: it goes into the first joint below the
  // flange on the way to the tcp (the gripper's mount in the reference URDFs).
  const std::string flange = options.tool              ? options.tool->mount
                             : model->getLink("tool0") ? "tool0"
                                                       : "flange";
  urdf::LinkConstSharedPtr link = model->getLink("tcp");
  urdf::JointSharedPtr mount;
  while (link && link->parent_joint) {
    mount = model->joints_.at(link->parent_joint->name);
    if (mount->parent_link_name == flange) break;
    link = model->getLink(mount->parent_link_name);
  }
  Require(mount && mount->parent_link_name == flange, urdf_path,
          "no joint below '" + flange + "' leads to the tcp link");
  mount->parent_to_joint_origin_transform =
      to_pose(deviation.tool.Transform() * to_iso(mount->parent_to_joint_origin_transform));
  TiXmlDocument* doc = urdf::exportURDF(*model);
  Require(doc != nullptr, urdf_path, "urdfdom could not export the calibrated model");
  TiXmlPrinter printer;
  printer.SetIndent("  ");
  doc->Accept(&printer);
  std::string text = printer.CStr();
  delete doc;
  return text;
}

}  // namespace bodyspace::hw
