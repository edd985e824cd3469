"""Fixtures of the Python tests: the `intentsim` command of the same build tree and one tiny data
set it generates (participants 1, 2 and 6, one session each, 3 actions, seed 3), shared by the
session. CTest sets INTENTSIM_BINARY, INTENTSIM_SOURCE_DIR and INTENTSIM_TEST_TMPDIR (and
PYTHONPATH to the built module); by hand, the defaults are the repository's build/ tree."""

import json
import os
import pathlib
import shutil
import subprocess

import pytest

SOURCE_DIR = pathlib.Path(
    os.environ.get("INTENTSIM_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
BINARY = pathlib.Path(os.environ.get("INTENTSIM_BINARY", SOURCE_DIR / "build/apps/intentsim"))
TMP_ROOT = pathlib.Path(os.environ.get("INTENTSIM_TEST_TMPDIR", SOURCE_DIR / "build/test-tmp/python"))
# The LSTM-Buff model the scripted regression episodes use (scenes/episodes/models).
BUFF_MODEL = SOURCE_DIR / "scenes/episodes/models/lstm-buff.h5"
SEED = 3


def run_cli(*args, check=True):
    """Runs the intentsim command; returns the CompletedProcess (text output)."""
    result = subprocess.run([str(BINARY), *map(str, args)], capture_output=True, text=True)
    if check and result.returncode != 0:
        raise AssertionError(f"intentsim {' '.join(map(str, args))} failed:\n{result.stderr}")
    return result


def cli_json(tmp, *args):
    """Runs a subcommand that writes --json FILE and returns the parsed file."""
    out = pathlib.Path(tmp) / "out.json"
    run_cli(*args, "--json", out, "--force")
    return json.loads(out.read_text())


@pytest.fixture(scope="session")
def tmp_root():
    shutil.rmtree(TMP_ROOT, ignore_errors=True)
    TMP_ROOT.mkdir(parents=True)
    yield TMP_ROOT
    shutil.rmtree(TMP_ROOT, ignore_errors=True)


@pytest.fixture(scope="session")
def data_dir(tmp_root):
    """intentsim generate --participants 1,2,6 --one-session --actions 3 --seed 3."""
    out = tmp_root / "data"
    run_cli("generate", "--out", out, "--participants", "1,2,6", "--one-session",
            "--actions", 3, "--seed", SEED, "--threads", 2)
    return out
