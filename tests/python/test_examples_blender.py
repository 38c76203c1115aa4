"""The Blender examples run headless and write what they say (examples/blobby_bunny.py)."""
import os
import re
import struct
import subprocess
import zlib

import numpy as np

from conftest import REPO, PYTHON_DIR


def read_png(path):
    """(H, W, C) uint8 pixels of an 8-bit, non-interlaced RGB/RGBA PNG (what Blender writes)."""
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, chunks = 8, {}
    idat = b""
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            chunks["IHDR"] = body
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    width, height, depth, color = struct.unpack(">IIBB", chunks["IHDR"][:10])
    assert depth == 8 and color in (2, 6), (depth, color)
    channels = 3 if color == 2 else 4
    raw = zlib.decompress(idat)
    stride = width * channels
    out = np.zeros((height, stride), dtype=np.int32)
    prev = np.zeros(stride, dtype=np.int32)
    for y in range(height):
        kind = raw[y * (stride + 1)]
        line = np.frombuffer(raw, dtype=np.uint8, count=stride, offset=y * (stride + 1) + 1).astype(np.int32)
        cur = np.zeros(stride, dtype=np.int32)
        for x in range(stride):
            a = cur[x - channels] if x >= channels else 0
            b = prev[x]
            c = prev[x - channels] if x >= channels else 0
            if kind == 0:
                p = 0
            elif kind == 1:
                p = a
            elif kind == 2:
                p = b
            elif kind == 3:
                p = (a + b) // 2
            else:
                pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                p = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
            cur[x] = (line[x] + p) & 0xFF
        out[y] = cur
        prev = cur
    return out.reshape(height, width, channels).astype(np.uint8)


def test_blobby_bunny_renders_and_its_silhouette_matches_the_mesh(tmp_path):
    env = dict(os.environ, UOS_BUILD_DIR=str(PYTHON_DIR.parent))
    proc = subprocess.run(
        ["blender", "-b", "--factory-startup", "--python-exit-code", "1", "--python",
         str(REPO / "examples" / "blobby_bunny.py"), "--", "--out", str(tmp_path), "--count", "200",
         "--samples", "4", "--width", "96", "--height", "72"],
        capture_output=True, text=True, timeout=600, env=env)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    render = read_png(tmp_path / "bunny_blobby.png")
    assert render.shape[:2] == (72, 96)
    assert render[:, :, :3].std() > 5  # not a blank image
    blobs = read_png(tmp_path / "bunny_blobby_mask.png")[:, :, 3] > 127
    mesh = read_png(tmp_path / "bunny_mesh_mask.png")[:, :, 3] > 127
    assert 0.05 < mesh.mean() < 0.9  # the bunny is in the frame
    iou = (blobs & mesh).sum() / (blobs | mesh).sum()
    assert iou >= 0.9, iou
    assert "silhouette IoU" in proc.stdout


def test_morph_example_renders_frames_that_change(tmp_path):
    env = dict(os.environ, UOS_BUILD_DIR=str(PYTHON_DIR.parent))
    proc = subprocess.run(
        ["blender", "-b", "--factory-startup", "--python-exit-code", "1", "--python",
         str(REPO / "examples" / "morph_hand_knot.py"), "--", "--out", str(tmp_path), "--frames", "3",
         "--budget", "80", "--samples", "2", "--width", "64", "--height", "48"],
        capture_output=True, text=True, timeout=600, env=env)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    frames = [read_png(tmp_path / f"morph_{k:04d}.png")[:, :, :3].astype(float) for k in range(3)]
    assert all(f.std() > 5 for f in frames)
    assert np.abs(frames[0] - frames[2]).mean() > 2  # the hand became something else
    assert (tmp_path / "morph.blend").is_file()
    assert "shape distance" in proc.stdout


def test_batch_convert_example_converts_every_mesh_and_reports_failures(uos, tmp_path):
    meshes = tmp_path / "in"
    meshes.mkdir()
    v = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
    t = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    with open(meshes / "tetra.off", "w") as f:
        f.write("OFF\n4 4 0\n" + "".join(f"{a} {b} {c}\n" for a, b, c in v)
                + "".join(f"3 {a} {b} {c}\n" for a, b, c in t))
    (meshes / "broken.obj").write_text("this is not a mesh\n")
    env = dict(os.environ, UOS_BUILD_DIR=str(PYTHON_DIR.parent))
    proc = subprocess.run(
        ["blender", "-b", "--factory-startup", "--python", str(REPO / "examples" / "batch_convert.py"), "--",
         str(meshes), str(tmp_path / "out"), "--resolution", "24"],
        capture_output=True, text=True, timeout=300, env=env)
    assert proc.returncode == 1, proc.stdout[-2000:] + proc.stderr[-2000:]  # one failure
    # uos batch's line per finished file (in the order they finish) and its summary.
    assert re.search(r"\[[12]/2\] broken\.obj FAILED", proc.stdout), proc.stdout[-2000:]
    assert re.search(r"\[[12]/2\] tetra\.off ok \d+ spheres", proc.stdout), proc.stdout[-2000:]
    assert (tmp_path / "out" / "batch_report.csv").is_file()
    c, r = uos.read_spheres(str(tmp_path / "out" / "tetra.ply"))[:2]
    assert len(r) > 10
    assert not (tmp_path / "out" / "broken.ply").exists()
