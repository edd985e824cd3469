#include "intentsim/sim/recording.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <regex>
#include <stdexcept>

#include "intentsim/sim/body_names.h"

namespace intentsim::sim {
namespace fs = std::filesystem;

const char* BodyKindName(BodyKind kind) {
  switch (kind) {
    case BodyKind::kGoal:
      return "goal";
    case BodyKind::kLocation:
      return "location";
    case BodyKind::kObstacle:
      return "obstacle";
    case BodyKind::kTracker:
      return "tracker";
    case BodyKind::kOther:
      return "other";
  }
  return "other";
}

std::string BodyNameProblem(const std::string& name, bool scene_body) {
  constexpr size_t kMaxBytes = 32;
  if (name.empty()) return "must not be empty";
  if (name.size() > kMaxBytes) {
    return "is " + std::to_string(name.size()) + " bytes, at most " + std::to_string(kMaxBytes) +
           " (a segment label holds 32)";
  }
  for (unsigned char c : name) {
    if (!std::isalnum(c) && c != '_' && c != '-' && c != '.') {
      return "holds the character " + EchoValue(std::string(1, static_cast<char>(c))) +
             "; use letters, digits, '_', '-' and '.'";
    }
  }
  if (name == "null") return "is reserved: 'null' labels the frames without a pick";
  if (scene_body && name == "goggles") {
    return "is reserved: 'goggles' is the eye tracker's body, which every recording adds";
  }
  return "";
}

std::string EchoValue(const std::string& text) {
  constexpr size_t kMaxEcho = 60;
  std::string out;
  for (size_t i = 0; i < text.size() && i < kMaxEcho; ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      char hex[8];
      std::snprintf(hex, sizeof(hex), "\\x%02X", c);
      out += hex;
    }
  }
  if (text.size() > kMaxEcho) out += "... (" + std::to_string(text.size()) + " bytes)";
  return out;
}

BodyKind InferBodyKind(const std::string& name) {
  auto has = [&](const char* s) { return name.find(s) != std::string::npos; };
  if (name == "goggles") return BodyKind::kTracker;
  if (has("table") || has("shelf")) return BodyKind::kLocation;
  if (has("chair")) return BodyKind::kObstacle;
  if (has("cup") || has("plate") || has("jug") || has("bowl")) return BodyKind::kGoal;
  return BodyKind::kOther;
}

Eigen::Quaterniond QuaternionFromXyzw(double x, double y, double z, double w) {
  // Eigen's quaternion constructor takes w first.
  return Eigen::Quaterniond(w, x, y, z);
}

Eigen::Quaterniond QuaternionFromRow(const BodyTrajectory& poses, int index) {
  const auto row = poses.row(index);
  return QuaternionFromXyzw(row[3], row[4], row[5], row[6]);
}

Eigen::Isometry3d PoseFromRow(const BodyTrajectory& poses, int index) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = QuaternionFromRow(poses, index).normalized().toRotationMatrix();
  X.translation() = poses.row(index).head<3>().transpose();
  return X;
}

BodyRow RowFromPose(const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond q(X.linear());
  BodyRow r;
  r << X.translation().x(), X.translation().y(), X.translation().z(), q.x(), q.y(), q.z(), q.w();
  return r;
}

std::optional<int> MoGazeBodyId(const std::string& name) {
  // Byte-wise sorted keys "body 1", "body 10", ..., "body 16", "body 2", ..., "body 9" give the
  // order of the real files: table, cup_red, laiva_shelf, vesken_shelf, plate_blue, jug, goggles,
  // plate_green, plate_red, cup_green, cup_blue, red_chair, cup_pink, plate_pink, bowl, blue_chair.
  static const std::pair<const char*, int> kIds[] = {
      {"table", 1},       {"cup_red", 10},   {"laiva_shelf", 11}, {"vesken_shelf", 12},
      {"plate_blue", 13}, {"jug", 14},       {"goggles", 15},     {"plate_green", 16},
      {"plate_red", 2},   {"cup_green", 3},  {"cup_blue", 4},     {"red_chair", 5},
      {"cup_pink", 6},    {"plate_pink", 7}, {"bowl", 8},         {"blue_chair", 9}};
  for (const auto& [n, id] : kIds) {
    if (name == n) return id;
  }
  return std::nullopt;
}

void AssignBodyIds(std::vector<RecordedBody>* bodies) {
  int next = 17;
  for (auto& b : *bodies) b.id = MoGazeBodyId(b.name).value_or(next++);
}

const RecordedBody* Recording::FindBody(const std::string& body_name) const {
  for (const auto& b : bodies) {
    if (b.name == body_name) return &b;
  }
  return nullptr;
}

std::pair<int, int> ParseRecordingName(const std::string& name) {
  static const std::regex kPattern(R"(p(\d+)_(\d+)$)");
  std::smatch m;
  const std::string base = fs::path(name).filename().string();
  if (!std::regex_match(base, m, kPattern)) {
    throw std::invalid_argument("recording name '" + base +
                                "' is not of the form pP_S (e.g. 'p1_1')");
  }
  // Participant and session numbers are at most 9999 (docs/reliability.md, "Limits"), checked on
  // the digits so that no conversion overflows.
  auto number = [&](int k, const char* what) {
    std::string digits = m[k].str();
    digits.erase(0, std::min(digits.find_first_not_of('0'), digits.size() - 1));
    if (digits.size() > 4) {
      throw std::invalid_argument("recording name '" + base + "': " + what + " " +
                                  (digits.size() > 20 ? digits.substr(0, 20) + "..." : digits) +
                                  " is beyond the limit of 9999; hint: a recording is named pP_S, "
                                  "e.g. 'p1_1'");
    }
    return std::stoi(digits);
  };
  return {number(1, "participant"), number(2, "session")};
}

}  // namespace intentsim::sim
