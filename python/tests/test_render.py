"""render() returns the pixels of `intentsim render`'s PNG."""

import struct
import zlib

import numpy as np

import intentsim
from conftest import BUFF_MODEL, run_cli


def read_png_rgb(path):
    """Decodes an 8-bit RGB, non-interlaced PNG (what the renderer writes) into H x W x 3."""
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, header = 8, b"", None
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    width, height, depth, colour, _, _, interlace = header
    assert (depth, colour, interlace) == (8, 2, 0)
    raw = zlib.decompress(idat)
    stride = 3 * width
    out = np.zeros((height, stride), dtype=np.int32)
    prev = np.zeros(stride, dtype=np.int32)
    for y in range(height):
        kind = raw[y * (stride + 1)]
        line = np.frombuffer(raw, np.uint8, stride, y * (stride + 1) + 1).astype(np.int32)
        if kind == 0:
            cur = line
        elif kind == 2:
            cur = (line + prev) & 255
        else:  # Sub, Average, Paeth: each byte depends on its left neighbour
            cur = np.zeros(stride, dtype=np.int32)
            for x in range(stride):
                a = cur[x - 3] if x >= 3 else 0
                b, c = prev[x], (prev[x - 3] if x >= 3 else 0)
                if kind == 1:
                    p = a
                elif kind == 3:
                    p = (a + b) // 2
                else:
                    pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                    p = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                cur[x] = (line[x] + p) & 255
        out[y] = cur
        prev = cur
    return out.reshape(height, width, 3).astype(np.uint8)


def test_render_equals_the_commands_png(data_dir, tmp_path):
    r = intentsim.read_recording(data_dir / "p6_1")
    pick = r.picks()[0]
    frame = pick["grasp"] - 30
    png = tmp_path / "cli.png"
    run_cli("render", "--data", data_dir, "--recording", "p6_1", "--frame", frame,
            "--model", BUFF_MODEL, "--size", "160x120", "--out", png)
    image = intentsim.render(r, frame, size=(160, 120), model=BUFF_MODEL)
    assert image.dtype == np.uint8 and image.shape == (120, 160, 3)
    np.testing.assert_array_equal(image, read_png_rgb(png))


def test_render_without_model_and_other_camera(data_dir, tmp_path):
    png = tmp_path / "top.png"
    run_cli("render", "--data", data_dir, "--recording", "p6_1", "--frame", 50,
            "--camera", "top", "--size", "96x64", "--no-labels", "--out", png)
    image = intentsim.render(data_dir / "p6_1", 50, size=(96, 64), camera="top", labels=False)
    np.testing.assert_array_equal(image, read_png_rgb(png))
    overview = intentsim.render(data_dir / "p6_1", 50, size=(96, 64), labels=False)
    assert not np.array_equal(image, overview)
