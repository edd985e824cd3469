#!/usr/bin/python3
"""Reads a recording the way humoro and plain h5py scripts do; exits non-zero on any mismatch."""
import sys
import h5py
import numpy as np

prefix = sys.argv[1]
with h5py.File(prefix + "_human_data.hdf5", "r") as f:
    data = f["data"]
    assert data.shape[1] == 66 and data.dtype == np.float64, (data.shape, data.dtype)
    desc = [d.decode("utf-8") if isinstance(d, bytes) else d for d in data.attrs["description"]]
    assert desc[0] == "baseTransX" and desc[65] == "rToeRotZ", desc
    assert int(data.attrs["startframe"]) == 0
    keys = [k.decode("utf-8") if isinstance(k, bytes) else k for k in data.attrs["keys_fixed"]]
    assert len(keys) == 60 and keys[0] == "pelvisTransX", keys
    assert data.attrs["values_fixed"].shape == (60,)
with h5py.File(prefix + "_gaze_data.hdf5", "r") as f:
    g = f["gaze"]
    assert g.shape[1] >= 6 and g.dtype == np.float64
    assert g.attrs["calibration"].shape == (4,)
    gaze = g[:, 2:5]
    assert gaze.shape[1] == 3
with h5py.File(prefix + "_object_data.hdf5", "r") as f:
    names = list(f["bodies"].keys())
    assert names, "no bodies"
    for name in names:
        int(name.split()[1])  # humoro: the id is the second token
        assert f["bodies"][name].shape[1] == 7
with h5py.File(prefix + "_segmentations.hdf5", "r") as f:
    seg = f["segments"][:]
    assert seg.dtype.names == ("start", "end", "label"), seg.dtype
    assert seg["label"].dtype.kind == "S" and seg["label"].dtype.itemsize == 32
    labels = [l.decode("utf-8") for l in seg["label"]]
    assert "null" in labels, labels
    vocab = list(f["segments"].attrs["labels"])
    assert "null" in [v.decode() if isinstance(v, bytes) else v for v in vocab]
print("h5py read", prefix, "ok")
