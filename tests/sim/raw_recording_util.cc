#include "sim/raw_recording_util.h"

#include <cmath>
#include <cstring>
#include <fstream>

namespace intentsim::sim {

namespace fs = std::filesystem;

fs::path FreshDir(const std::string& name) {
  fs::path dir = fs::path(INTENTSIM_TEST_TMPDIR) / "recording_test" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void VarStringsAttr(H5::H5Object& obj, const char* name, const std::vector<std::string>& v) {
  std::vector<const char*> p;
  for (const auto& s : v) p.push_back(s.c_str());
  H5::StrType t(H5::PredType::C_S1, H5T_VARIABLE);
  hsize_t d[1] = {v.size()};
  obj.createAttribute(name, t, H5::DataSpace(1, d)).write(t, p.data());
}

void FixedStringsAttr(H5::H5Object& obj, const char* name, const std::vector<std::string>& v) {
  const size_t len = 32;
  std::vector<char> buf(len * v.size(), 0);
  for (size_t i = 0; i < v.size(); ++i) std::memcpy(&buf[i * len], v[i].data(), v[i].size());
  H5::StrType t(H5::PredType::C_S1, len);
  hsize_t d[1] = {v.size()};
  obj.createAttribute(name, t, H5::DataSpace(1, d)).write(t, buf.data());
}

H5::DataSet Matrix(H5::H5Location& where, const std::string& name, const std::vector<double>& v,
                   hsize_t rows, hsize_t cols, const H5::PredType& type) {
  hsize_t d[2] = {rows, cols};
  H5::DataSet ds = where.createDataSet(name, type, H5::DataSpace(2, d));
  ds.write(v.data(), H5::PredType::NATIVE_DOUBLE);
  return ds;
}

void RawRecording::Write(const fs::path& dir, const std::string& name) const {
  const std::string prefix = (dir / name).string();
  {
    H5::H5File f(prefix + "_human_data.hdf5", H5F_ACC_TRUNC);
    std::vector<double> data(human_rows * 66, 0.0);
    for (int i = 0; i < human_rows; ++i) {
      data[i * 66 + 0] = base().x() + 0.001 * i;  // drifts slowly along +X
      data[i * 66 + 1] = base().y();
      data[i * 66 + 2] = base().z();
      data[i * 66 + 5] = yaw;
    }
    if (nan_joint_row >= 0) data[nan_joint_row * 66 + 20] = std::nan("");
    std::vector<std::string> names = columns;
    if (!column_order.empty()) {
      const std::vector<double> model_order = data;
      for (int i = 0; i < human_rows; ++i) {
        for (int c = 0; c < 66; ++c) data[i * 66 + c] = model_order[i * 66 + column_order[c]];
      }
      for (int c = 0; c < 66; ++c) names[c] = columns[column_order[c]];
    }
    H5::DataSet ds = Matrix(f, "data", data, human_rows, 66);
    if (fixed_length_description) {
      FixedStringsAttr(ds, "description", names);
    } else {
      VarStringsAttr(ds, "description", names);
    }
    long long start = 0;
    ds.createAttribute("startframe", H5::PredType::STD_I64LE, H5::DataSpace(H5S_SCALAR))
        .write(H5::PredType::NATIVE_LLONG, &start);
    const HumanModel& m = HumanModel::MoGaze();
    FixedStringsAttr(ds, "keys_fixed", m.fixed_key_names());
    std::vector<double> fixed = m.FixedFromOffsets(m.default_offsets());
    hsize_t d[1] = {fixed.size()};
    ds.createAttribute("values_fixed", H5::PredType::IEEE_F64LE, H5::DataSpace(1, d))
        .write(H5::PredType::NATIVE_DOUBLE, fixed.data());
  }
  if (write_gaze) {
    H5::H5File f(prefix + "_gaze_data.hdf5", H5F_ACC_TRUNC);
    // Tracker frame: camera style, +z forward. Calibration = identity here, so the goggles'
    // own +z must point where the person looks; the goggles body is rotated accordingly.
    std::vector<double> g(gaze_rows * 6, 0.0);
    for (int i = 0; i < gaze_rows; ++i) {
      g[i * 6 + 0] = i;
      g[i * 6 + 4] = 1000.0;
      g[i * 6 + 5] = i == low_confidence_row ? 0.2 : 0.95;
    }
    H5::DataSet ds = Matrix(f, "gaze", g, gaze_rows, 6);
    std::vector<double> calib = {0, 0, 0, 1};
    hsize_t d[1] = {4};
    ds.createAttribute("calibration", H5::PredType::IEEE_F64LE, H5::DataSpace(1, d))
        .write(H5::PredType::NATIVE_DOUBLE, calib.data());
  }
  {
    H5::H5File f(prefix + "_object_data.hdf5", H5F_ACC_TRUNC);
    H5::Group g = f.createGroup("bodies");
    auto body = [&](const std::string& key, Eigen::Vector3d p, Eigen::Quaterniond q) {
      std::vector<double> v;
      for (int i = 0; i < object_rows; ++i) {
        v.insert(v.end(), {p.x(), p.y(), p.z(), q.x(), q.y(), q.z(), q.w()});
      }
      Matrix(g, key, v, object_rows, 7);
    };
    // Goggles rotated so their +z axis is world +X (rotation of +90° about world Y).
    const Eigen::Quaterniond q_goggles(Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitY()));
    body("obj 1", {0.6, 2.2, 0.69}, Eigen::Quaterniond::Identity());   // table
    body("obj 10", {2.0, 0.5, 1.6}, Eigen::Quaterniond::Identity());   // cup_red
    body("obj 11", {-1.1, 0.0, 0.8}, Eigen::Quaterniond::Identity());  // laiva_shelf
    body("obj 15", {0.25, 0.5, 1.6}, q_goggles);                       // goggles
  }
  {
    H5::H5File f(prefix + "_segmentations.hdf5", H5F_ACC_TRUNC);
    struct Rec {
      long long start, end;
      char label[32];
    };
    H5::CompType t(sizeof(Rec));
    t.insertMember("start", HOFFSET(Rec, start), H5::PredType::NATIVE_LLONG);
    t.insertMember("end", HOFFSET(Rec, end), H5::PredType::NATIVE_LLONG);
    t.insertMember("label", HOFFSET(Rec, label), H5::StrType(H5::PredType::C_S1, 32));
    std::vector<Rec> recs;
    for (const auto& s : segments) {
      Rec r{s.start, s.end, {}};
      std::memcpy(r.label, s.label.data(), s.label.size());
      recs.push_back(r);
    }
    hsize_t d[1] = {recs.size()}, maxd[1] = {H5S_UNLIMITED}, chunk[1] = {8};
    H5::DSetCreatPropList props;
    props.setChunk(1, chunk);
    H5::DataSet ds = f.createDataSet("segments", t, H5::DataSpace(1, d, maxd), props);
    ds.write(recs.data(), t);
    VarStringsAttr(ds, "labels", {"null", "cup_red"});
  }
  std::ofstream(dir / "scene.xml")
      << "<scene>\n"
         "  <body id=\"1\" name=\"table\"><meshfile src=\"mogaze/meshfiles/table.obj\"/>"
         "<color>1 0.5 0.4 0.3</color></body>\n"
         "  <body id=\"10\" name=\"cup_red\"><meshfile src=\"mogaze/meshfiles/cup.obj\"/>"
         "<color>1 0.9 0 0</color></body>\n"
         "  <body id=\"11\" name=\"laiva_shelf\"/>\n"
         "  <body id=\"15\" name=\"goggles\"/>\n"
         "</scene>\n";
}

}  // namespace intentsim::sim
