"""The closed-loop example, short: MuJoCo integrates the PUMA, vjoint's virtual-joint OSC
computes the torques from Python; the run tracks as on vjoint's own plant (the same
controller, a different integrator)."""

import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("mujoco")
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))

import mujoco_loop  # noqa: E402


def test_wrist_pass_in_mujoco_matches_vjoint():
    mujoco_rows, vjoint_rows, notes = mujoco_loop.compare(["wrist"], ["virtual-osc"], duration=1.0)
    (m,), (v,), ((_, _, dq, de),) = mujoco_rows, vjoint_rows, notes
    assert m["completed"] and v["completed"]
    assert m["status"].endswith("[mujoco]")
    # Same controller, semi-implicit Euler against RK4 at 1 ms: joint paths within a
    # milliradian, the worst tracking error within 10 micrometres (3.4 measured).
    assert dq < 1e-3, dq
    assert de < 1e-2, de
    assert max(m["max_error_mm"]) < 1.0
    table = mujoco_loop.vjoint.table([m, v])
    assert table.splitlines()[0].startswith("scenario")
    assert len(table.splitlines()) == 3


def test_png_writer_round_trip(tmp_path):
    import zlib

    image = (np.arange(2 * 3 * 3) % 256).astype(np.uint8).reshape(2, 3, 3)
    path = tmp_path / "x.png"
    mujoco_loop.write_png(path, image)
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    idat = data[data.index(b"IDAT") + 4 : data.index(b"IEND") - 8]
    raw = zlib.decompress(idat)
    assert raw == b"".join(b"\x00" + image[r].tobytes() for r in range(2))
