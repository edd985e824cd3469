#include "intentsim/sim/recording_io.h"

#include <tinyxml2.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <optional>
#include <regex>
#include <sstream>
#include <stdexcept>

#include "atomic_file.h"
#include "hdf5_io.h"
#include "intentsim/predictor/file_rules.h"
#include "intentsim/sim/body_names.h"
#include "intentsim/sim/huge_pages.h"
#include "intentsim/sim/recording_source.h"

namespace intentsim::sim {
namespace fs = std::filesystem;
using predictor::Segment;

namespace {

constexpr int kLabelBytes = 32;  // humoro's segment label dtype: S32
// The human_data attribute listing the recording's other files (written by WriteRecording).
constexpr const char* kRecordingFilesAttribute = "recording_files";

struct SegmentRecord {
  long long start;
  long long end;
  char label[kLabelBytes];
};

std::string FileOf(const std::string& prefix, const char* stream) {
  return prefix + "_" + stream + ".hdf5";
}

std::string SceneXmlPath(const std::string& prefix) {
  return (fs::path(prefix).parent_path() / "scene.xml").string();
}

[[noreturn]] void ThrowNoFiniteRow(const std::string& where) {
  throw std::runtime_error(where + ": every row holds NaN or infinite values; nothing to read");
}

// Fills non-finite rows from the nearest earlier valid row (later for leading rows); returns the
// count of filled rows. Throws when no row is valid.
template <typename Matrix>
int FillNonFiniteRows(Matrix* m, const std::string& where) {
  const Eigen::Index n = m->rows();
  Eigen::Index first_valid = -1;
  for (Eigen::Index i = 0; i < n && first_valid < 0; ++i) {
    if (m->row(i).allFinite()) first_valid = i;
  }
  if (first_valid < 0) ThrowNoFiniteRow(where);
  int filled = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (m->row(i).allFinite()) continue;
    m->row(i) = m->row(i < first_valid ? first_valid : i - 1);
    ++filled;
  }
  return filled;
}

// --- scene.xml -------------------------------------------------------------------------------

// A body id as the files spell it: decimal digits without sign or leading zeros, at most
// INT_MAX; nullopt otherwise (`010`, `+10`, `4294967306`).
std::optional<int> ParseBodyId(const std::string& text) {
  static const std::regex kId(R"(0|[1-9][0-9]{0,9})");
  if (!std::regex_match(text, kId)) return std::nullopt;
  const long long id = std::stoll(text);
  if (id > std::numeric_limits<int>::max()) return std::nullopt;
  return static_cast<int>(id);
}

// `text` with the five XML special characters as entities.
std::string XmlEscaped(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

struct SceneXmlBody {
  int id = 0;
  std::string name;
  std::string kind;
  Eigen::Vector4d rgba = Eigen::Vector4d(0.6, 0.6, 0.6, 1.0);
  std::string mesh;
};

std::vector<SceneXmlBody> ReadSceneXml(const std::string& path) {
  tinyxml2::XMLDocument doc;
  if (!fs::exists(path)) {
    throw std::runtime_error(path +
                             ": file not found; scene.xml beside the recording maps the body ids "
                             "of object_data to names (copy it from the dataset)");
  }
  const std::string text = predictor::ReadTextFile("scene.xml", path);
  if (doc.Parse(text.data(), text.size()) != tinyxml2::XML_SUCCESS) {
    throw std::runtime_error(path + ": not valid XML (" + std::string(doc.ErrorStr()) + ")");
  }
  const tinyxml2::XMLElement* root = doc.RootElement();
  if (!root) throw std::runtime_error(path + ": no root element");
  std::vector<SceneXmlBody> bodies;
  for (const auto* e = root->FirstChildElement("body"); e; e = e->NextSiblingElement("body")) {
    SceneXmlBody b;
    const char* name = e->Attribute("name");
    const char* id = e->Attribute("id");
    const std::string where = path + ", line " + std::to_string(e->GetLineNum());
    if (!id || !name || !*name) {
      throw std::runtime_error(where + ": <body> needs an integer id and a name");
    }
    const std::optional<int> parsed = ParseBodyId(id);
    if (!parsed) {
      throw std::runtime_error(where + ", attribute id: '" + EchoValue(id) +
                               "' is not a body id; hint: a whole number from 0 to 2147483647 "
                               "without sign or leading zeros");
    }
    b.id = *parsed;
    b.name = name;
    if (const std::string problem = BodyNameProblem(b.name, false); !problem.empty()) {
      throw std::runtime_error(where + ", attribute name: '" + EchoValue(b.name) + "' " + problem);
    }
    if (const char* kind = e->Attribute("kind")) b.kind = kind;
    if (const auto* mesh = e->FirstChildElement("meshfile")) {
      if (const char* src = mesh->Attribute("src")) b.mesh = src;
    }
    if (const auto* color = e->FirstChildElement("color"); color && color->GetText()) {
      // Text order is A R G B (humoro builds RGBA = [f1, f2, f3, f0]).
      std::istringstream in(color->GetText());
      double a, r, g, bl;
      if (in >> a >> r >> g >> bl) b.rgba = {r, g, bl, a};
    }
    for (const auto& other : bodies) {
      if (other.id == b.id) {
        throw std::runtime_error(path + ": body id " + std::to_string(b.id) + " used by '" +
                                 other.name + "' and '" + b.name + "'");
      }
      if (other.name == b.name) {
        throw std::runtime_error(path + ": body name '" + b.name + "' given to ids " +
                                 std::to_string(other.id) + " and " + std::to_string(b.id) +
                                 "; hint: every body needs a name of its own");
      }
    }
    bodies.push_back(std::move(b));
  }
  return bodies;
}

void WriteSceneXml(const std::string& path, const std::vector<RecordedBody>& bodies) {
  for (const auto& b : bodies) {
    if (const std::string problem = BodyNameProblem(b.name, false); !problem.empty()) {
      throw std::invalid_argument(path + ": body name '" + EchoValue(b.name) + "' " + problem);
    }
  }
  WriteFileAtomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp);
    out << "<?xml version=\"1.0\"?>\n<scene>\n";
    char buf[128];
    for (const auto& b : bodies) {
      out << "  <body id=\"" << b.id << "\" name=\"" << XmlEscaped(b.name) << "\" kind=\""
          << BodyKindName(b.kind) << "\">\n";
      if (!b.mesh.empty()) out << "    <meshfile src=\"" << XmlEscaped(b.mesh) << "\"/>\n";
      std::snprintf(buf, sizeof(buf), "%.4f %.4f %.4f %.4f", b.rgba[3], b.rgba[0], b.rgba[1],
                    b.rgba[2]);
      out << "    <color>" << buf << "</color>\n  </body>\n";
    }
    out << "</scene>\n";
    out.close();
    if (!out) throw std::runtime_error(tmp + ": write failed (disk full?)");
  });
}

// --- human_data ------------------------------------------------------------------------------

// The scalar string attributes of `ds`, by name.
std::map<std::string, std::string> ScalarStringAttributes(const H5::DataSet& ds,
                                                          const std::string& where) {
  std::map<std::string, std::string> out;
  const int n_attrs = ds.getNumAttrs();
  for (int a = 0; a < n_attrs; ++a) {
    H5::Attribute attr = ds.openAttribute(static_cast<unsigned>(a));
    const std::string name = attr.getName();
    if (attr.getTypeClass() == H5T_STRING && attr.getSpace().getSimpleExtentNpoints() == 1 &&
        attr.getSpace().getSimpleExtentNdims() == 0) {
      out[name] = h5::ReadStringAttr(ds, where, name);
    }
  }
  return out;
}

// An open human_data: its dataset, its rows and the model column of each file column.
struct HumanStream {
  H5::H5File file;
  H5::DataSet data;
  hsize_t rows = 0;
  std::vector<int> to_model;
};

// Opens human_data and reads all but its frames into `rec` (offsets, attributes,
// report.frames_human).
HumanStream OpenHuman(const std::string& file, const HumanModel& model, Recording* rec) {
  HumanStream stream;
  stream.file = h5::OpenRead(file);
  try {
    hsize_t cols = 0;
    stream.data =
        h5::OpenMatrix(stream.file, file, "data", kNumJointColumns, 1, &stream.rows, &cols);
    const H5::DataSet& ds = stream.data;
    const std::string where = file + ", dataset data";
    auto description = h5::ReadStringsAttr(ds, where, "description");
    if (description.size() != kNumJointColumns) {
      throw std::runtime_error(where + ", attribute description: expected " +
                               std::to_string(kNumJointColumns) + " column names, found " +
                               std::to_string(description.size()));
    }
    // Columns may come in any order; map each to the model's column.
    const auto& columns = model.column_names();
    stream.to_model.assign(kNumJointColumns, -1);
    std::vector<bool> seen(kNumJointColumns, false);
    for (int c = 0; c < kNumJointColumns; ++c) {
      auto it = std::find(columns.begin(), columns.end(), description[c]);
      if (it == columns.end()) {
        throw std::runtime_error(where + ", attribute description: unknown joint column '" +
                                 description[c] + "' (column " + std::to_string(c) +
                                 "); expected MoGaze names such as 'baseTransX' or 'headRotZ'");
      }
      const int m = static_cast<int>(it - columns.begin());
      if (seen[m]) {
        throw std::runtime_error(where + ", attribute description: column '" + description[c] +
                                 "' appears twice");
      }
      seen[m] = true;
      stream.to_model[c] = m;
    }
    try {
      rec->offsets = model.OffsetsFromFixed(h5::ReadStringsAttr(ds, where, "keys_fixed"),
                                            h5::ReadDoublesAttr(ds, where, "values_fixed"));
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(where + ": " + e.what());
    }
    if (!rec->offsets.allFinite()) {
      throw std::runtime_error(where + ", attribute values_fixed: NaN or infinite bone offset");
    }
    // Extra attributes the project writes (seed, generator); any other scalar string is kept.
    for (auto& [name, value] : ScalarStringAttributes(ds, where)) rec->attributes[name] = value;
  } catch (const H5::Exception& e) {
    h5::ThrowIfOutOfMemory(file);
    throw std::runtime_error(file + ": HDF5 error reading human data (" + e.getDetailMsg() + ")");
  }
  rec->report.frames_human = static_cast<int>(stream.rows);
  return stream;
}

// Rows `data` (file column order, one frame per row) into `joints` from row `at` on, in the
// model's column order. Row by row: both matrices are row-major, a column at a time would stride
// through them.
void MapJointRows(const h5::MatrixRM& data, const std::vector<int>& to_model, Eigen::Index at,
                  JointTrajectory* joints) {
  for (Eigen::Index r = 0; r < data.rows(); ++r) {
    for (int c = 0; c < kNumJointColumns; ++c) (*joints)(at + r, to_model[c]) = data(r, c);
  }
}

void ReadHuman(const std::string& file, const HumanModel& model, Recording* rec) {
  const HumanStream stream = OpenHuman(file, model, rec);
  h5::MatrixRM data(static_cast<Eigen::Index>(stream.rows), kNumJointColumns);
  h5::ReadValues(stream.data, data.data(), static_cast<std::size_t>(data.size()),
                 file + ", dataset data");
  rec->joints.resize(data.rows(), kNumJointColumns);
  AdviseHugePagesFor(&rec->joints);
  MapJointRows(data, stream.to_model, 0, &rec->joints);
}

void WriteHuman(const std::string& file, const Recording& rec, const HumanModel& model) {
  h5::MemoryFile f(file);
  H5::DataSet ds = f.CreateMatrix(f.file(), "data", rec.joints.data(),
                                  static_cast<hsize_t>(rec.joints.rows()), kNumJointColumns);
  h5::WriteStringsAttr(ds, "description", model.column_names());
  h5::WriteInt64Attr(ds, "startframe", 0);
  h5::WriteStringsAttr(ds, "keys_fixed", model.fixed_key_names());
  h5::WriteDoublesAttr(ds, "values_fixed", model.FixedFromOffsets(rec.offsets));
  for (const auto& [k, v] : rec.attributes) {
    if (k != kRecordingFilesAttribute) h5::WriteStringAttr(ds, k, v);
  }
  h5::WriteStringAttr(
      ds, kRecordingFilesAttribute,
      rec.gaze ? "gaze_data object_data segmentations" : "object_data segmentations");
  f.WriteToDisk();
}

// --- gaze_data -------------------------------------------------------------------------------

// An open gaze_data: its dataset and shape.
struct GazeStream {
  H5::H5File file;
  H5::DataSet gaze;
  hsize_t rows = 0, cols = 0;
};

// Opens gaze_data and sets rec->gaze (calibration; samples of 0 rows) and report.frames_gaze;
// nullopt (and report.gaze_file_missing) without a gaze file.
std::optional<GazeStream> OpenGaze(const std::string& file, Recording* rec) {
  if (!fs::exists(file)) {
    rec->report.gaze_file_missing = true;
    return std::nullopt;
  }
  GazeStream stream;
  stream.file = h5::OpenRead(file);
  try {
    stream.gaze = h5::OpenMatrix(stream.file, file, "gaze", -1, 6, &stream.rows, &stream.cols);
    const std::string where = file + ", dataset gaze";
    auto q = h5::ReadDoublesAttr(stream.gaze, where, "calibration");
    if (q.size() != 4) {
      throw std::runtime_error(where +
                               ", attribute calibration: expected 4 values (x, y, z, w), "
                               "found " +
                               std::to_string(q.size()));
    }
    const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (!std::isfinite(norm) || std::abs(norm - 1.0) > 1e-3) {
      throw std::runtime_error(where +
                               ", attribute calibration: expected a unit quaternion, norm " +
                               std::to_string(norm));
    }
    RecordedGaze gaze;
    gaze.samples.resize(0, static_cast<Eigen::Index>(stream.cols));
    gaze.calibration = QuaternionFromXyzw(q[0], q[1], q[2], q[3]).normalized();
    rec->report.frames_gaze = static_cast<int>(stream.rows);
    rec->gaze = std::move(gaze);
  } catch (const H5::Exception& e) {
    h5::ThrowIfOutOfMemory(file);
    throw std::runtime_error(file + ": HDF5 error reading gaze (" + e.getDetailMsg() + ")");
  }
  return stream;
}

void ReadGaze(const std::string& file, Recording* rec) {
  const std::optional<GazeStream> stream = OpenGaze(file, rec);
  if (!stream) return;
  GazeSamples& samples = rec->gaze->samples;
  samples.resize(static_cast<Eigen::Index>(stream->rows), static_cast<Eigen::Index>(stream->cols));
  h5::ReadValues(stream->gaze, samples.data(), static_cast<std::size_t>(samples.size()),
                 file + ", dataset gaze");
}

void WriteGaze(const std::string& file, const RecordedGaze& gaze) {
  h5::MemoryFile f(file);
  H5::DataSet ds = f.CreateMatrix(f.file(), "gaze", gaze.samples.data(),
                                  static_cast<hsize_t>(gaze.samples.rows()),
                                  static_cast<hsize_t>(gaze.samples.cols()));
  const Eigen::Quaterniond& q = gaze.calibration;
  h5::WriteDoublesAttr(ds, "calibration", {q.x(), q.y(), q.z(), q.w()});
  f.WriteToDisk();
}

// --- object_data -----------------------------------------------------------------------------

// An open object_data: one dataset and its rows per body of Recording::bodies.
struct ObjectStreams {
  H5::H5File file;
  std::vector<H5::DataSet> poses;
  std::vector<hsize_t> rows;
  std::vector<std::string> where;  // "<file>, dataset bodies/<key>"
};

// Reads object_data and scene.xml into rec->bodies and report.frames_objects. With `streams`,
// the poses are not read (0 rows) but their datasets left open there.
void ReadObjects(const std::string& file, const std::string& scene_xml, Recording* rec,
                 ObjectStreams* streams = nullptr) {
  H5::H5File f = h5::OpenRead(file);
  if (streams != nullptr) streams->file = f;
  if (!f.nameExists("bodies")) throw std::runtime_error(file + ", group bodies: group missing");
  const auto scene = ReadSceneXml(scene_xml);
  try {
    H5::Group g = f.openGroup("bodies");
    const hsize_t n = g.getNumObjs();
    if (n == 0) throw std::runtime_error(file + ", group bodies: no bodies");
    for (hsize_t i = 0; i < n; ++i) {
      const std::string key = g.getObjnameByIdx(i);
      const std::string where = file + ", dataset bodies/" + key;
      // The key is "body <id>" (humoro: int(name.split()[1])), read strictly: `body 010`,
      // `body +10`, `body 10 extra` and `thing 10` would all pass for body 10.
      const size_t space = key.find(' ');
      const std::string word = key.substr(0, space);
      const std::optional<int> parsed =
          space != std::string::npos && (word == "body" || word == "obj")
              ? ParseBodyId(key.substr(space + 1))
              : std::nullopt;
      if (!parsed) {
        throw std::runtime_error(file + ", dataset bodies/" + EchoValue(key) +
                                 ": the key must be 'body <id>' (or 'obj <id>') with a whole "
                                 "number from 0 to 2147483647 without sign or leading zeros "
                                 "(e.g. 'body 3')");
      }
      const int id = *parsed;
      if (std::find_if(rec->bodies.begin(), rec->bodies.end(),
                       [&](const RecordedBody& b) { return b.id == id; }) != rec->bodies.end()) {
        throw std::runtime_error(where + ": body id " + std::to_string(id) + " appears twice");
      }
      auto it = std::find_if(scene.begin(), scene.end(),
                             [&](const SceneXmlBody& b) { return b.id == id; });
      if (it == scene.end()) {
        throw std::runtime_error(where + ": body id " + std::to_string(id) + " is not in " +
                                 scene_xml);
      }
      RecordedBody body;
      body.name = it->name;
      body.id = id;
      body.kind = InferBodyKind(it->name);
      if (!it->kind.empty()) {
        for (BodyKind k : {BodyKind::kGoal, BodyKind::kLocation, BodyKind::kObstacle,
                           BodyKind::kTracker, BodyKind::kOther}) {
          if (it->kind == BodyKindName(k)) body.kind = k;
        }
      }
      body.rgba = it->rgba;
      body.mesh = it->mesh;
      hsize_t rows = 0;
      if (streams == nullptr) {
        body.poses = h5::ReadMatrix<BodyTrajectory>(f, file, "bodies/" + key, 7);
        rec->report.nan_body_frames += FillNonFiniteRows(&body.poses, where);
        rows = static_cast<hsize_t>(body.poses.rows());
      } else {
        hsize_t cols = 0;
        streams->poses.push_back(h5::OpenMatrix(f, file, "bodies/" + key, 7, 1, &rows, &cols));
        streams->rows.push_back(rows);
        streams->where.push_back(where);
      }
      rec->report.frames_objects =
          std::max<int>(rec->report.frames_objects, static_cast<int>(rows));
      rec->bodies.push_back(std::move(body));
    }
  } catch (const H5::Exception& e) {
    h5::ThrowIfOutOfMemory(file);
    throw std::runtime_error(file + ": HDF5 error reading bodies (" + e.getDetailMsg() + ")");
  }
}

void WriteObjects(const std::string& file, const Recording& rec) {
  h5::MemoryFile f(file);
  H5::Group g = h5::CreateUntimedGroup(f.file(), "bodies");
  for (const auto& b : rec.bodies) {
    f.CreateMatrix(g, "body " + std::to_string(b.id), b.poses.data(), b.poses.rows(), 7);
  }
  f.WriteToDisk();
}

// --- segmentations ---------------------------------------------------------------------------

// A segment of row `row` with bounds `start`, `end` as stored (int64), range-checked before they
// are narrowed to frame indices (an added 2^32 would otherwise read back as the original).
Segment SegmentOfRow(const std::string& where, long long row, long long start, long long end,
                     std::string label) {
  constexpr long long kMax = std::numeric_limits<int>::max();
  for (const auto& [name, value] :
       {std::pair<const char*, long long>{"start", start}, {"end", end}}) {
    if (value < 0 || value > kMax) {
      throw std::runtime_error(where + ", row " + std::to_string(row) + ", field " + name + ": " +
                               std::to_string(value) + " is not a frame index (0 to " +
                               std::to_string(kMax) + ")");
    }
  }
  return {static_cast<int>(start), static_cast<int>(end), std::move(label)};
}

std::vector<Segment> ReadSegments(const std::string& file) {
  H5::H5File f = h5::OpenRead(file);
  const std::string where = file + ", dataset segments";
  if (!f.nameExists("segments")) throw std::runtime_error(where + ": dataset missing");
  try {
    H5::DataSet ds = f.openDataSet("segments");
    if (ds.getTypeClass() != H5T_COMPOUND) {
      throw std::runtime_error(where + ": expected a compound dtype {start, end, label}");
    }
    H5::CompType file_type = ds.getCompType();
    for (const char* member : {"start", "end", "label"}) {
      if (file_type.getMemberIndex(member) < 0) {
        throw std::runtime_error(where + ": compound dtype lacks the member '" + member + "'");
      }
    }
    H5::DataType label_type = file_type.getMemberDataType(file_type.getMemberIndex("label"));
    if (label_type.getClass() != H5T_STRING) {
      throw std::runtime_error(where + ": member 'label' must be a string");
    }
    const hssize_t n = ds.getSpace().getSimpleExtentNpoints();
    std::vector<Segment> segments;
    if (H5::StrType(H5::DataType(label_type).getId()).isVariableStr()) {
      struct VarRecord {
        long long start, end;
        char* label;
      };
      H5::CompType mem(sizeof(VarRecord));
      mem.insertMember("start", HOFFSET(VarRecord, start), H5::PredType::NATIVE_LLONG);
      mem.insertMember("end", HOFFSET(VarRecord, end), H5::PredType::NATIVE_LLONG);
      H5::StrType vstr(H5::PredType::C_S1, H5T_VARIABLE);
      mem.insertMember("label", HOFFSET(VarRecord, label), vstr);
      std::vector<VarRecord> recs(n);
      ds.read(recs.data(), mem);
      std::exception_ptr bad_row;  // thrown after the labels are released
      try {
        for (size_t i = 0; i < recs.size(); ++i) {
          const VarRecord& r = recs[i];
          segments.push_back(SegmentOfRow(where, static_cast<long long>(i), r.start, r.end,
                                          r.label ? r.label : ""));
        }
      } catch (...) {
        bad_row = std::current_exception();
      }
      H5Dvlen_reclaim(mem.getId(), ds.getSpace().getId(), H5P_DEFAULT, recs.data());
      if (bad_row) std::rethrow_exception(bad_row);
    } else {
      const size_t len = label_type.getSize();
      const size_t stride = 2 * sizeof(long long) + len;
      H5::CompType mem(stride);
      mem.insertMember("start", 0, H5::PredType::NATIVE_LLONG);
      mem.insertMember("end", sizeof(long long), H5::PredType::NATIVE_LLONG);
      mem.insertMember("label", 2 * sizeof(long long), H5::StrType(H5::PredType::C_S1, len));
      std::vector<char> buf(stride * n);
      ds.read(buf.data(), mem);
      for (hssize_t i = 0; i < n; ++i) {
        const char* p = buf.data() + i * stride;
        long long s, e;
        std::memcpy(&s, p, sizeof s);
        std::memcpy(&e, p + sizeof s, sizeof e);
        const char* label = p + 2 * sizeof(long long);
        segments.push_back(SegmentOfRow(where, i, s, e, std::string(label, strnlen(label, len))));
      }
    }
    return segments;
  } catch (const H5::Exception& e) {
    h5::ThrowIfOutOfMemory(where);
    throw std::runtime_error(where + ": HDF5 error (" + e.getDetailMsg() + ")");
  }
}

void WriteSegments(const std::string& file, const std::vector<Segment>& segments) {
  h5::MemoryFile f(file, h5::MemoryFile::kSmallMetadataBlock);
  H5::CompType type(sizeof(SegmentRecord));
  type.insertMember("start", HOFFSET(SegmentRecord, start), H5::PredType::STD_I64LE);
  type.insertMember("end", HOFFSET(SegmentRecord, end), H5::PredType::STD_I64LE);
  H5::StrType label(H5::PredType::C_S1, kLabelBytes);
  label.setStrpad(H5T_STR_NULLPAD);
  type.insertMember("label", HOFFSET(SegmentRecord, label), label);
  H5::CompType mem(sizeof(SegmentRecord));
  mem.insertMember("start", HOFFSET(SegmentRecord, start), H5::PredType::NATIVE_LLONG);
  mem.insertMember("end", HOFFSET(SegmentRecord, end), H5::PredType::NATIVE_LLONG);
  mem.insertMember("label", HOFFSET(SegmentRecord, label), label);
  std::vector<SegmentRecord> recs(segments.size());
  std::vector<std::string> labels;
  for (size_t i = 0; i < segments.size(); ++i) {
    const Segment& s = segments[i];
    if (s.label.size() > kLabelBytes) {
      throw std::invalid_argument("segment label '" + s.label + "' is longer than " +
                                  std::to_string(kLabelBytes) + " bytes");
    }
    recs[i].start = s.start;
    recs[i].end = s.end;
    std::memset(recs[i].label, 0, kLabelBytes);
    std::memcpy(recs[i].label, s.label.data(), s.label.size());
    if (std::find(labels.begin(), labels.end(), s.label) == labels.end()) labels.push_back(s.label);
  }
  // Chunked and extensible, as humoro creates it.
  hsize_t dims[1] = {segments.size()};
  hsize_t maxdims[1] = {H5S_UNLIMITED};
  H5::DataSpace space(1, dims, maxdims);
  H5::DSetCreatPropList props = h5::UntimedDataset();
  hsize_t chunk[1] = {std::max<hsize_t>(1, std::min<hsize_t>(segments.size(), 1024))};
  props.setChunk(1, chunk);
  H5::DataSet ds = f.file().createDataSet("segments", type, space, props);
  if (!recs.empty()) ds.write(recs.data(), mem);
  h5::WriteVarStringsAttr(ds, "labels", labels);
  f.WriteToDisk();
}

// Makes the segmentation consistent: sorted, consecutive nulls merged, ends that overlap the next
// start pulled back, ends one or two past the last frame clamped. Throws on what cannot be fixed.
void NormalizeSegments(const std::string& file, int num_frames, std::vector<Segment>* segments,
                       ReadReport* report) {
  const std::string where = file + ", dataset segments";
  for (size_t i = 0; i < segments->size(); ++i) {
    const Segment& s = (*segments)[i];
    if (s.start < 0 || s.end < s.start) {
      throw std::runtime_error(where + ", row " + std::to_string(i) + ": segment [" +
                               std::to_string(s.start) + ", " + std::to_string(s.end) + "] '" +
                               s.label + "' is not a valid range (need 0 <= start <= end)");
    }
    if (s.label.empty()) {
      throw std::runtime_error(where + ", row " + std::to_string(i) + ": empty label");
    }
  }
  std::stable_sort(segments->begin(), segments->end(),
                   [](const Segment& a, const Segment& b) { return a.start < b.start; });
  std::vector<Segment> out;
  for (const Segment& s : *segments) {
    if (!out.empty() && out.back().is_null() && s.is_null()) {
      out.back().end = std::max(out.back().end, s.end);
      ++report->null_segments_merged;
      continue;
    }
    out.push_back(s);
  }
  // Streams differ by a row in the real files: ends at most 2 frames past the next segment's start
  // (or the last frame) are pulled back; a longer overlap is a wrong segmentation, not an
  // off-by-one.
  constexpr int kEndSlack = 2;
  for (size_t i = 0; i + 1 < out.size(); ++i) {
    if (out[i].end >= out[i + 1].start) {
      const long long overlap = static_cast<long long>(out[i].end) - out[i + 1].start + 1;
      if (overlap > kEndSlack) {
        throw std::runtime_error(
            where + ": segment [" + std::to_string(out[i].start) + ", " +
            std::to_string(out[i].end) + "] '" + out[i].label + "' overlaps the next one [" +
            std::to_string(out[i + 1].start) + ", " + std::to_string(out[i + 1].end) + "] '" +
            out[i + 1].label + "' by " + std::to_string(overlap) + " frames (at most " +
            std::to_string(kEndSlack) + " are pulled back); hint: fix the segment bounds");
      }
      out[i].end = out[i + 1].start - 1;
      ++report->segment_ends_adjusted;
      if (out[i].end < out[i].start) {
        throw std::runtime_error(where + ": segment '" + out[i].label + "' starting at " +
                                 std::to_string(out[i].start) + " overlaps the next one entirely");
      }
    }
  }
  for (Segment& s : out) {
    if (s.end >= num_frames) {
      if (s.start >= num_frames || s.end > num_frames - 1 + kEndSlack) {
        throw std::runtime_error(
            where + ": segment [" + std::to_string(s.start) + ", " + std::to_string(s.end) + "] '" +
            s.label + "' lies beyond the recording's " + std::to_string(num_frames) + " frames");
      }
      s.end = num_frames - 1;
      ++report->segment_ends_clamped;
    }
  }
  *segments = std::move(out);
}

// A pick's label names the goal picked; any other label (a typo, a location such as `table`)
// would silently drop the pick from training and evaluation, so it is refused.
void CheckSegmentLabels(const std::string& file, const Recording& rec) {
  std::vector<std::string> goals;
  for (const RecordedBody& b : rec.bodies) {
    if (b.kind == BodyKind::kGoal) goals.push_back(b.name);
  }
  for (const Segment& s : rec.segments) {
    if (s.is_null() || std::find(goals.begin(), goals.end(), s.label) != goals.end()) continue;
    std::string listed;
    for (size_t g = 0; g < goals.size() && g < 5; ++g) listed += (g ? ", " : "") + goals[g];
    if (goals.size() > 5) listed += ", ... (" + std::to_string(goals.size()) + " goals)";
    if (goals.empty()) listed = "none";
    const RecordedBody* body = rec.FindBody(s.label);
    throw std::runtime_error(
        file + ", dataset segments: segment [" + std::to_string(s.start) + ", " +
        std::to_string(s.end) + "] label '" + EchoValue(s.label) + "' is " +
        (body ? "a body that is not a goal" : "no body of scene.xml") +
        ", so its pick would be dropped; the goals are " + listed +
        "; hint: label picks with a goal's name, and frames without a pick with 'null'");
  }
}

// A gaze file the writer wrote and someone deleted is not "a participant without gaze".
void CheckGazeFileKept(const Recording& rec, const std::string& human_file,
                       const std::string& gaze_file) {
  const auto listed = rec.attributes.find(kRecordingFilesAttribute);
  if (listed != rec.attributes.end() && listed->second.find("gaze_data") != std::string::npos &&
      !fs::exists(gaze_file)) {
    throw std::runtime_error(gaze_file + ": file not found, but " + human_file + " (attribute " +
                             kRecordingFilesAttribute +
                             ") says the recording was written with it; hint: the recording is "
                             "incomplete: rerun the command that wrote it");
  }
}

// Whether a gaze sample (a row of `cols` values) counts in ReadReport::invalid_gaze_frames.
bool GazeSampleInvalid(const double* row, Eigen::Index cols, double min_confidence) {
  const double conf = row[cols - 1];
  return !GazeVectorUsable(Eigen::Vector3d(row[2], row[3], row[4])) || !std::isfinite(conf) ||
         conf < min_confidence;
}

}  // namespace

void ReadOptions::Validate() const {
  if (!(min_gaze_confidence >= 0.0 && min_gaze_confidence <= 1.0)) {
    throw std::invalid_argument(
        "ReadOptions::min_gaze_confidence = " + std::to_string(min_gaze_confidence) +
        ". Violated constraint: 0 <= min_gaze_confidence <= 1");
  }
}

Recording ReadRecording(const std::string& prefix, const ReadOptions& options,
                        const HumanModel& model) {
  options.Validate();
  Recording rec;
  rec.name = fs::path(prefix).filename().string();
  std::tie(rec.participant, rec.session) = ParseRecordingName(rec.name);

  const std::string human_file = FileOf(prefix, "human_data");
  const std::string gaze_file = FileOf(prefix, "gaze_data");
  const std::string object_file = FileOf(prefix, "object_data");
  const std::string segment_file = FileOf(prefix, "segmentations");
  ReadHuman(human_file, model, &rec);
  CheckGazeFileKept(rec, human_file, gaze_file);
  ReadGaze(gaze_file, &rec);
  ReadObjects(object_file, SceneXmlPath(prefix), &rec);
  rec.segments = ReadSegments(segment_file);

  // All streams share the mocap frame index; they may differ in length by a row or so.
  int n = rec.report.frames_human;
  for (const auto& b : rec.bodies) n = std::min<int>(n, b.poses.rows());
  if (rec.gaze) n = std::min<int>(n, rec.gaze->samples.rows());
  rec.report.truncated_frames =
      std::max({rec.report.frames_human, rec.report.frames_objects, rec.report.frames_gaze}) - n;
  rec.joints.conservativeResize(n, Eigen::NoChange);
  for (auto& b : rec.bodies) b.poses.conservativeResize(n, Eigen::NoChange);
  if (rec.gaze) rec.gaze->samples.conservativeResize(n, Eigen::NoChange);
  rec.report.nan_joint_frames = FillNonFiniteRows(&rec.joints, human_file + ", dataset data");

  if (rec.gaze) {
    const auto& g = rec.gaze->samples;
    for (int i = 0; i < n; ++i) {
      if (GazeSampleInvalid(&g(i, 0), g.cols(), options.min_gaze_confidence)) {
        ++rec.report.invalid_gaze_frames;
      }
    }
  }
  NormalizeSegments(segment_file, n, &rec.segments, &rec.report);
  CheckSegmentLabels(segment_file, rec);
  return rec;
}

// --- RecordingReader ---------------------------------------------------------------------------

namespace {

// Rows read at a time while scanning a stream at open.
constexpr hsize_t kScanRows = 8192;

// The rows of a stream that hold NaN or infinite values, as runs, and the row FillNonFiniteRows
// fills each run from: the row just before it, or the first finite row for a leading run.
struct NonFiniteRows {
  struct Run {
    int begin, end;  // [begin, end)
  };
  std::vector<Run> runs;  // ascending
  int first_valid = -1;
  int count = 0;

  int FillRow(const Run& run) const {
    return run.begin < first_valid ? first_valid : run.begin - 1;
  }
  void Add(int row, bool finite) {
    if (finite) {
      if (first_valid < 0) first_valid = row;
      return;
    }
    ++count;
    if (!runs.empty() && runs.back().end == row) {
      ++runs.back().end;
    } else {
      runs.push_back({row, row + 1});
    }
  }
};

// Calls `row_fn(index, row)` for rows [0, rows) of `ds` (`cols` values each), read kScanRows at
// a time into `buffer`.
template <typename RowFn>
void ScanRows(const H5::DataSet& ds, hsize_t rows, hsize_t cols, const std::string& where,
              h5::MatrixRM* buffer, RowFn row_fn) {
  for (hsize_t first = 0; first < rows; first += kScanRows) {
    const hsize_t count = std::min(kScanRows, rows - first);
    buffer->resize(static_cast<Eigen::Index>(count), static_cast<Eigen::Index>(cols));
    h5::ReadRows(ds, first, count, cols, buffer->data(), where);
    for (hsize_t r = 0; r < count; ++r) {
      row_fn(static_cast<int>(first + r), buffer->row(static_cast<Eigen::Index>(r)));
    }
  }
}

NonFiniteRows ScanNonFinite(const H5::DataSet& ds, hsize_t rows, hsize_t cols,
                            const std::string& where, h5::MatrixRM* buffer) {
  NonFiniteRows out;
  ScanRows(ds, rows, cols, where, buffer,
           [&](int row, const auto& values) { out.Add(row, values.allFinite()); });
  if (out.first_valid < 0) ThrowNoFiniteRow(where);
  return out;
}

}  // namespace

struct RecordingReader::Impl {
  Recording header;
  std::string human_file, gaze_file;
  HumanStream human;
  std::optional<GazeStream> gaze;
  ObjectStreams objects;
  NonFiniteRows joint_fill;
  std::vector<NonFiniteRows> body_fill;
  mutable h5::MatrixRM buffer;  // raw joint rows (file column order)

  // Fills the rows of `window` (frames from `start` on, `rows` of them) that lie in a run of
  // `fill` from the run's fill row; `read_row(r, out)` reads row r when it lies outside the
  // window.
  template <typename Matrix, typename ReadRow>
  static void Fill(const NonFiniteRows& fill, int start, Matrix* window, ReadRow read_row) {
    const int end = start + static_cast<int>(window->rows());
    auto run =
        std::lower_bound(fill.runs.begin(), fill.runs.end(), start,
                         [](const NonFiniteRows::Run& r, int frame) { return r.end <= frame; });
    for (; run != fill.runs.end() && run->begin < end; ++run) {
      const int from = fill.FillRow(*run);
      Eigen::Matrix<double, 1, Matrix::ColsAtCompileTime> value;
      if (from >= start && from < end) {
        value = window->row(from - start);
      } else {
        read_row(from, &value);
      }
      for (int r = std::max(run->begin, start); r < std::min(run->end, end); ++r) {
        window->row(r - start) = value;
      }
    }
  }
};

RecordingReader::RecordingReader(const std::string& prefix, const ReadOptions& options,
                                 const HumanModel& model)
    : impl_(std::make_unique<Impl>()) {
  options.Validate();
  Impl& m = *impl_;
  Recording& rec = m.header;
  rec.name = fs::path(prefix).filename().string();
  std::tie(rec.participant, rec.session) = ParseRecordingName(rec.name);
  m.human_file = FileOf(prefix, "human_data");
  m.gaze_file = FileOf(prefix, "gaze_data");
  const std::string object_file = FileOf(prefix, "object_data");
  const std::string segment_file = FileOf(prefix, "segmentations");
  // ReadRecording's steps in its order, the frames scanned instead of kept.
  m.human = OpenHuman(m.human_file, model, &rec);
  CheckGazeFileKept(rec, m.human_file, m.gaze_file);
  m.gaze = OpenGaze(m.gaze_file, &rec);
  ReadObjects(object_file, SceneXmlPath(prefix), &rec, &m.objects);
  for (size_t b = 0; b < rec.bodies.size(); ++b) {
    // The body's own rows, all of them: ReadRecording fills them before cutting the streams.
    m.body_fill.push_back(
        ScanNonFinite(m.objects.poses[b], m.objects.rows[b], 7, m.objects.where[b], &m.buffer));
    rec.report.nan_body_frames += m.body_fill.back().count;
  }
  rec.segments = ReadSegments(segment_file);

  int n = rec.report.frames_human;
  for (hsize_t rows : m.objects.rows) n = std::min<int>(n, static_cast<int>(rows));
  if (m.gaze) n = std::min<int>(n, static_cast<int>(m.gaze->rows));
  rec.report.truncated_frames =
      std::max({rec.report.frames_human, rec.report.frames_objects, rec.report.frames_gaze}) - n;
  m.joint_fill = ScanNonFinite(m.human.data, static_cast<hsize_t>(n), kNumJointColumns,
                               m.human_file + ", dataset data", &m.buffer);
  rec.report.nan_joint_frames = m.joint_fill.count;
  if (m.gaze) {
    ScanRows(m.gaze->gaze, static_cast<hsize_t>(n), m.gaze->cols, m.gaze_file + ", dataset gaze",
             &m.buffer, [&](int, const auto& row) {
               if (GazeSampleInvalid(row.data(), row.cols(), options.min_gaze_confidence)) {
                 ++rec.report.invalid_gaze_frames;
               }
             });
  }
  rec.joints.resize(0, kNumJointColumns);
  num_frames_ = n;
  NormalizeSegments(segment_file, n, &rec.segments, &rec.report);
  CheckSegmentLabels(segment_file, rec);
  m.buffer.resize(0, 0);
}

RecordingReader::~RecordingReader() = default;
RecordingReader::RecordingReader(RecordingReader&&) noexcept = default;

const Recording& RecordingReader::header() const { return impl_->header; }

void RecordingReader::ReadFrames(int start, int count, Recording* window) const {
  const Impl& m = *impl_;
  if (start < 0 || count < 0 || count > num_frames_ - start) {
    throw std::out_of_range("RecordingReader::ReadFrames: frames [" + std::to_string(start) + ", " +
                            std::to_string(static_cast<long long>(start) + count) +
                            ") outside [0, " + std::to_string(num_frames_) + ") of " +
                            m.header.name);
  }
  if (window->bodies.size() != m.header.bodies.size() ||
      window->gaze.has_value() != m.header.gaze.has_value()) {
    throw std::invalid_argument("RecordingReader::ReadFrames: the window of " + m.header.name +
                                " lacks header()'s bodies or gaze");
  }
  const hsize_t first = static_cast<hsize_t>(start), rows = static_cast<hsize_t>(count);
  const std::string human_where = m.human_file + ", dataset data";
  m.buffer.resize(count, kNumJointColumns);
  h5::ReadRows(m.human.data, first, rows, kNumJointColumns, m.buffer.data(), human_where);
  window->joints.resize(count, kNumJointColumns);
  MapJointRows(m.buffer, m.human.to_model, 0, &window->joints);
  Impl::Fill(m.joint_fill, start, &window->joints, [&](int r, auto* value) {
    h5::MatrixRM raw(1, kNumJointColumns);
    h5::ReadRows(m.human.data, static_cast<hsize_t>(r), 1, kNumJointColumns, raw.data(),
                 human_where);
    for (int c = 0; c < kNumJointColumns; ++c) (*value)(m.human.to_model[c]) = raw(0, c);
  });
  for (size_t b = 0; b < m.header.bodies.size(); ++b) {
    BodyTrajectory& poses = window->bodies[b].poses;
    poses.resize(count, 7);
    h5::ReadRows(m.objects.poses[b], first, rows, 7, poses.data(), m.objects.where[b]);
    Impl::Fill(m.body_fill[b], start, &poses, [&](int r, auto* value) {
      h5::ReadRows(m.objects.poses[b], static_cast<hsize_t>(r), 1, 7, value->data(),
                   m.objects.where[b]);
    });
  }
  if (m.gaze) {
    GazeSamples& samples = window->gaze->samples;
    samples.resize(count, static_cast<Eigen::Index>(m.gaze->cols));
    h5::ReadRows(m.gaze->gaze, first, rows, m.gaze->cols, samples.data(),
                 m.gaze_file + ", dataset gaze");
  }
}

void WriteRecording(const std::string& prefix, const Recording& rec, const HumanModel& model) {
  const int n = rec.num_frames();
  if (n == 0) throw std::invalid_argument("WriteRecording " + prefix + ": recording has no frames");
  if (rec.gaze && rec.gaze->samples.cols() < 6) {
    throw std::invalid_argument("WriteRecording " + prefix +
                                ": gaze samples need at least 6 columns");
  }
  const fs::path dir = fs::path(prefix).parent_path();
  if (!dir.empty() && !fs::is_directory(dir)) {
    throw std::runtime_error(dir.string() + ": output folder does not exist");
  }
  auto atomically = [](const std::string& path, auto&& write) {
    WriteFileAtomically(path, [&](const std::string& tmp) {
      try {
        write(tmp);
      } catch (const H5::Exception& e) {
        h5::ThrowIfOutOfMemory(path);
        throw std::runtime_error(path + ": HDF5 write failed (" + e.getDetailMsg() +
                                 "; disk full or folder not writable?)");
      }
    });
  };
  // human_data goes last: a recording counts as present once its human_data exists.
  if (rec.gaze) {
    atomically(FileOf(prefix, "gaze_data"), [&](const std::string& f) { WriteGaze(f, *rec.gaze); });
  }
  atomically(FileOf(prefix, "object_data"), [&](const std::string& f) { WriteObjects(f, rec); });
  atomically(FileOf(prefix, "segmentations"),
             [&](const std::string& f) { WriteSegments(f, rec.segments); });
  WriteSceneXml(SceneXmlPath(prefix), rec.bodies);
  atomically(FileOf(prefix, "human_data"),
             [&](const std::string& f) { WriteHuman(f, rec, model); });
}

std::vector<std::string> MissingRecordingFiles(const std::string& prefix) {
  const std::string human = FileOf(prefix, "human_data");
  if (!fs::exists(human)) return {human};
  std::vector<std::string> missing;
  const auto attributes = ReadRecordingAttributes(prefix);
  const auto listed = attributes.find(kRecordingFilesAttribute);
  if (listed != attributes.end()) {
    std::istringstream streams(listed->second);
    for (std::string stream; streams >> stream;) {
      const std::string file = FileOf(prefix, stream.c_str());
      if (!fs::exists(file)) missing.push_back(file);
    }
  }
  if (!fs::exists(SceneXmlPath(prefix))) missing.push_back(SceneXmlPath(prefix));
  return missing;
}

std::map<std::string, std::string> ReadRecordingAttributes(const std::string& prefix) {
  const std::string file = FileOf(prefix, "human_data");
  H5::H5File f = h5::OpenRead(file);
  std::map<std::string, std::string> out;
  try {
    if (!f.nameExists("data")) throw std::runtime_error(file + ", dataset data: dataset missing");
    out = ScalarStringAttributes(f.openDataSet("data"), file + ", dataset data");
  } catch (const H5::Exception& e) {
    h5::ThrowIfOutOfMemory(file);
    throw std::runtime_error(file + ", dataset data: HDF5 error reading its attributes (" +
                             e.getDetailMsg() + ")");
  }
  return out;
}

std::vector<std::string> FindRecordings(const std::string& dir) {
  if (!fs::is_directory(dir)) {
    throw std::runtime_error(dir + ": not a folder; expected a folder of MoGaze recordings");
  }
  static const std::regex kHuman(R"((p\d+_\d+)_human_data\.hdf5)");
  std::vector<std::string> prefixes;
  for (const auto& entry : fs::directory_iterator(dir)) {
    std::smatch m;
    const std::string file = entry.path().filename().string();
    if (std::regex_match(file, m, kHuman))
      prefixes.push_back((fs::path(dir) / m[1].str()).string());
  }
  std::sort(prefixes.begin(), prefixes.end());
  return prefixes;
}

}  // namespace intentsim::sim
