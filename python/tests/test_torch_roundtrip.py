"""examples/python/train_torch.py: LSTM-Buff trained in PyTorch on features(), written in the
model file layout, scored by the C++ predictor. Runs when Debian's python3-torch is installed."""

import json
import subprocess
import sys

import numpy as np
import pytest

import intentsim
from conftest import BINARY, SOURCE_DIR

torch = pytest.importorskip("torch")


def test_pytorch_scores_equal_the_cpp_predictor(data_dir, tmp_path):
    model = tmp_path / "torch-buff.h5"
    scores = tmp_path / "scores.json"
    result = subprocess.run(
        [sys.executable, SOURCE_DIR / "examples/python/train_torch.py", "--data", data_dir,
         "--train", "1,2", "--test", "6", "--out", model, "--epochs", "2", "--intentsim", BINARY,
         "--scores-json", scores],
        capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "intentsim evaluate: torch-buff object AUC" in result.stdout
    # Independently of the script's own check: its PyTorch scores against the module's C++
    # predictor on the file it wrote.
    torch_scores = json.loads(scores.read_text())["p6_1"]
    cpp = intentsim.load_model(model, variant="lstm-buff").predict(data_dir / "p6_1")
    assert len(cpp) == len(torch_scores) > 0
    for ours, theirs in zip(torch_scores, cpp):
        np.testing.assert_allclose(np.array(ours), theirs["scores"], rtol=0, atol=1e-6)
    # A network that learnt something: its scores are not the untrained constant.
    assert np.ptp(np.concatenate([s["scores"].ravel() for s in cpp])) > 1e-3
