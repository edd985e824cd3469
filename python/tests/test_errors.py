"""Bad input raises the C++ exception's message, the one the command prints after
`intentsim <sub>: `."""

import pytest

import intentsim
from conftest import BUFF_MODEL, run_cli


def cli_error(sub, *args):
    result = run_cli(sub, *args, check=False)
    assert result.returncode != 0
    prefix = f"intentsim {sub}: "
    line = result.stderr.strip().splitlines()[-1]
    assert line.startswith(prefix), result.stderr
    return line[len(prefix):]


def test_missing_recording_raises_the_readers_message(tmp_path):
    missing = tmp_path / "p1_1"
    with pytest.raises(RuntimeError) as error:
        intentsim.read_recording(missing)
    assert str(error.value) == cli_error("inspect", missing)
    assert "p1_1_human_data.hdf5" in str(error.value)


def test_bad_model_file_raises_the_loaders_message(data_dir, tmp_path):
    bad = tmp_path / "bad.h5"
    bad.write_text("not HDF5")
    with pytest.raises(RuntimeError) as error:
        intentsim.load_model(bad)
    assert str(error.value) == cli_error("predict", "--model", bad, "--data", data_dir,
                                         "--recording", "p6_1", "--json", tmp_path / "x.json")
    assert "bad.h5" in str(error.value)


def test_wrong_variant_raises_value_error():
    with pytest.raises(ValueError, match="is variant 'lstm-buff', expected 'lstm'"):
        intentsim.load_model(BUFF_MODEL, variant="lstm")


def test_missing_participant_raises_the_evaluations_message(data_dir, tmp_path):
    with pytest.raises(ValueError) as error:
        intentsim.evaluate(data_dir, participants="7")
    assert str(error.value) == cli_error("evaluate", "--data", data_dir, "--participants", "7",
                                         "--json", tmp_path / "x.json")


def test_bad_arguments_raise(data_dir):
    r = intentsim.read_recording(data_dir / "p6_1")
    with pytest.raises(ValueError, match="half-line"):
        intentsim.features(r, ray_distance="ray")
    with pytest.raises(ValueError, match="step 0 < 1"):
        intentsim.features(r, step=0)
    with pytest.raises(IndexError, match="outside"):
        intentsim.render(r, r.num_frames, size=(32, 32))
    with pytest.raises(IndexError):
        r.frame(-1)
    with pytest.raises(ValueError, match="camera"):
        intentsim.render(r, 0, size=(32, 32), camera="sideways")
    with pytest.raises(ValueError):
        intentsim.simulate_episode(actions=0)
