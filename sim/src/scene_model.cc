#include "intentsim/sim/scene_model.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "angles.h"
#include "intentsim/predictor/file_rules.h"
#include "intentsim/sim/body_names.h"

namespace intentsim::embedded {
std::string_view MoGazeSceneJson();
std::string_view TwoTablesSceneJson();
}  // namespace intentsim::embedded

namespace intentsim::sim {

// Tolerances of the scene checks, metres.
namespace {
constexpr double kSupportHeightTolerance = 0.003;  // placement point vs support top face
constexpr double kFootprintTolerance = 0.005;      // object footprint vs placement radius
constexpr double kPenetrationTolerance = 0.001;    // object at start vs furniture shapes
constexpr double kSameSurfaceHeight = 0.01;        // placements closer in z share a surface

using nlohmann::json;

std::string FormatNumber(double v) {
  std::ostringstream out;
  out.precision(4);
  out << v;
  return out.str();
}

std::string FormatVector(const Eigen::Vector3d& v) {
  return "(" + FormatNumber(v.x()) + ", " + FormatNumber(v.y()) + ", " + FormatNumber(v.z()) + ")";
}

Eigen::Matrix3d RotationFromRpyDeg(const Eigen::Vector3d& rpy_deg) {
  // URDF rpy: fixed-axis roll about X, then pitch about Y, then yaw about Z = Rz * Ry * Rx.
  const Eigen::Vector3d rpy = rpy_deg * (kPi / 180.0);
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// Half extents of a shape's bounding box in its own frame (cylinder: 2r x 2r x L).
Eigen::Vector3d HalfExtents(const SceneShape& s) {
  if (s.type == SceneShape::Type::kBox) return 0.5 * s.size;
  return Eigen::Vector3d(s.size.x(), s.size.x(), 0.5 * s.size.y());
}

// Half extent of a shape along the unit direction d (given in the shape's parent frame, whose
// rotation to the shape is R_PS).
double ExtentAlong(const SceneShape& s, const Eigen::Matrix3d& R_PS, const Eigen::Vector3d& d) {
  if (s.type == SceneShape::Type::kCylinder) {
    const double c = std::abs(R_PS.col(2).dot(d));
    return s.size.x() * std::sqrt(std::max(0.0, 1.0 - c * c)) + 0.5 * s.size.y() * c;
  }
  const Eigen::Vector3d h = HalfExtents(s);
  return std::abs(R_PS.col(0).dot(d)) * h.x() + std::abs(R_PS.col(1).dot(d)) * h.y() +
         std::abs(R_PS.col(2).dot(d)) * h.z();
}

// Penetration depth of two oriented boxes (separating-axis test); 0 when they do not overlap.
double BoxPenetration(const Eigen::Isometry3d& X_WA, const Eigen::Vector3d& ha,
                      const Eigen::Isometry3d& X_WB, const Eigen::Vector3d& hb) {
  const Eigen::Matrix3d& A = X_WA.linear();
  const Eigen::Matrix3d& B = X_WB.linear();
  const Eigen::Vector3d d = X_WB.translation() - X_WA.translation();
  double depth = std::numeric_limits<double>::infinity();
  auto test = [&](Eigen::Vector3d axis) {
    const double n = axis.norm();
    if (n < 1e-9) return true;
    axis /= n;
    const double ra = std::abs(A.col(0).dot(axis)) * ha.x() +
                      std::abs(A.col(1).dot(axis)) * ha.y() + std::abs(A.col(2).dot(axis)) * ha.z();
    const double rb = std::abs(B.col(0).dot(axis)) * hb.x() +
                      std::abs(B.col(1).dot(axis)) * hb.y() + std::abs(B.col(2).dot(axis)) * hb.z();
    const double overlap = ra + rb - std::abs(d.dot(axis));
    if (overlap <= 0) return false;
    depth = std::min(depth, overlap);
    return true;
  };
  for (int i = 0; i < 3; ++i) {
    if (!test(A.col(i)) || !test(B.col(i))) return 0.0;
  }
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      if (!test(A.col(i).cross(B.col(j)))) return 0.0;
    }
  }
  return depth;
}

}  // namespace

std::string_view SceneBodyKindName(SceneBodyKind kind) {
  switch (kind) {
    case SceneBodyKind::kFurniture:
      return "furniture";
    case SceneBodyKind::kGoal:
      return "goal";
    case SceneBodyKind::kObstacle:
      return "obstacle";
  }
  return "furniture";
}

std::string_view SurfaceKindName(SurfaceKind kind) {
  switch (kind) {
    case SurfaceKind::kTable:
      return "table";
    case SurfaceKind::kShelf:
      return "shelf";
  }
  return "shelf";
}

bool ScenePlacement::Accepts(std::string_view type) const {
  return std::find(accepts.begin(), accepts.end(), type) != accepts.end();
}

// Reads a scene description into a SceneModel, checking every field (friend of SceneModel).
class SceneParser {
 public:
  explicit SceneParser(std::string where) : where_(std::move(where)) {}

  SceneModel Parse(std::string_view text) {
    json root;
    try {
      root = json::parse(text.begin(), text.end());
    } catch (const json::exception& e) {
      // parse_error, and out_of_range for numbers beyond double (e.g. 1e400).
      Fail("(file)", std::string("not valid JSON: ") + e.what());
    }
    if (!root.is_object()) Fail("(file)", "expected a JSON object at the top level");
    CheckFields(root, "(top level)", {"name", "description", "bodies", "placements"});
    scene_.name_ = ReadString(root, "name", "(top level)", true);
    scene_.description_ = ReadString(root, "description", "(top level)", false);
    const json& bodies = Require(root, "bodies", "(top level)");
    if (!bodies.is_array() || bodies.empty())
      Fail("bodies", "expected a non-empty array of bodies");
    for (size_t i = 0; i < bodies.size(); ++i) ParseBody(bodies[i], i);
    const json& placements = Require(root, "placements", "(top level)");
    if (!placements.is_array()) Fail("placements", "expected an array of placements");
    for (size_t i = 0; i < placements.size(); ++i) ParsePlacement(placements[i], i);
    for (ScenePlacement& p : scene_.placements_) {
      p.location = static_cast<int>(
          std::find(scene_.location_bodies_.begin(), scene_.location_bodies_.end(), p.body) -
          scene_.location_bodies_.begin());
    }
    CheckSurfacesGiven();
    CheckPlacementOverlaps();
    ResolveGoals();
    return std::move(scene_);
  }

 private:
  [[noreturn]] void Fail(const std::string& field, const std::string& reason) const {
    throw std::invalid_argument("scene " + where_ + ": " + field + ": " + reason);
  }

  void CheckFields(const json& j, const std::string& field,
                   std::initializer_list<const char*> known) const {
    for (auto it = j.begin(); it != j.end(); ++it) {
      bool found = false;
      for (const char* k : known) found = found || it.key() == k;
      if (!found) {
        std::string list;
        for (const char* k : known) list += (list.empty() ? "" : ", ") + std::string(k);
        Fail(field, "unknown field '" + it.key() + "' (known fields: " + list + ")");
      }
    }
  }

  const json& Require(const json& j, const char* key, const std::string& field) const {
    auto it = j.find(key);
    if (it == j.end()) Fail(field, std::string("missing field '") + key + "'");
    return *it;
  }

  std::string ReadString(const json& j, const char* key, const std::string& field,
                         bool required) const {
    auto it = j.find(key);
    if (it == j.end()) {
      if (required) Fail(field, std::string("missing field '") + key + "'");
      return "";
    }
    if (!it->is_string()) Fail(field + "." + key, "expected a string");
    return it->get<std::string>();
  }

  SurfaceKind ReadSurface(const json& j, const std::string& field) const {
    for (SurfaceKind kind : {SurfaceKind::kTable, SurfaceKind::kShelf}) {
      if (j.is_string() && j.get<std::string>() == SurfaceKindName(kind)) return kind;
    }
    Fail(field, "expected \"table\" or \"shelf\", got " + j.dump() + "; hint: " + kSurfaceHint);
  }

  // Furniture holding placements says what its surfaces are (no default: a table and a shelf
  // are approached and used differently, and neither is a safe guess).
  void CheckSurfacesGiven() const {
    for (int b : scene_.location_bodies_) {
      if (!scene_.bodies_[b].surface) {
        Fail(body_fields_[b] + ".surface",
             "missing field 'surface' (the body holds placements): expected \"table\" or "
             "\"shelf\"; hint: " +
                 std::string(kSurfaceHint));
      }
    }
  }

  static constexpr const char* kSurfaceHint =
      "\"table\" is reached from any side and is where the table is set, \"shelf\" is reached "
      "from the front (its local y) and stores objects";

  double ReadPositive(const json& j, const char* key, const std::string& field,
                      const char* hint) const {
    auto it = j.find(key);
    if (it == j.end()) Fail(field, std::string("missing field '") + key + "' (" + hint + ")");
    if (!it->is_number() || !(it->get<double>() > 0) || !std::isfinite(it->get<double>())) {
      Fail(field + "." + key, std::string("expected a positive number (") + hint + ")");
    }
    return it->get<double>();
  }

  template <int N>
  Eigen::Matrix<double, N, 1> ReadVector(const json& j, const std::string& field) const {
    if (!j.is_array() || j.size() != N) {
      Fail(field, "expected an array of " + std::to_string(N) + " numbers");
    }
    Eigen::Matrix<double, N, 1> v;
    for (int i = 0; i < N; ++i) {
      if (!j[i].is_number() || !std::isfinite(j[i].get<double>())) {
        Fail(field, "expected an array of " + std::to_string(N) + " numbers");
      }
      v[i] = j[i].get<double>();
    }
    return v;
  }

  Eigen::Vector4d ReadColor(const json& j, const std::string& field) const {
    const Eigen::Vector4d c = ReadVector<4>(j, field);
    if ((c.array() < 0).any() || (c.array() > 1).any()) {
      Fail(field, "colour components must be in [0, 1] (red, green, blue, alpha)");
    }
    return c;
  }

  SceneShape ParseShape(const json& j, const std::string& field, const Eigen::Vector4d& rgba) {
    if (!j.is_object()) Fail(field, "expected a shape object");
    const std::string type = ReadString(j, "type", field, true);
    SceneShape s;
    s.rgba = rgba;
    if (type == "box") {
      CheckFields(j, field, {"type", "size", "xyz", "rpy_deg", "color", "support"});
      s.type = SceneShape::Type::kBox;
      if (!j.contains("size"))
        Fail(field, "missing field 'size' (a box needs size [x, y, z], metres)");
      s.size = ReadVector<3>(j.at("size"), field + ".size");
      if ((s.size.array() <= 0).any()) Fail(field + ".size", "box extents must be positive");
    } else if (type == "cylinder") {
      CheckFields(j, field, {"type", "radius", "length", "xyz", "rpy_deg", "color"});
      s.type = SceneShape::Type::kCylinder;
      s.size.x() = ReadPositive(j, "radius", field, "cylinder radius, metres");
      s.size.y() = ReadPositive(j, "length", field, "cylinder length along its local z, metres");
    } else {
      Fail(field + ".type", "shape type '" + type + "' unknown; expected box or cylinder");
    }
    if (j.contains("xyz")) s.X_BS.translation() = ReadVector<3>(j.at("xyz"), field + ".xyz");
    if (j.contains("rpy_deg")) {
      s.X_BS.linear() = RotationFromRpyDeg(ReadVector<3>(j.at("rpy_deg"), field + ".rpy_deg"));
    }
    if (j.contains("color")) s.rgba = ReadColor(j.at("color"), field + ".color");
    if (j.contains("support")) {
      if (!j.at("support").is_boolean()) Fail(field + ".support", "expected true or false");
      s.support = j.at("support").get<bool>();
    }
    return s;
  }

  void ParseBody(const json& j, size_t index) {
    std::string field = "bodies[" + std::to_string(index) + "]";
    if (!j.is_object()) Fail(field, "expected a body object");
    const std::string name = ReadString(j, "name", field, true);
    if (const std::string problem = BodyNameProblem(name, true); !problem.empty()) {
      Fail(field + ".name", "'" + EchoValue(name) + "' " + problem);
    }
    field += " '" + name + "'";
    if (scene_.FindBody(name)) Fail(field + ".name", "duplicate body name '" + name + "'");
    const std::string kind = ReadString(j, "kind", field, true);
    SceneBody body;
    body.name = name;
    std::string start;
    if (kind == "furniture" || kind == "obstacle") {
      body.kind = kind == "furniture" ? SceneBodyKind::kFurniture : SceneBodyKind::kObstacle;
      if (body.kind == SceneBodyKind::kFurniture) {
        CheckFields(j, field,
                    {"name", "kind", "type", "surface", "xyz", "rpy_deg", "color", "shapes"});
        if (j.contains("surface")) body.surface = ReadSurface(j.at("surface"), field + ".surface");
      } else {
        CheckFields(j, field, {"name", "kind", "type", "xyz", "rpy_deg", "color", "shapes"});
      }
      body.X_WB.translation() = ReadVector<3>(Require(j, "xyz", field), field + ".xyz");
      if (j.contains("rpy_deg")) {
        body.X_WB.linear() = RotationFromRpyDeg(ReadVector<3>(j.at("rpy_deg"), field + ".rpy_deg"));
      }
    } else if (kind == "goal") {
      body.kind = SceneBodyKind::kGoal;
      CheckFields(j, field,
                  {"name", "kind", "type", "color", "shapes", "mass", "start", "rest_rpy_deg",
                   "open_container", "color_name"});
      body.mass = ReadPositive(j, "mass", field, "kilograms");
      if (j.contains("open_container")) {
        const json& open = j.at("open_container");
        if (!open.is_boolean()) {
          Fail(field + ".open_container",
               "expected true or false, got " + open.dump() +
                   "; hint: true for an open container (a jug, a bowl), carried more slowly");
        }
        body.open_container = open.get<bool>();
      }
      if (j.contains("color_name")) {
        const json& colour = j.at("color_name");
        if (!colour.is_string() || colour.get<std::string>().empty()) {
          Fail(field + ".color_name",
               "expected a colour word such as \"red\", got " + colour.dump() +
                   "; hint: the task program's colour groups (red, green, blue, pink) match it");
        }
        body.color_name = colour.get<std::string>();
      }
      start = ReadString(j, "start", field, true);
      if (j.contains("rest_rpy_deg")) {
        body.R_LB_rest =
            RotationFromRpyDeg(ReadVector<3>(j.at("rest_rpy_deg"), field + ".rest_rpy_deg"));
      }
    } else {
      Fail(field + ".kind", "kind '" + kind + "' unknown; expected furniture, goal or obstacle");
    }
    body.type = ReadString(j, "type", field, body.kind == SceneBodyKind::kGoal);
    Eigen::Vector4d rgba(0.7, 0.7, 0.7, 1.0);
    if (j.contains("color")) rgba = ReadColor(j.at("color"), field + ".color");
    const json& shapes = Require(j, "shapes", field);
    if (!shapes.is_array() || shapes.empty()) {
      Fail(field + ".shapes", "expected a non-empty array of shapes");
    }
    for (size_t k = 0; k < shapes.size(); ++k) {
      body.shapes.push_back(
          ParseShape(shapes[k], field + ".shapes[" + std::to_string(k) + "]", rgba));
      if (body.shapes.back().support && body.kind != SceneBodyKind::kFurniture) {
        Fail(field + ".shapes[" + std::to_string(k) + "].support",
             "only furniture carries support surfaces");
      }
    }
    body_fields_.push_back(field);
    start_names_.push_back(start);
    scene_.bodies_.push_back(std::move(body));
  }

  void ParsePlacement(const json& j, size_t index) {
    std::string field = "placements[" + std::to_string(index) + "]";
    if (!j.is_object()) Fail(field, "expected a placement object");
    CheckFields(j, field, {"name", "location", "xyz", "radius", "accepts"});
    ScenePlacement p;
    p.name = ReadString(j, "name", field, true);
    if (p.name.empty()) Fail(field + ".name", "must not be empty");
    field += " '" + p.name + "'";
    if (scene_.FindPlacement(p.name))
      Fail(field + ".name", "duplicate placement name '" + p.name + "'");
    const std::string location = ReadString(j, "location", field, true);
    const std::optional<int> body = scene_.FindBody(location);
    if (!body || scene_.bodies_[*body].kind != SceneBodyKind::kFurniture) {
      std::string list;
      for (const SceneBody& b : scene_.bodies_) {
        if (b.kind == SceneBodyKind::kFurniture) list += (list.empty() ? "" : ", ") + b.name;
      }
      Fail(field + ".location",
           "'" + location + "' is not a furniture body (furniture: " + list + ")");
    }
    p.body = *body;
    p.p_BP = ReadVector<3>(Require(j, "xyz", field), field + ".xyz");
    p.radius = ReadPositive(j, "radius", field, "footprint radius, metres");
    const json& accepts = Require(j, "accepts", field);
    if (!accepts.is_array() || accepts.empty()) {
      Fail(field + ".accepts", "expected a non-empty array of object types");
    }
    for (const json& a : accepts) {
      if (!a.is_string()) Fail(field + ".accepts", "expected a non-empty array of object types");
      p.accepts.push_back(a.get<std::string>());
    }
    const SceneBody& furniture = scene_.bodies_[p.body];
    p.p_WP = furniture.X_WB * p.p_BP;
    CheckOnSupport(furniture, p, field);

    auto loc = std::find(scene_.locations_.begin(), scene_.locations_.end(), location);
    if (loc == scene_.locations_.end()) {
      // Locations in body order, whatever the order of the placements.
      int insert_at = 0;
      while (insert_at < static_cast<int>(scene_.location_bodies_.size()) &&
             scene_.location_bodies_[insert_at] < p.body) {
        ++insert_at;
      }
      scene_.locations_.insert(scene_.locations_.begin() + insert_at, location);
      scene_.location_bodies_.insert(scene_.location_bodies_.begin() + insert_at, p.body);
    }
    placement_fields_.push_back(field);
    scene_.placements_.push_back(std::move(p));
  }

  // The placement point must be on the top face of one of its furniture's support boxes.
  void CheckOnSupport(const SceneBody& furniture, const ScenePlacement& p,
                      const std::string& field) const {
    std::string tops;
    for (const SceneShape& s : furniture.shapes) {
      if (!s.support) continue;
      const Eigen::Matrix3d R_WS = furniture.X_WB.linear() * s.X_BS.linear();
      if (s.type != SceneShape::Type::kBox || R_WS(2, 2) < std::cos(2.0 * kPi / 180.0)) {
        Fail(field, "support shape of '" + furniture.name + "' is not a level box");
      }
      const Eigen::Vector3d q = s.X_BS.inverse() * p.p_BP;
      const Eigen::Vector3d h = 0.5 * s.size;
      tops +=
          (tops.empty() ? "" : ", ") + FormatNumber((s.X_BS * Eigen::Vector3d(0, 0, h.z())).z());
      if (std::abs(q.z() - h.z()) <= kSupportHeightTolerance && std::abs(q.x()) <= h.x() &&
          std::abs(q.y()) <= h.y()) {
        return;
      }
    }
    if (tops.empty()) Fail(field, "'" + furniture.name + "' has no support surface");
    Fail(field + ".xyz", "in the air: no support surface of '" + furniture.name + "' under " +
                             FormatVector(p.p_BP) + " (body frame); support tops at z = " + tops);
  }

  void CheckPlacementOverlaps() const {
    const auto& ps = scene_.placements_;
    for (size_t a = 0; a < ps.size(); ++a) {
      for (size_t b = 0; b < a; ++b) {
        if (ps[a].body != ps[b].body) continue;
        const Eigen::Vector3d d = ps[a].p_WP - ps[b].p_WP;
        if (std::abs(d.z()) >= kSameSurfaceHeight) continue;
        const double dist = d.head<2>().norm();
        if (dist < ps[a].radius + ps[b].radius - 1e-9) {
          Fail(placement_fields_[a], "overlaps " + placement_fields_[b] + ": centres " +
                                         FormatNumber(dist) + " m apart, radii " +
                                         FormatNumber(ps[a].radius) + " + " +
                                         FormatNumber(ps[b].radius));
        }
      }
    }
  }

  void ResolveGoals() {
    std::vector<int> start_owner(scene_.placements_.size(), -1);
    for (int b = 0; b < scene_.num_bodies(); ++b) {
      SceneBody& body = scene_.bodies_[b];
      if (body.kind != SceneBodyKind::kGoal) continue;
      const std::string& field = body_fields_[b];
      const std::string& start = start_names_[b];
      const std::optional<int> p = scene_.FindPlacement(start);
      if (!p) Fail(field + ".start", "unknown placement '" + start + "'");
      const ScenePlacement& placement = scene_.placements_[*p];
      if (!placement.Accepts(body.type)) {
        Fail(field + ".start",
             "placement '" + start + "' does not accept type '" + body.type + "'");
      }
      if (start_owner[*p] >= 0) {
        Fail(field + ".start", "placement '" + start + "' is already the start of '" +
                                   scene_.bodies_[start_owner[*p]].name + "'");
      }
      start_owner[*p] = b;
      const double footprint = scene_.FootprintRadius(b);
      if (footprint > placement.radius + kFootprintTolerance) {
        Fail(field + ".start", "footprint radius " + FormatNumber(footprint) +
                                   " m does not fit placement '" + start + "' (radius " +
                                   FormatNumber(placement.radius) + " m)");
      }
      body.start_placement = *p;
      body.X_WB = scene_.PoseAtPlacement(b, *p);
      CheckNotInsideFurniture(body, start, field);
      scene_.goal_bodies_.push_back(b);
      scene_.goal_set_.names.push_back(body.name);
    }
    scene_.goal_set_.locations = scene_.locations_;
  }

  void CheckNotInsideFurniture(const SceneBody& goal, const std::string& start,
                               const std::string& field) const {
    for (const SceneBody& other : scene_.bodies_) {
      if (other.kind == SceneBodyKind::kGoal) continue;
      for (size_t k = 0; k < other.shapes.size(); ++k) {
        for (const SceneShape& s : goal.shapes) {
          const double depth =
              BoxPenetration(goal.X_WB * s.X_BS, HalfExtents(s), other.X_WB * other.shapes[k].X_BS,
                             HalfExtents(other.shapes[k]));
          if (depth > kPenetrationTolerance) {
            Fail(field + ".start", "standing on '" + start + "' it is inside '" + other.name +
                                       "' (shapes[" + std::to_string(k) + "]) by " +
                                       FormatNumber(depth) + " m");
          }
        }
      }
    }
  }

  std::string where_;
  SceneModel scene_;
  std::vector<std::string> body_fields_;       // "bodies[i] 'name'" per body
  std::vector<std::string> placement_fields_;  // "placements[i] 'name'" per placement
  std::vector<std::string> start_names_;       // start placement name per body (goals)
};

SceneModel SceneModel::Parse(std::string_view json_text, const std::string& where) {
  return SceneParser(where).Parse(json_text);
}

SceneModel SceneModel::Load(const std::string& path) {
  return Parse(predictor::ReadTextFile("scene", path), path);
}

const SceneModel& SceneModel::Default() { return Embedded("mogaze"); }

std::string_view SceneModel::EmbeddedText(std::string_view name) {
  if (name == "mogaze") return embedded::MoGazeSceneJson();
  if (name == "two_tables") return embedded::TwoTablesSceneJson();
  throw std::invalid_argument("scene '" + std::string(name) +
                              "' is not embedded; embedded scenes: mogaze, two_tables");
}

const SceneModel& SceneModel::Embedded(std::string_view name) {
  if (name == "mogaze") {
    static const SceneModel scene = Parse(EmbeddedText(name), "(embedded scenes/mogaze.json)");
    return scene;
  }
  if (name == "two_tables") {
    static const SceneModel scene = Parse(EmbeddedText(name), "(embedded scenes/two_tables.json)");
    return scene;
  }
  EmbeddedText(name);  // throws the message naming the embedded scenes
  throw std::logic_error("unreachable");
}

std::vector<std::string> SceneModel::EmbeddedNames() { return {"mogaze", "two_tables"}; }

std::optional<int> SceneModel::FindBody(std::string_view name) const {
  for (int i = 0; i < num_bodies(); ++i) {
    if (bodies_[i].name == name) return i;
  }
  return std::nullopt;
}

std::optional<int> SceneModel::FindPlacement(std::string_view name) const {
  for (int i = 0; i < static_cast<int>(placements_.size()); ++i) {
    if (placements_[i].name == name) return i;
  }
  return std::nullopt;
}

Eigen::Isometry3d SceneModel::PoseAtPlacement(int body, int placement) const {
  if (body < 0 || body >= num_bodies() || bodies_[body].kind != SceneBodyKind::kGoal) {
    throw std::invalid_argument("SceneModel::PoseAtPlacement: body " + std::to_string(body) +
                                " is not a goal of scene '" + name_ + "'");
  }
  if (placement < 0 || placement >= static_cast<int>(placements_.size())) {
    throw std::invalid_argument("SceneModel::PoseAtPlacement: placement " +
                                std::to_string(placement) + " out of range [0, " +
                                std::to_string(placements_.size()) + ")");
  }
  const SceneBody& b = bodies_[body];
  const ScenePlacement& p = placements_[placement];
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.linear() = bodies_[p.body].X_WB.linear() * b.R_LB_rest;
  // Lowest point of the shapes relative to the body origin, along world z.
  double bottom = std::numeric_limits<double>::infinity();
  for (const SceneShape& s : b.shapes) {
    const Eigen::Matrix3d R_WS = X_WB.linear() * s.X_BS.linear();
    const double centre_z = (X_WB.linear() * s.X_BS.translation()).z();
    bottom = std::min(bottom, centre_z - ExtentAlong(s, R_WS, Eigen::Vector3d::UnitZ()));
  }
  X_WB.translation() = p.p_WP - Eigen::Vector3d(0, 0, bottom);
  return X_WB;
}

double SceneModel::FootprintRadius(int body) const {
  const SceneBody& b = bodies_.at(body);
  double radius = 0.0;
  for (const SceneShape& s : b.shapes) {
    const Eigen::Matrix3d R_LS = b.R_LB_rest * s.X_BS.linear();
    const Eigen::Vector3d c = b.R_LB_rest * s.X_BS.translation();
    if (s.type == SceneShape::Type::kCylinder && std::abs(R_LS(2, 2)) > 0.999) {
      radius = std::max(radius, c.head<2>().norm() + s.size.x());
      continue;
    }
    const Eigen::Vector3d h = HalfExtents(s);
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d local((corner & 1) ? h.x() : -h.x(), (corner & 2) ? h.y() : -h.y(),
                                  (corner & 4) ? h.z() : -h.z());
      radius = std::max(radius, (c + R_LS * local).head<2>().norm());
    }
  }
  return radius;
}

}  // namespace intentsim::sim
