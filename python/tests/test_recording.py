"""read_recording, Recording arrays, frames(), simulate_episode and generate against the C++
reader's values as the command and h5py show them."""

import filecmp
import json
import threading
import time

import h5py
import numpy as np
import pytest

import intentsim
from conftest import SEED, run_cli

# Tracked joint (Frame order) -> MoGaze joint name in `intentsim inspect`'s "joints".
TRACKED_TO_MOGAZE = {"head": "head", "torso": "torso", "pelvis": "pelvis", "lhand": "lWrist",
                     "rhand": "rWrist", "lshoulder": "lShoulder", "rshoulder": "rShoulder"}


def test_arrays_equal_the_hdf5_datasets(data_dir):
    r = intentsim.read_recording(data_dir / "p6_1")
    with h5py.File(data_dir / "p6_1_human_data.hdf5") as f:
        np.testing.assert_array_equal(r.joints, f["data"][()])
        assert r.column_names == [c.decode() for c in f["data"].attrs["description"]]
        keys = [k.decode() for k in f["data"].attrs["keys_fixed"]]
        values = f["data"].attrs["values_fixed"]
        for key, value in zip(keys, values):
            joint, axis = key[:-len("TransX")], "XYZ".index(key[-1])
            assert r.offsets[axis, r.joint_names.index(joint)] == value, key
    with h5py.File(data_dir / "p6_1_gaze_data.hdf5") as f:
        np.testing.assert_array_equal(r.gaze, f["gaze"][()])
        np.testing.assert_array_equal(r.gaze_confidence, f["gaze"][:, -1])
        np.testing.assert_array_equal(r.gaze_calibration, f["gaze"].attrs["calibration"])
    with h5py.File(data_dir / "p6_1_object_data.hdf5") as f:
        assert len(r.bodies) == len(f["bodies"])
        for name, poses in r.bodies.items():
            np.testing.assert_array_equal(poses, f["bodies"][f"body {r.body_ids[name]}"][()])
    with h5py.File(data_dir / "p6_1_segmentations.hdf5") as f:
        segments = f["segments"][()]
        np.testing.assert_array_equal(r.segments["start"], segments["start"])
        np.testing.assert_array_equal(r.segments["end"], segments["end"])
        assert list(r.segments["label"]) == [s.decode() for s in segments["label"]]


def test_summary_equals_inspect(data_dir):
    r = intentsim.read_recording(data_dir / "p6_1")
    summary = json.loads(run_cli("inspect", data_dir / "p6_1", "--json").stdout)
    assert (r.name, r.participant, r.session) == ("p6_1", 6, 1)
    assert r.num_frames == len(r) == summary["frames"] == r.joints.shape[0]
    assert r.goals == summary["goals"] and r.locations == summary["locations"]
    assert list(r.bodies) == summary["bodies"]
    assert r.report == summary["report"]
    assert r.attributes == summary["attributes"]
    assert [(int(s), int(e), str(l)) for s, e, l in r.segments] == [
        (s["start"], s["end"], s["label"]) for s in summary["segments"]]


def test_arrays_are_read_only_views(data_dir):
    r = intentsim.read_recording(data_dir / "p6_1")
    a, b = r.joints, r.joints
    assert np.shares_memory(a, b)  # two views of the one C++ matrix, no copies
    assert not a.flags.writeable
    with pytest.raises(ValueError):
        a[0, 0] = 1.0
    poses = r.bodies["goggles"]
    assert poses.shape == (r.num_frames, 7) and np.shares_memory(poses, r.bodies["goggles"])
    del r
    assert np.isfinite(a).all()  # the view keeps the recording alive


def test_frames_equal_inspect(data_dir):
    r = intentsim.read_recording(data_dir / "p6_1")
    pick = r.picks()[1]
    for index in (pick["start"], (pick["start"] + pick["grasp"]) // 2, pick["grasp"]):
        frame = r.frame(index, world=True)
        ref = json.loads(run_cli("inspect", data_dir / "p6_1", "--frame", index, "--json").stdout)
        ref = ref["frame"]
        assert frame.index == ref["index"] and frame.time_sec == ref["time_sec"]
        for j, name in enumerate(intentsim.TRACKED_JOINTS):
            np.testing.assert_array_equal(frame.joint_positions[j], ref["joints"][TRACKED_TO_MOGAZE[name]])
            np.testing.assert_array_equal(frame.joint_poses[j, :3, 3], frame.joint_positions[j])
        assert frame.gaze_valid == ref["gaze"]["valid"]
        np.testing.assert_array_equal(frame.gaze_origin, ref["gaze"]["origin"])
        np.testing.assert_array_equal(frame.gaze_direction, ref["gaze"]["direction"])
        if ref["gaze"]["hit"] is None:
            assert frame.gaze_hit is None
        else:
            assert frame.gaze_hit.body == ref["gaze"]["hit"]["body"]
            np.testing.assert_allclose(frame.gaze_hit.point, ref["gaze"]["hit"]["point"], atol=1e-12)
        for g, goal in enumerate(r.goals):
            np.testing.assert_array_equal(frame.goal_positions[g], ref["objects"][goal])
        assert len(frame.goal_visible) == len(r.goals)


def test_frames_stream_in_order(data_dir):
    r = intentsim.read_recording(data_dir / "p6_1")
    stream = r.frames(start=10, stop=200, step=7)
    assert len(stream) == len(range(10, 200, 7))
    frames = list(stream)
    assert [f.index for f in frames] == list(range(10, 200, 7))
    assert all(f.gaze_hit is None and f.goal_visible is None for f in frames)  # no world
    np.testing.assert_array_equal(frames[3].goal_positions, r.frame(31).goal_positions)


def test_simulate_episode_equals_the_generated_recording(data_dir):
    sim = intentsim.simulate_episode(participant=6, session=1, actions=3, seed=SEED)
    disk = intentsim.read_recording(data_dir / "p6_1")
    assert sim.name == "p6_1"
    np.testing.assert_array_equal(sim.joints, disk.joints)
    np.testing.assert_array_equal(sim.offsets, disk.offsets)
    np.testing.assert_array_equal(sim.gaze, disk.gaze)
    np.testing.assert_array_equal(sim.gaze_calibration, disk.gaze_calibration)
    assert list(sim.bodies) == list(disk.bodies)
    for name in sim.bodies:
        np.testing.assert_array_equal(sim.bodies[name], disk.bodies[name])
    np.testing.assert_array_equal(sim.segments, disk.segments)
    # Deterministic in one process, and another seed is another episode.
    np.testing.assert_array_equal(
        intentsim.simulate_episode(participant=6, actions=3, seed=SEED).joints, sim.joints)
    assert not np.array_equal(
        intentsim.simulate_episode(participant=6, actions=3, seed=SEED + 1).joints[:100],
        sim.joints[:100])


def test_generate_writes_the_commands_bytes(data_dir, tmp_path):
    events = []
    summary = intentsim.generate(tmp_path / "py", participants=6, seed=SEED, threads=1,
                                 actions=3, mogaze_sessions=False,
                                 progress=lambda *e: events.append(e))
    assert summary["written"] == summary["recordings"] == 1 and not summary["stopped"]
    assert events == [(1, 1, "p6_1", summary["frames"])]
    for part in ("human_data", "gaze_data", "object_data", "segmentations"):
        name = f"p6_1_{part}.hdf5"
        assert filecmp.cmp(tmp_path / "py" / name, data_dir / name, shallow=False), name
    # A recording in memory written by write_recording reads back with the same values.
    sim = intentsim.read_recording(tmp_path / "py" / "p6_1")
    (tmp_path / "copy").mkdir()
    intentsim.write_recording(tmp_path / "copy" / "p6_1", sim)
    np.testing.assert_array_equal(intentsim.read_recording(tmp_path / "copy" / "p6_1").joints,
                                  sim.joints)


def test_generate_progress_exception_stops_the_run(tmp_path):
    def fail(*_):
        raise KeyError("stop here")

    with pytest.raises(KeyError, match="stop here"):
        intentsim.generate(tmp_path / "g", participants="1-2", actions=2,
                           mogaze_sessions=False, progress=fail)


def test_docstrings_are_visible():
    assert "MoGaze recording at `prefix`" in intentsim.read_recording.__doc__
    assert "ticks x goals x 16" in intentsim.features.__doc__
    assert "numpy" in intentsim.render.__doc__


def test_long_calls_release_the_gil():
    # While simulate_episode runs on another thread, this thread keeps running Python.
    inside, span = [], {}

    def simulate():
        span["start"] = time.perf_counter()
        intentsim.simulate_episode(participant=2, actions=3, seed=SEED)
        span["end"] = time.perf_counter()

    worker = threading.Thread(target=simulate)
    worker.start()
    while worker.is_alive():
        inside.append(time.perf_counter())
    worker.join()
    assert sum(span["start"] < t < span["end"] for t in inside) > 100
