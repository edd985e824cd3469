// read_recording(), Recording (numpy views of the C++ reader's data), Frame and the frame stream.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <utility>

#include "bindings.h"
#include "intentsim/predictor/evaluation.h"
#include "intentsim/sim/playback.h"
#include "intentsim/sim/recording_io.h"

namespace intentsim::python {
namespace {

constexpr py::ssize_t kD = sizeof(double);

// Frames of a recording, optionally through a Bullet world of a scene (gaze hits, visibility).
class FrameStream {
 public:
  FrameStream(std::shared_ptr<RecordingHandle> handle, int start, std::optional<int> stop, int step,
              bool world, const std::optional<std::string>& scene_file)
      : handle_(std::move(handle)), next_(start), step_(step) {
    const int n = handle_->source->num_frames();
    stop_ = stop.value_or(n);
    if (step < 1) throw std::invalid_argument("frames: step " + std::to_string(step) + " < 1");
    if (start < 0 || start > n || stop_ < start || stop_ > n) {
      throw std::out_of_range("frames: [" + std::to_string(start) + ", " + std::to_string(stop_) +
                              ") is not inside [0, " + std::to_string(n) + ") of " +
                              handle_->source->name());
    }
    if (world || scene_file) {
      scene_ = SceneFrom(scene_file);
      playback_ = std::make_unique<sim::WorldPlayback>(handle_->source, *scene_);
    }
    frame_ = predictor::MakeFrame(handle_->source->goals());
  }

  predictor::Frame Next() {
    if (next_ >= stop_) throw py::stop_iteration();
    source().ReadFrame(next_, &frame_);
    next_ += step_;
    return frame_;
  }
  int size() const { return next_ >= stop_ ? 0 : (stop_ - next_ + step_ - 1) / step_; }

 private:
  const predictor::FrameSource& source() const {
    if (playback_) return *playback_;
    return *handle_->source;
  }

  std::shared_ptr<RecordingHandle> handle_;
  std::shared_ptr<const sim::SceneModel> scene_;
  std::unique_ptr<sim::WorldPlayback> playback_;
  predictor::Frame frame_;
  int next_ = 0, stop_ = 0, step_ = 1;
};

py::array JointPoses(const predictor::Frame& f) {
  py::array_t<double> out({predictor::kNumTrackedJoints, 4, 4});
  auto a = out.mutable_unchecked<3>();
  for (int j = 0; j < predictor::kNumTrackedJoints; ++j) {
    const Eigen::Matrix4d X = f.X_WJ[j].matrix();
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) a(j, r, c) = X(r, c);
    }
  }
  return out;
}

py::dict ReportDict(const sim::ReadReport& r) {
  py::dict d;
  d["frames_human"] = r.frames_human;
  d["frames_objects"] = r.frames_objects;
  d["frames_gaze"] = r.frames_gaze;
  d["truncated_frames"] = r.truncated_frames;
  d["segment_ends_adjusted"] = r.segment_ends_adjusted;
  d["null_segments_merged"] = r.null_segments_merged;
  d["segment_ends_clamped"] = r.segment_ends_clamped;
  d["nan_joint_frames"] = r.nan_joint_frames;
  d["nan_body_frames"] = r.nan_body_frames;
  d["invalid_gaze_frames"] = r.invalid_gaze_frames;
  d["gaze_file_missing"] = r.gaze_file_missing;
  return d;
}

const sim::Recording& Rec(const py::object& self) {
  return *self.cast<const RecordingHandle&>().recording;
}

// Body name -> value(body), in the file's key order.
template <typename Value>
py::dict BodyDict(const py::object& self, Value value) {
  py::dict d;
  for (const sim::RecordedBody& b : Rec(self).bodies) d[py::str(b.name)] = value(b);
  return d;
}

constexpr const char* kReadRecordingDoc =
    R"doc(read_recording(prefix, min_gaze_confidence=0.6, humoro_gaze_direction=False) -> Recording

Reads the MoGaze recording at `prefix` ("<dir>/p1_1": the files <dir>/p1_1_human_data.hdf5,
_gaze_data.hdf5 (optional), _object_data.hdf5, _segmentations.hdf5 and <dir>/scene.xml), real
MoGaze data or `intentsim generate` output, with the C++ reader: the real files' quirks are
handled and counted in `Recording.report` (docs/mogaze-format.md).

Gaze samples with a confidence below `min_gaze_confidence` are invalid in the frames;
`humoro_gaze_direction` selects humoro's form of the world gaze direction.

The arrays of the returned Recording are read-only numpy views of the C++ data (no copies):
`joints` (N x 66), `offsets` (3 x 21), `gaze` (N x C), `gaze_confidence` (N), `bodies[name]`
(N x 7: x, y, z, qx, qy, qz, qw). Copy one with numpy.array(...) to change it.

Raises RuntimeError naming the file, the dataset and expected vs found (the message of
`intentsim inspect`) on a missing file or a malformed one, ValueError on a bad option.)doc";

}  // namespace

std::shared_ptr<RecordingHandle> MakeHandle(sim::Recording recording,
                                            const sim::RecordingSource::Options& options) {
  auto handle = std::make_shared<RecordingHandle>();
  handle->recording = std::make_shared<const sim::Recording>(std::move(recording));
  handle->source = std::make_shared<const sim::RecordingSource>(handle->recording, options);
  return handle;
}

std::shared_ptr<RecordingHandle> HandleFrom(const py::object& recording_or_prefix) {
  if (py::isinstance<RecordingHandle>(recording_or_prefix)) {
    return recording_or_prefix.cast<std::shared_ptr<RecordingHandle>>();
  }
  const std::string prefix = PathFrom(recording_or_prefix);
  py::gil_scoped_release release;
  return MakeHandle(sim::ReadRecording(prefix));
}

std::string PathFrom(const py::object& path) {
  return py::module_::import("os").attr("fspath")(path).cast<std::string>();
}

py::array ReadOnlyView(const double* data, std::vector<py::ssize_t> shape,
                       std::vector<py::ssize_t> strides, const py::object& owner) {
  py::array view(py::dtype::of<double>(), std::move(shape), std::move(strides), data, owner);
  view.attr("flags").attr("writeable") = false;
  return view;
}

py::dict PickDict(const predictor::PickSegment& pick, const predictor::GoalSet& goals) {
  py::dict d;
  d["start"] = pick.start;
  d["grasp"] = pick.grasp;
  d["goal"] = pick.goal;
  d["goal_name"] = goals.names.at(pick.goal);
  d["location"] = pick.location;
  d["location_name"] = goals.locations.empty() ? std::string() : goals.locations.at(pick.location);
  return d;
}

void BindRecording(py::module_& m) {
  py::class_<predictor::GazeHit>(m, "GazeHit", "What the gaze ray hits first in the scene.")
      .def_readonly("body", &predictor::GazeHit::body, "scene body name, e.g. 'cup_red'")
      .def_readonly("point", &predictor::GazeHit::point_W, "hit point, world, metres (3,)")
      .def_readonly("distance", &predictor::GazeHit::distance, "metres from the eye")
      .def("__repr__", [](const predictor::GazeHit& h) {
        return "GazeHit(body='" + h.body + "', distance=" + std::to_string(h.distance) + ")";
      });

  py::class_<predictor::Frame>(
      m, "Frame",
      "One 120 Hz sample as the C++ predictor consumes it (predictor::Frame): world frame W of\n"
      "the motion capture, z up, metres. Joints in TRACKED_JOINTS order (head, torso, pelvis,\n"
      "lhand, rhand, lshoulder, rshoulder; the hands are the wrists), goals in Recording.goals "
      "order.")
      .def_readonly("index", &predictor::Frame::index, "frame number in the recording")
      .def_readonly("time_sec", &predictor::Frame::time_sec, "index / 120")
      .def_property_readonly("joint_poses", &JointPoses,
                             "world poses X_WJ of the tracked joints (7 x 4 x 4); the rotation is "
                             "the joint's body frame (forward = -Y, up = +Z)")
      .def_property_readonly(
          "joint_positions",
          [](const predictor::Frame& f) {
            Eigen::Matrix<double, predictor::kNumTrackedJoints, 3, Eigen::RowMajor> p;
            for (int j = 0; j < predictor::kNumTrackedJoints; ++j) {
              p.row(j) = f.X_WJ[j].translation().transpose();
            }
            return p;
          },
          "world positions of the tracked joints (7 x 3)")
      .def_property_readonly(
          "gaze_origin", [](const predictor::Frame& f) { return f.gaze.origin_W; },
          "gaze ray origin (the goggles), world (3,)")
      .def_property_readonly(
          "gaze_direction", [](const predictor::Frame& f) { return f.gaze.direction_W; },
          "unit gaze direction, world (3,); meaningful when gaze_valid")
      .def_property_readonly(
          "gaze_valid", [](const predictor::Frame& f) { return f.gaze.valid; },
          "False when the sample is missing, below the confidence threshold or not finite")
      .def_property_readonly(
          "goal_positions", [](const predictor::Frame& f) { return Eigen::MatrixXd(f.p_WG); },
          "goal positions, world (num_goals x 3)")
      .def_readonly("goal_locations", &predictor::Frame::goal_location,
                    "macro location index (into Recording.locations) of each goal (num_goals)")
      .def_readonly("gaze_hit", &predictor::Frame::gaze_hit,
                    "GazeHit or None; filled only by frames(world=True)")
      .def_property_readonly(
          "goal_visible",
          [](const predictor::Frame& f) -> py::object {
            if (f.goal_visible.empty()) return py::none();
            return py::cast(f.goal_visible);
          },
          "whether each goal is visible from the eye (list of bool); None without a world")
      .def("__repr__", [](const predictor::Frame& f) {
        return "Frame(index=" + std::to_string(f.index) +
               ", gaze_valid=" + (f.gaze.valid ? "True" : "False") + ")";
      });

  py::class_<FrameStream>(m, "FrameStream", "An iterator over the Frames of a recording.")
      .def("__iter__", [](py::object self) { return self; })
      .def("__next__", &FrameStream::Next)
      .def("__len__", &FrameStream::size);

  py::class_<RecordingHandle, std::shared_ptr<RecordingHandle>>(
      m, "Recording",
      "A MoGaze recording in memory (read_recording, simulate_episode). The arrays are read-only\n"
      "numpy views of the C++ data; they keep the recording alive.")
      .def_property_readonly("name", [](const py::object& s) { return Rec(s).name; })
      .def_property_readonly("participant", [](const py::object& s) { return Rec(s).participant; })
      .def_property_readonly("session", [](const py::object& s) { return Rec(s).session; })
      .def_property_readonly("num_frames", [](const py::object& s) { return Rec(s).num_frames(); })
      .def("__len__", [](const py::object& s) { return Rec(s).num_frames(); })
      .def_property_readonly(
          "joints",
          [](const py::object& s) {
            const auto& j = Rec(s).joints;
            return ReadOnlyView(j.data(), {j.rows(), sim::kNumJointColumns},
                                {sim::kNumJointColumns * kD, kD}, s);
          },
          "joint values, one frame per row (N x 66): baseTransX/Y/Z (m), then <joint>RotX/Y/Z "
          "(rad) in column_names order")
      .def_property_readonly(
          "column_names",
          [](const py::object&) { return sim::HumanModel::MoGaze().column_names(); },
          "the 66 column names of joints")
      .def_property_readonly(
          "offsets",
          [](const py::object& s) {
            const sim::BoneOffsets& o = Rec(s).offsets;
            return ReadOnlyView(o.data(), {3, sim::kNumHumanJoints}, {kD, 3 * kD}, s);
          },
          "bone offsets (3 x 21, metres): column j is joint j's offset from its parent in "
          "joint_names order (column 0, the base, is zero)")
      .def_property_readonly(
          "joint_names",
          [](const py::object&) {
            std::vector<std::string> names;
            for (const auto& j : sim::HumanModel::MoGaze().joints()) names.push_back(j.name);
            return names;
          },
          "the 21 MoGaze joint names, in offsets column order")
      .def_property_readonly("has_gaze",
                             [](const py::object& s) { return Rec(s).gaze.has_value(); })
      .def_property_readonly(
          "gaze",
          [](const py::object& s) -> py::object {
            const auto& g = Rec(s).gaze;
            if (!g) return py::none();
            const auto& x = g->samples;
            return ReadOnlyView(x.data(), {x.rows(), x.cols()}, {x.cols() * kD, kD}, s);
          },
          "raw eye-tracker samples (N x C, C >= 6): columns 2..4 the gaze vector in the "
          "eye-tracker frame, the last column the confidence; None without a gaze file")
      .def_property_readonly(
          "gaze_confidence",
          [](const py::object& s) -> py::object {
            const auto& g = Rec(s).gaze;
            if (!g) return py::none();
            const auto& x = g->samples;
            return ReadOnlyView(x.data() + x.cols() - 1, {x.rows()}, {x.cols() * kD}, s);
          },
          "the confidence column of gaze (N), a view; None without a gaze file")
      .def_property_readonly(
          "gaze_calibration",
          [](const py::object& s) -> py::object {
            const auto& g = Rec(s).gaze;
            if (!g) return py::none();
            const Eigen::Quaterniond& q = g->calibration;
            return py::cast(Eigen::Vector4d(q.x(), q.y(), q.z(), q.w()));
          },
          "quaternion (x, y, z, w): eye-tracker frame -> goggles frame; None without gaze")
      .def_property_readonly(
          "bodies",
          [](const py::object& s) {
            return BodyDict(s, [&s](const sim::RecordedBody& b) -> py::object {
              return ReadOnlyView(b.poses.data(), {b.poses.rows(), 7}, {7 * kD, kD}, s);
            });
          },
          "body name -> poses (N x 7: x, y, z, qx, qy, qz, qw; world, metres), in file key order")
      .def_property_readonly(
          "body_ids",
          [](const py::object& s) {
            return BodyDict(s, [](const sim::RecordedBody& b) { return py::int_(b.id); });
          },
          "body name -> scene.xml id")
      .def_property_readonly(
          "body_kinds",
          [](const py::object& s) {
            return BodyDict(
                s, [](const sim::RecordedBody& b) { return py::str(sim::BodyKindName(b.kind)); });
          },
          "body name -> kind ('goal', 'location', 'obstacle', 'tracker', 'other')")
      .def_property_readonly(
          "goals", [](const RecordingHandle& h) { return h.source->goals().names; },
          "goal names in the predictor's goal order")
      .def_property_readonly(
          "locations", [](const RecordingHandle& h) { return h.source->goals().locations; },
          "macro location names in the predictor's order")
      .def_property_readonly(
          "segments",
          [](const py::object& s) {
            py::list rows;
            for (const predictor::Segment& seg : Rec(s).segments) {
              rows.append(py::make_tuple(seg.start, seg.end, seg.label));
            }
            py::list dtype;
            dtype.append(py::make_tuple("start", "<i8"));
            dtype.append(py::make_tuple("end", "<i8"));
            dtype.append(py::make_tuple("label", "U32"));
            return py::module_::import("numpy").attr("array")(rows, py::arg("dtype") = dtype);
          },
          "the segmentation as a structured array (start, end, label): inclusive frame ranges; "
          "'null' = no object moves, otherwise the carried object")
      .def(
          "picks",
          [](const RecordingHandle& h) {
            py::list out;
            for (const auto& p : predictor::FindPicks(*h.source)) {
              out.append(PickDict(p, h.source->goals()));
            }
            return out;
          },
          "picks() -> list of dict\n\nThe pick segments (approaches) as dicts {start, grasp, goal, goal_name, location,\n"
          "location_name}: frames [start, grasp) before grasping goal.")
      .def_property_readonly(
          "attributes", [](const py::object& s) { return Rec(s).attributes; },
          "extra attributes of human_data (seed, generator) of synthetic files")
      .def_property_readonly(
          "report", [](const py::object& s) { return ReportDict(Rec(s).report); },
          "the reader's counts of the real files' quirks (docs/mogaze-format.md)")
      .def(
          "frames",
          [](std::shared_ptr<RecordingHandle> h, int start, std::optional<int> stop, int step,
             bool world, std::optional<std::string> scene) {
            return FrameStream(std::move(h), start, stop, step, world, scene);
          },
          py::arg("start") = 0, py::arg("stop") = py::none(), py::arg("step") = 1,
          py::arg("world") = false, py::arg("scene") = py::none(),
          "frames(start=0, stop=None, step=1, world=False, scene=None) -> iterator of Frame\n\n"
          "The Frames the C++ predictor consumes: forward kinematics of the tracked joints, the\n"
          "world gaze ray and its validity, goal positions and locations. With world=True (or a\n"
          "scene file), through a Bullet world of the scene (default: the embedded MoGaze room),\n"
          "which adds gaze_hit and goal_visible. Raises IndexError on a range outside the "
          "recording.")
      .def(
          "frame",
          [](std::shared_ptr<RecordingHandle> h, int index, bool world,
             std::optional<std::string> scene) {
            return FrameStream(std::move(h), index, index + 1, 1, world, scene).Next();
          },
          py::arg("index"), py::arg("world") = false, py::arg("scene") = py::none(),
          "frame(index, world=False, scene=None) -> Frame: one frame (see frames()). Raises\n"
          "IndexError outside the recording.")
      .def("__repr__", [](const py::object& s) {
        const sim::Recording& r = Rec(s);
        return "Recording('" + r.name + "', frames=" + std::to_string(r.num_frames()) +
               ", bodies=" + std::to_string(r.bodies.size()) +
               ", segments=" + std::to_string(r.segments.size()) + ")";
      });

  m.def(
      "read_recording",
      [](const py::object& path, double min_gaze_confidence, bool humoro_gaze_direction) {
        const std::string prefix = PathFrom(path);
        py::gil_scoped_release release;
        sim::ReadOptions options;
        options.min_gaze_confidence = min_gaze_confidence;
        sim::RecordingSource::Options source_options;
        source_options.min_gaze_confidence = min_gaze_confidence;
        source_options.humoro_gaze_direction = humoro_gaze_direction;
        return MakeHandle(sim::ReadRecording(prefix, options), source_options);
      },
      py::arg("prefix"), py::arg("min_gaze_confidence") = 0.6,
      py::arg("humoro_gaze_direction") = false, kReadRecordingDoc);
}

}  // namespace intentsim::python
