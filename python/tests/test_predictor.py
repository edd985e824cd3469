"""features, load_model, Model.predict and evaluate against `intentsim predict` and `intentsim
evaluate` on the same files."""

import h5py
import numpy as np

import intentsim
from conftest import BUFF_MODEL, cli_json


def test_features_equal_the_inputs_of_predict(data_dir, tmp_path):
    model = intentsim.load_model(BUFF_MODEL)
    ref = cli_json(tmp_path, "predict", "--model", BUFF_MODEL, "--data", data_dir,
                   "--recording", "p6_1")
    picks = intentsim.features(data_dir / "p6_1", step=model.sample_step)
    assert len(picks) == len(ref["segments"]) > 0
    columns = [intentsim.FEATURE_NAMES.index(n) for n in model.feature_names]
    assert columns == model.feature_columns
    for pick, seg in zip(picks, ref["segments"]):
        assert (pick["start"], pick["grasp"], pick["goal"]) == (seg["start"], seg["grasp"], seg["goal"])
        assert list(pick["frames"]) == [t["frame"] for t in seg["ticks"]]
        feats = pick["features"]
        assert feats.shape == (len(seg["ticks"]), len(ref["goals"]), len(intentsim.FEATURE_NAMES))
        inputs = feats[:, :, columns] / model.feature_mean  # ticks x goals x inputs
        for t, tick in enumerate(seg["ticks"]):
            expected = np.array([tick["inputs"][n] for n in model.feature_names]).T
            np.testing.assert_allclose(inputs[t], expected, rtol=1e-14, atol=0)


def test_every_frame_features_hold_the_ticks(data_dir):
    r = intentsim.read_recording(data_dir / "p6_1")
    every = intentsim.features(r, step=1)
    ticks = intentsim.features(r, step=10)
    for a, b in zip(every, ticks):
        assert len(a["frames"]) == a["grasp"] - a["start"]
        np.testing.assert_array_equal(a["features"][::10], b["features"])
    half = intentsim.features(r, ray_distance="half-line")
    ori = intentsim.FEATURE_NAMES.index("head_ori")
    # The half-line distance is never below the line distance, and is somewhere above it.
    assert all((h["features"][..., ori] >= t["features"][..., ori] - 1e-12).all()
               for h, t in zip(half, ticks))
    assert any((h["features"][..., ori] > t["features"][..., ori] + 1e-6).any()
               for h, t in zip(half, ticks))


def test_predict_equals_the_command(data_dir, tmp_path):
    model = intentsim.load_model(BUFF_MODEL, variant="lstm-buff")
    ref = cli_json(tmp_path, "predict", "--model", BUFF_MODEL, "--data", data_dir,
                   "--recording", "p6_1")
    got = model.predict(intentsim.read_recording(data_dir / "p6_1"))
    assert len(got) == len(ref["segments"])
    for seg, exp in zip(got, ref["segments"]):
        np.testing.assert_array_equal(seg["frames"], [t["frame"] for t in exp["ticks"]])
        np.testing.assert_array_equal(seg["scores"], [t["scores"] for t in exp["ticks"]])
        np.testing.assert_array_equal(seg["predicted"], [t["predicted"] for t in exp["ticks"]])
        for t, tick in enumerate(exp["ticks"]):
            np.testing.assert_array_equal(
                seg["inputs"][t], np.array([tick["inputs"][n] for n in model.feature_names]).T)


def test_model_holds_the_file(tmp_path):
    model = intentsim.load_model(BUFF_MODEL)
    with h5py.File(BUFF_MODEL) as f:
        for name, value in model.weights.items():
            np.testing.assert_array_equal(value, f[name][()])
        np.testing.assert_array_equal(model.feature_mean, f["feature_mean"][()])
        assert model.feature_names == [n.decode() if isinstance(n, bytes) else n
                                       for n in f.attrs["feature_names"]]
        assert model.hidden_size == f.attrs["hidden_size"]
        assert model.window == f.attrs["window"] and model.sample_step == f.attrs["sample_step"]
    assert (model.variant, model.ray_distance, model.thresholds) == ("lstm-buff", "line", None)
    model.save(tmp_path / "copy.h5")
    again = intentsim.load_model(tmp_path / "copy.h5")
    for name, value in model.weights.items():
        np.testing.assert_array_equal(again.weights[name], value)


def test_evaluate_returns_the_commands_json(data_dir, tmp_path):
    ref = cli_json(tmp_path, "evaluate", "--data", data_dir, "--participants", "2,6",
                   "--models", BUFF_MODEL)
    calls = []
    got = intentsim.evaluate(data_dir, participants=[2, 6], models=[BUFF_MODEL],
                             progress=lambda done, total: calls.append((done, total)))
    assert got == ref
    assert calls[-1] == (2, 2)  # recordings p2_1 and p6_1
    assert intentsim.evaluate(data_dir, participants=[2, 6], models=[BUFF_MODEL], threads=2) == ref
    # Recordings in memory and a Model object give the same curves.
    recordings = [intentsim.read_recording(data_dir / p) for p in ("p2_1", "p6_1")]
    again = intentsim.evaluate(recordings, models=[("lstm-buff", intentsim.load_model(BUFF_MODEL))])
    assert again["objects"]["lstm-buff"] == ref["objects"]["lstm-buff"]
