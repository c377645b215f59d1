"""The Python kernels equal `vjoint eval --json` (the CLI's numbers), on both backends."""

import numpy as np
import pytest

import vjoint
from conftest import ROBOTS, ROOT, SHIPPED, eval_json, random_q


def augment(spec, real):
    """Real-joint values in chain order with zeros at the virtual joints."""
    out = np.zeros(spec.dof)
    out[[i for i, v in enumerate(spec.is_virtual) if not v]] = real
    return out


def close(a, b, tol=1e-12):
    a, b = np.asarray(a, float), np.asarray(b, float)
    scale = max(1.0, np.abs(b).max())
    assert a.shape == b.shape
    assert np.abs(a - b).max() <= tol * scale, np.abs(a - b).max()


@pytest.mark.parametrize("name", SHIPPED)
@pytest.mark.parametrize("backend", ["reference", "generated"])
def test_kernels_equal_the_cli(cli, rng, name, backend):
    spec = vjoint.load_spec(ROBOTS / f"{name}.toml")
    robot = vjoint.Robot(spec, backend=backend)
    assert robot.kernels.startswith(backend)
    for _ in range(3):
        q = random_q(rng, spec)
        qd_real = rng.uniform(-1, 1, spec.n_real)
        qd = augment(spec, qd_real)
        ref = eval_json(cli, ROBOTS / f"{name}.toml", q, qd_real, backend)
        close(robot.pose(q), ref["pose"])
        close(robot.jacobian(q), ref["jacobian"])
        close(robot.mass_matrix(q), ref["mass"])
        close(robot.gravity(q), ref["gravity"])
        close(robot.bias(q, qd), ref["bias"])
        close(robot.jdot_qdot(q, qd), ref["jdot_qdot"])
        if ref["lambda"] is not None:
            close(robot.operational_space_inertia(q), ref["lambda"], 1e-9)


@pytest.mark.parametrize("name", SHIPPED)
def test_generated_equals_reference(rng, name):
    """Two independent routes (symbolic generated code, faer textbook reference) agree."""
    spec = vjoint.shipped_spec(name)
    gen, ref = vjoint.Robot(spec, "generated"), vjoint.Robot(spec, "reference")
    q = random_q(rng, spec, 20)
    qd = rng.uniform(-1, 1, (20, spec.dof))
    qdd = rng.uniform(-1, 1, (20, spec.dof))
    for kernel in ["pose", "jacobian", "mass_matrix", "gravity", "mass_matrix_inverse"]:
        close(getattr(gen, kernel + "_batch")(q), getattr(ref, kernel + "_batch")(q), 1e-10)
    close(gen.bias_batch(q, qd), ref.bias_batch(q, qd), 1e-10)
    close(gen.jdot_qdot_batch(q, qd), ref.jdot_qdot_batch(q, qd), 1e-10)
    close(gen.inverse_dynamics_batch(q, qd, qdd), ref.inverse_dynamics_batch(q, qd, qdd), 1e-10)


@pytest.mark.parametrize("rows", [["x", "y", "z"], ["x", "y", "z", "rz"]])
def test_four_joint_reference_robot_equals_the_cli(cli, rng, tmp_path, rows):
    """A four-joint arm (the SCARA the UR5 example imports) with a three- or four-row task:
    dimensions the experiments' reference dispatch covers, so Python must take it too."""
    text = (ROOT / "examples/ur5/robots/scara.toml").read_text()
    text += "\n[task]\nrows = [" + ", ".join(f'"{r}"' for r in rows) + "]\n"
    path = tmp_path / "scara_task.toml"
    path.write_text(text)
    spec = vjoint.load_spec(path)
    robot = vjoint.Robot(spec, backend="reference")
    assert (robot.n, robot.dof, robot.m) == (4, 4, len(rows))
    q = random_q(rng, spec)
    qd = rng.uniform(-1, 1, 4)
    ref = eval_json(cli, path, q, qd, "reference")
    close(robot.jacobian(q), ref["jacobian"])
    close(robot.mass_matrix(q), ref["mass"])
    close(robot.bias(q, qd), ref["bias"])
