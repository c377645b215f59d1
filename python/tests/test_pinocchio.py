"""Pinocchio (PyPI `pin`) as a second outside engine, where it is installed: Pinocchio reads
the exported MJCF (its own parser) and its CRBA and RNEA equal vjoint's M and b + g at 20 random
states of every shipped arm, to 1e-9 relative. Pinocchio's MJCF reader does not take the
`<option gravity>`, so the model's gravity is set from the spec's."""

import re

import numpy as np
import pytest

import vjoint
from conftest import REAL_ARMS

pin = pytest.importorskip("pinocchio")


@pytest.mark.parametrize("name", REAL_ARMS)
def test_pinocchio_equals_the_reference(tmp_path, name):
    spec = vjoint.shipped_spec(name)
    xml = spec.export_mjcf()
    path = tmp_path / f"{name}.xml"
    path.write_text(xml)
    model = pin.buildModelFromMJCF(str(path))
    gravity = [float(x) for x in re.search(r'gravity="([^"]+)"', xml).group(1).split()]
    model.gravity.linear = np.array(gravity)
    data = model.createData()
    robot = vjoint.Robot(spec.real_arm(), backend="reference")
    rng = np.random.default_rng(7)
    for _ in range(20):
        q = rng.uniform(-np.pi, np.pi, model.nq)
        qd = rng.uniform(-2.0, 2.0, model.nv)
        m = pin.crba(model, data, q)
        m = np.triu(m) + np.triu(m, 1).T
        b = pin.rnea(model, data, q, qd, np.zeros(model.nv))
        ref_m = robot.mass_matrix(q)
        ref_b = robot.bias(q, qd) + robot.gravity(q)
        assert np.abs(m - ref_m).max() <= 1e-9 * np.abs(ref_m).max()
        assert np.abs(b - ref_b).max() <= 1e-9 * np.abs(ref_b).max()
