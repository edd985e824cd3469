#include "intentsim/sim/human_model.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "intentsim/predictor/file_rules.h"

namespace intentsim::embedded {
std::string_view MoGazeHumanModelJson();
}

namespace intentsim::sim {
namespace {

using nlohmann::json;

[[noreturn]] void Fail(const std::string& where, const std::string& what) {
  throw std::invalid_argument("human model " + where + ": " + what);
}

Eigen::Vector3d ReadVector3(const json& j, const std::string& where, const std::string& field) {
  if (!j.is_array() || j.size() != 3) Fail(where, field + ": expected an array of 3 numbers");
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    if (!j[i].is_number()) Fail(where, field + ": expected an array of 3 numbers");
    v[i] = j[i].get<double>();
  }
  return v;
}

Eigen::Isometry3d PoseFromXyzRpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy) {
  // URDF rpy: fixed-axis roll about X, then pitch about Y, then yaw about Z = Rz * Ry * Rx.
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  X.translation() = xyz;
  return X;
}

LinkShape ParseShape(const json& j, const std::string& where) {
  LinkShape s;
  const std::string type = j.value("type", "");
  if (type == "box") {
    s.type = LinkShape::Type::kBox;
    s.size = ReadVector3(j.at("size"), where, "size");
  } else if (type == "cylinder") {
    s.type = LinkShape::Type::kCylinder;
    s.size = {j.at("radius").get<double>(), j.at("length").get<double>(), 0.0};
  } else if (type == "sphere") {
    s.type = LinkShape::Type::kSphere;
    s.size = {j.at("radius").get<double>(), 0.0, 0.0};
  } else {
    Fail(where, "shape type '" + type + "' unknown; expected box, cylinder or sphere");
  }
  if ((s.size.array() < 0).any() || s.size.x() <= 0) Fail(where, "shape sizes must be positive");
  s.X_JS = PoseFromXyzRpy(ReadVector3(j.at("xyz"), where, "xyz"),
                          ReadVector3(j.at("rpy"), where, "rpy"));
  return s;
}

}  // namespace

std::optional<int> HumanModel::FindJoint(std::string_view name) const {
  for (int i = 0; i < num_joints(); ++i) {
    if (joints_[i].name == name) return i;
  }
  return std::nullopt;
}

HumanModel HumanModel::Parse(std::string_view json_text, const std::string& where) {
  json doc;
  try {
    doc = json::parse(json_text);
  } catch (const json::parse_error& e) {
    Fail(where, std::string("not valid JSON: ") + e.what());
  }
  HumanModel m;
  try {
    const json& joints = doc.at("joints");
    if (!joints.is_array() || joints.size() != kNumHumanJoints) {
      Fail(where, "joints: expected " + std::to_string(kNumHumanJoints) + " joints, got " +
                      std::to_string(joints.is_array() ? joints.size() : 0));
    }
    for (const json& jj : joints) {
      HumanJointSpec spec;
      spec.name = jj.at("name").get<std::string>();
      const std::string jwhere = where + ", joint '" + spec.name + "'";
      if (m.FindJoint(spec.name)) Fail(jwhere, "duplicate joint name");
      if (jj.at("parent").is_null()) {
        if (!m.joints_.empty()) Fail(jwhere, "only the first joint may have no parent");
      } else {
        auto parent = m.FindJoint(jj.at("parent").get<std::string>());
        if (!parent) {
          Fail(jwhere, "parent '" + jj.at("parent").get<std::string>() +
                           "' must be a joint listed before it");
        }
        spec.parent = *parent;
      }
      if (m.joints_.empty() == false && spec.parent < 0) Fail(jwhere, "missing parent");
      spec.default_offset = ReadVector3(jj.at("offset"), jwhere, "offset");
      for (const json& js : jj.at("shapes")) spec.shapes.push_back(ParseShape(js, jwhere));
      m.joints_.push_back(std::move(spec));
    }
    // Column names follow from the joint order; the file lists them so users can read them, and
    // they must agree.
    m.columns_ = {"baseTransX", "baseTransY", "baseTransZ"};
    for (const auto& j : m.joints_) {
      for (const char* axis : {"RotX", "RotY", "RotZ"}) m.columns_.push_back(j.name + axis);
    }
    const auto listed = doc.at("columns").get<std::vector<std::string>>();
    if (listed != m.columns_) {
      Fail(where, "columns: expected baseTransX/Y/Z then <joint>RotX/Y/Z in joint order (" +
                      std::to_string(kNumJointColumns) + " names)");
    }
    for (int i = 1; i < m.num_joints(); ++i) {
      for (const char* axis : {"TransX", "TransY", "TransZ"}) {
        m.fixed_keys_.push_back(m.joints_[i].name + axis);
      }
    }
    auto point = [&](const char* key) {
      const json& jp = doc.at("points").at(key);
      auto joint = m.FindJoint(jp.at("joint").get<std::string>());
      if (!joint) Fail(where, std::string("points.") + key + ": unknown joint");
      return HumanPoint{*joint, ReadVector3(jp.at("xyz"), where, std::string("points.") + key)};
    };
    m.left_hand_ = point("lhand");
    m.right_hand_ = point("rhand");
    m.goggles_ = point("goggles");
  } catch (const json::exception& e) {
    Fail(where, std::string("missing or mistyped field: ") + e.what());
  }
  return m;
}

HumanModel HumanModel::Load(const std::string& path) {
  return Parse(predictor::ReadTextFile("human model", path), path);
}

const HumanModel& HumanModel::MoGaze() {
  static const HumanModel kModel =
      Parse(embedded::MoGazeHumanModelJson(), "(embedded assets/human/mogaze_human.json)");
  return kModel;
}

BoneOffsets HumanModel::default_offsets() const {
  BoneOffsets o;
  for (int j = 0; j < num_joints(); ++j) o.col(j) = joints_[j].default_offset;
  o.col(0).setZero();
  return o;
}

BoneOffsets HumanModel::OffsetsFromFixed(const std::vector<std::string>& keys,
                                         const std::vector<double>& values) const {
  if (keys.size() != values.size()) {
    throw std::invalid_argument("keys_fixed has " + std::to_string(keys.size()) +
                                " names but values_fixed has " + std::to_string(values.size()) +
                                " values; they must match");
  }
  BoneOffsets o = BoneOffsets::Zero();
  std::vector<bool> seen(fixed_keys_.size(), false);
  for (size_t k = 0; k < keys.size(); ++k) {
    auto it = std::find(fixed_keys_.begin(), fixed_keys_.end(), keys[k]);
    if (it == fixed_keys_.end()) {
      throw std::invalid_argument("keys_fixed: unknown joint offset name '" + keys[k] +
                                  "'; expected <joint>TransX/Y/Z, e.g. 'pelvisTransZ'");
    }
    const size_t idx = it - fixed_keys_.begin();
    if (seen[idx]) throw std::invalid_argument("keys_fixed: '" + keys[k] + "' appears twice");
    seen[idx] = true;
    o(static_cast<int>(idx % 3), static_cast<int>(idx / 3) + 1) = values[k];
  }
  for (size_t idx = 0; idx < seen.size(); ++idx) {
    if (!seen[idx]) {
      throw std::invalid_argument("keys_fixed: '" + fixed_keys_[idx] + "' is missing; expected " +
                                  std::to_string(kNumFixedValues) + " offsets");
    }
  }
  return o;
}

std::vector<double> HumanModel::FixedFromOffsets(const BoneOffsets& offsets) const {
  std::vector<double> v(kNumFixedValues);
  for (int k = 0; k < kNumFixedValues; ++k) v[k] = offsets(k % 3, k / 3 + 1);
  return v;
}

std::pair<double, double> CosSin(double x) {
  // Most joint angles of a posture are exactly zero: cos 0 = 1, sin(+-0) = +-0.
  if (x == 0.0) return {1.0, x};
  if (!(std::abs(x) <= 1e5)) return {std::cos(x), std::sin(x)};
  // x = k pi/2 + r. pi/2 in three parts, the first two with at most 33 significant bits, so
  // that k times either is exact for |k| < 2^20; the third is the rest (pi/2 - part1 - part2 -
  // part3 ~ 1e-37). k rounded half away from zero by truncation (not std::nearbyint, which
  // follows the rounding mode and is a library call without SSE4.1).
  constexpr double kTwoOverPi = 0.6366197723675814;
  constexpr double kHalfPi1 = 0x1.921fb544p+0;
  constexpr double kHalfPi2 = 0x1.0b4611a6p-34;
  constexpr double kHalfPi3 = 0x1.3198a2e037073p-69;
  const double y = x * kTwoOverPi;
  const long quadrant = static_cast<long>(y + std::copysign(0.5, y));
  const double k = static_cast<double>(quadrant);
  const double r = ((x - k * kHalfPi1) - k * kHalfPi2) - k * kHalfPi3;
  // Taylor series at |r| <= pi/4 (+ a rounding): sin to r^17, cos to r^16; the first terms left
  // out are below 1.1e-19 and 2e-18 there.
  const double r2 = r * r;
  const double ps =
      -1.0 / 6 +
      r2 * (1.0 / 120 +
            r2 * (-1.0 / 5040 +
                  r2 * (1.0 / 362880 +
                        r2 * (-1.0 / 39916800 +
                              r2 * (1.0 / 6227020800 +
                                    r2 * (-1.0 / 1307674368000 + r2 * (1.0 / 355687428096000)))))));
  const double pc =
      1.0 / 24 +
      r2 * (-1.0 / 720 +
            r2 * (1.0 / 40320 + r2 * (-1.0 / 3628800 + r2 * (1.0 / 479001600 +
                                                             r2 * (-1.0 / 87178291200 +
                                                                   r2 * (1.0 / 20922789888000))))));
  const double sin_r = r + r * r2 * ps;
  const double cos_r = 1.0 + r2 * (-0.5 + r2 * pc);
  switch (quadrant & 3) {
    case 0:
      return {cos_r, sin_r};
    case 1:
      return {-sin_r, cos_r};
    case 2:
      return {-cos_r, -sin_r};
    default:
      return {sin_r, -cos_r};
  }
}

Eigen::Matrix3d JointRotation(double a, double b, double c) {
  const auto [ca, sa] = CosSin(a);
  const auto [cb, sb] = CosSin(b);
  const auto [cc, sc] = CosSin(c);
  // Rx(a) * Ry(b) * Rz(c), expanded.
  Eigen::Matrix3d R;
  R << cb * cc, -cb * sc, sb, sa * sb * cc + ca * sc, -sa * sb * sc + ca * cc, -sa * cb,
      -ca * sb * cc + sa * sc, ca * sb * sc + sa * cc, ca * cb;
  return R;
}

namespace {

void CheckRow(const Eigen::Ref<const Eigen::VectorXd>& values) {
  if (values.size() != kNumJointColumns) {
    throw std::invalid_argument("forward kinematics: expected " + std::to_string(kNumJointColumns) +
                                " joint values, got " + std::to_string(values.size()));
  }
}

void JointFrame(const HumanModel& model, const BoneOffsets& offsets,
                const Eigen::Ref<const Eigen::VectorXd>& values, int j, HumanPose* pose) {
  auto& X = pose->X_WJ;
  const Eigen::Isometry3d& X_WP = X[model.joint(j).parent];
  X[j].translation() = X_WP.translation() + X_WP.linear() * offsets.col(j);
  const double a = values[3 + 3 * j], b = values[4 + 3 * j], c = values[5 + 3 * j];
  if (a == 0.0 && b == 0.0 && c == 0.0) {
    X[j].linear() = X_WP.linear();
  } else {
    X[j].linear() = X_WP.linear() * JointRotation(a, b, c);
  }
  X[j].makeAffine();
}

void PosePoints(const HumanModel& model, HumanPose* pose) {
  const auto& X = pose->X_WJ;
  auto point = [&](const HumanPoint& p) { return X[p.joint] * p.p_JP; };
  pose->p_WLHand = point(model.left_hand());
  pose->p_WRHand = point(model.right_hand());
  const Eigen::Isometry3d& X_WH = X[model.goggles().joint];
  pose->X_WGoggles.linear() = X_WH.linear();
  pose->X_WGoggles.translation() = point(model.goggles());
  pose->X_WGoggles.makeAffine();
}

// Throws std::invalid_argument unless lowest <= joint < kNumHumanJoints.
void CheckJoint(const char* function, int joint, int lowest) {
  if (joint < lowest || joint >= kNumHumanJoints) {
    throw std::invalid_argument(std::string(function) + ": joint " + std::to_string(joint) +
                                " outside " + std::to_string(lowest) + ".." +
                                std::to_string(kNumHumanJoints - 1) +
                                (lowest > 0 ? " (the joints below the base)" : ""));
  }
}

void BaseJointFrame(const Eigen::Ref<const Eigen::VectorXd>& values, HumanPose* pose) {
  Eigen::Isometry3d& X = pose->X_WJ[0];
  X.linear() = JointRotation(values[3], values[4], values[5]);
  X.translation() = values.head<3>();
  X.makeAffine();
}

}  // namespace

void ForwardKinematics(const HumanModel& model, const BoneOffsets& offsets,
                       const Eigen::Ref<const Eigen::VectorXd>& values, HumanPose* pose) {
  CheckRow(values);
  BaseJointFrame(values, pose);
  for (int j = 1; j < kNumHumanJoints; ++j) JointFrame(model, offsets, values, j, pose);
  PosePoints(model, pose);
}

void ChainForwardKinematics(const HumanModel& model, const BoneOffsets& offsets,
                            const Eigen::Ref<const Eigen::VectorXd>& values, int joint,
                            HumanPose* pose, int known) {
  CheckRow(values);
  CheckJoint("ChainForwardKinematics", joint, 0);
  std::array<int, kNumHumanJoints> chain{};
  int length = 0;
  int j = joint;
  for (; j > 0 && j != known; j = model.joint(j).parent) chain[length++] = j;
  if (known >= 0 && j != known) {
    throw std::invalid_argument("ChainForwardKinematics: joint " + std::to_string(known) +
                                " is not an ancestor of joint " + std::to_string(joint));
  }
  if (known < 0) BaseJointFrame(values, pose);
  while (length > 0) JointFrame(model, offsets, values, chain[--length], pose);
}

void UpdateForwardKinematics(const HumanModel& model, const BoneOffsets& offsets,
                             const Eigen::Ref<const Eigen::VectorXd>& values, int joint,
                             HumanPose* pose) {
  CheckRow(values);
  CheckJoint("UpdateForwardKinematics", joint, 1);
  // Parents come before their children: a joint is in the subtree when it is `joint` or its
  // parent is.
  std::array<bool, kNumHumanJoints> in_subtree{};
  for (int j = joint; j < kNumHumanJoints; ++j) {
    in_subtree[j] = j == joint || (model.joint(j).parent >= 0 && in_subtree[model.joint(j).parent]);
    if (in_subtree[j]) JointFrame(model, offsets, values, j, pose);
  }
  PosePoints(model, pose);
}

}  // namespace intentsim::sim
