"""MuJoCo as an independent engine: every shipped arm exported to MJCF has MuJoCo's mass
matrix (mj_fullM), bias forces (qfrc_bias = C qd + g) and site Jacobian (mj_jacSite) equal to
vjoint's reference (M, b + g, the full 6-row J) at 100 random configurations, to 1e-9
relative."""

import numpy as np
import pytest

import vjoint
from conftest import REAL_ARMS

mujoco = pytest.importorskip("mujoco")

TOL = 1e-9


def rel(a, b):
    return np.abs(a - b).max() / max(np.abs(b).max(), 1e-300)


@pytest.mark.parametrize("name", REAL_ARMS)
def test_mujoco_equals_the_reference(name):
    spec = vjoint.shipped_spec(name)
    arm = spec.real_arm()
    robot = vjoint.Robot(arm, backend="reference")
    model = mujoco.MjModel.from_xml_string(spec.export_mjcf())
    data = mujoco.MjData(model)
    n = arm.n_real
    assert (model.nq, model.nv, model.nu) == (n, n, n)
    assert np.allclose(model.actuator_forcerange[:, 1], spec.effort_limit)
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "control_point")
    rng = np.random.default_rng(21)
    full_m = np.zeros((n, n))
    jp, jr = np.zeros((3, n)), np.zeros((3, n))
    worst = {"M": 0.0, "bias": 0.0, "J": 0.0, "pose": 0.0}
    for _ in range(100):
        q = rng.uniform(-np.pi, np.pi, n)
        qd = rng.uniform(-2.0, 2.0, n)
        data.qpos[:], data.qvel[:] = q, qd
        mujoco.mj_forward(model, data)
        mujoco.mj_fullM(model, data, full_m)
        mujoco.mj_jacSite(model, data, jp, jr, site)
        m = robot.mass_matrix(q)
        b = robot.bias(q, qd) + robot.gravity(q)
        j = robot.full_jacobian(q)
        pose = robot.pose(q)
        worst["M"] = max(worst["M"], rel(full_m, m))
        worst["bias"] = max(worst["bias"], rel(data.qfrc_bias, b))
        worst["J"] = max(worst["J"], rel(np.vstack([jp, jr]), j))
        worst["pose"] = max(
            worst["pose"],
            np.abs(data.site_xpos[site] - pose[:3, 3]).max(),
            np.abs(data.site_xmat[site].reshape(3, 3) - pose[:3, :3]).max(),
        )
    assert all(v < TOL for v in worst.values()), worst


def test_mujoco_integrates_a_falling_arm_like_the_reference():
    """One step of free fall from rest: MuJoCo's semi-implicit Euler gives qd = h qdd with
    qdd = M^-1 (-g), vjoint's forward dynamics."""
    spec = vjoint.shipped_spec("ur5e")
    robot = vjoint.Robot(spec.real_arm(), backend="reference")
    model = mujoco.MjModel.from_xml_string(spec.export_mjcf())
    data = mujoco.MjData(model)
    q = np.array([0.3, -1.0, 1.2, -0.4, 0.9, 0.1])
    data.qpos[:] = q
    mujoco.mj_step(model, data)
    qdd = robot.forward_dynamics(q, np.zeros(6), np.zeros(6))
    assert rel(data.qvel, model.opt.timestep * qdd) < 1e-9
