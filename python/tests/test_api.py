"""Shapes, dtypes, errors, batch forms, dynamics identities, specs and controllers."""

import numpy as np
import pytest

import vjoint
from conftest import ROBOTS, random_q


@pytest.fixture(scope="module")
def puma():
    return vjoint.Robot(vjoint.shipped_spec("puma560"))


def test_shapes_and_dtypes(puma):
    q = np.zeros(6)
    qd = np.zeros(10)
    assert puma.kernels == "generated (puma560)"
    assert (puma.n, puma.dof, puma.m) == (6, 10, 6)
    shapes = {
        "pose": (4, 4),
        "jacobian": (6, 10),
        "mass_matrix": (10, 10),
        "gravity": (10,),
        "mass_matrix_inverse": (10, 10),
        "operational_space_inertia": (6, 6),
    }
    for name, shape in shapes.items():
        out = getattr(puma, name)(q + 0.3)
        assert out.shape == shape and out.dtype == np.float64, name
    assert puma.bias(q, qd).shape == (10,)
    assert puma.jdot_qdot(q, qd).shape == (6,)
    assert puma.full_jacobian(q).shape == (6, 10)


def test_wrong_dtype_names_the_expected_and_the_given(puma):
    with pytest.raises(TypeError, match=r"q: expected a float64 array of shape \(6,\), got a int64 array of shape \(6,\)"):
        puma.pose(np.zeros(6, dtype=np.int64))


def test_wrong_shape_names_the_expected_and_the_given(puma):
    with pytest.raises(vjoint.SpecError, match=r"q: expected shape \(6,\), got \(7,\)"):
        puma.mass_matrix(np.zeros(7))
    with pytest.raises(vjoint.SpecError, match=r"qd: expected shape \(10,\), got \(6,\)"):
        puma.bias(np.zeros(6), np.zeros(6))
    with pytest.raises(vjoint.SpecError, match=r"qd: expected shape \(3, 10\), got \(2, 10\)"):
        puma.bias_batch(np.zeros((3, 6)), np.zeros((2, 10)))
    with pytest.raises(vjoint.SpecError, match=r"target: expected shape \(4, 4\), got \(3, 3\)"):
        vjoint.Controller(puma, "virtual-osc").step(np.zeros(6), np.zeros(6), np.eye(3))


def test_lists_are_accepted(puma):
    assert np.array_equal(puma.gravity([0.1] * 6), puma.gravity(np.full(6, 0.1)))


def test_non_contiguous_arrays(puma, rng):
    big = rng.uniform(-1, 1, (6, 2))
    assert np.array_equal(puma.mass_matrix(big[:, 0]), puma.mass_matrix(big[:, 0].copy()))


def test_spec_errors_are_the_cli_lines(tmp_path, cli):
    from conftest import run_cli

    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\ndh = "sideways"\n')
    with pytest.raises(vjoint.SpecError) as e:
        vjoint.load_spec(bad)
    assert isinstance(e.value, ValueError)
    code, _, err = run_cli(cli, "check", bad)
    assert code == 2
    assert str(e.value) == err.strip()
    with pytest.raises(vjoint.SpecError, match="cannot read"):
        vjoint.load_spec(tmp_path / "missing.toml")
    with pytest.raises(vjoint.SpecError, match="no shipped spec"):
        vjoint.shipped_spec("r2d2")


def test_batch_equals_the_loop(puma, rng):
    q = random_q(rng, puma.spec, 7)
    qd = rng.uniform(-1, 1, (7, 10))
    m = puma.mass_matrix_batch(q)
    b = puma.bias_batch(q, qd)
    assert m.shape == (7, 10, 10) and b.shape == (7, 10)
    for k in range(7):
        assert np.array_equal(m[k], puma.mass_matrix(q[k]))
        assert np.array_equal(b[k], puma.bias(q[k], qd[k]))


def test_dynamics_identities(puma, rng):
    """Forward dynamics inverts inverse dynamics; M^-1 inverts M (independent of the kernels'
    own factorisation: numpy's solve)."""
    q = random_q(rng, puma.spec)
    qd, qdd = rng.uniform(-1, 1, 10), rng.uniform(-1, 1, 10)
    tau = puma.inverse_dynamics(q, qd, qdd)
    assert np.allclose(puma.forward_dynamics(q, qd, tau), qdd, rtol=0, atol=1e-9)
    m = puma.mass_matrix(q)
    assert np.allclose(tau, m @ qdd + puma.bias(q, qd) + puma.gravity(q), atol=1e-9)
    assert np.allclose(puma.mass_matrix_inverse(q) @ m, np.eye(10), atol=1e-9)


def test_singular_lambda_raises_kernel_error():
    plain = vjoint.Robot(vjoint.shipped_spec("puma560_plain"))
    with pytest.raises(vjoint.KernelError, match="lost rank"):
        plain.operational_space_inertia(np.zeros(6))  # q5 = 0: wrist singularity
    assert issubclass(vjoint.KernelError, ArithmeticError)


def test_backends():
    spec = vjoint.shipped_spec("planar2")
    assert vjoint.Robot(spec, "reference").kernels == "reference"
    with pytest.raises(vjoint.SpecError, match="backend"):
        vjoint.Robot(spec, "gpu")
    other = vjoint.spec_from_toml(spec.toml.replace('name = "planar2"', 'name = "mine"'), "mine.toml")
    with pytest.raises(vjoint.SpecError, match="not among the compiled robots"):
        vjoint.Robot(other, "generated")
    assert vjoint.Robot(other).kernels == "reference"


def test_check_suggest_generate_export(cli):
    from conftest import run_cli

    plain = vjoint.load_spec(ROBOTS / "puma560_plain.toml")
    report = plain.check()
    code, out, _ = run_cli(cli, "check", ROBOTS / "puma560_plain.toml")
    assert code == 0
    # Same report but for the timing of the symbolic stage.
    strip = lambda t: [l for l in t.splitlines() if "symbolic stage" not in l]
    assert strip(report["text"]) == strip(out)
    labels = {f["label"] for f in report["families"]}
    assert len(labels) >= 3 and all(f["points"] for f in report["families"])
    augmented = vjoint.spec_from_toml(plain.suggest(), "suggested.toml")
    assert augmented.n_virtual > 0
    assert all(f["covered"] for f in augmented.check()["families"])
    source, counts = plain.generate()
    assert "fn mass_matrix" in source and counts["mass_matrix"]["mul"] > 0
    xml = plain.export_mjcf()
    code, out, _ = run_cli(cli, "export", ROBOTS / "puma560_plain.toml", "--mjcf", "-")
    assert code == 0 and out == xml


def test_export_cli_errors(cli, tmp_path):
    from conftest import run_cli

    code, _, err = run_cli(cli, "export", tmp_path / "missing.toml", "--mjcf", tmp_path / "x.xml")
    assert code == 2 and len(err.strip().splitlines()) == 1


def test_controllers_and_their_errors(puma):
    assert set(vjoint.CONTROLLERS) >= {"virtual-osc", "virtual-rrc", "plain-osc", "dls", "dls-adaptive", "sdr", "gravity-compensation"}
    with pytest.raises(vjoint.SpecError, match="unknown name"):
        vjoint.Controller(puma, "pid")
    with pytest.raises(vjoint.SpecError, match='unknown gain "kp"; it takes k_rate, velocity_loop, damping'):
        vjoint.Controller(puma, "dls", kp=3.0)
    with pytest.raises(vjoint.SpecError, match="not a finite number"):
        vjoint.Controller(puma, "virtual-osc", kp=float("nan"))
    # virtual-osc's task bandwidth is 0.15 / dt at the 1 ms period (kp = omega^2, kv = 2 omega),
    # virtual-rrc's velocity loop's; the plain-OSC baseline keeps kp = 400, kv = 40.
    osc = vjoint.controller_defaults("virtual-osc")
    assert osc["kp"] == pytest.approx((0.15 / 1e-3) ** 2) and osc["kv"] == pytest.approx(2 * 0.15 / 1e-3)
    assert vjoint.controller_defaults("plain-osc")["kp"] == 400.0
    assert vjoint.controller_defaults("virtual-rrc")["velocity_loop"] == pytest.approx(0.15 / 1e-3)
    for name in vjoint.CONTROLLERS:
        c = vjoint.Controller(puma, name)
        q = np.array([0.0, 0.3, 0.2, 0.0, 0.4, 0.0])
        tau = c.step(q, np.zeros(6), puma.pose(q))
        assert tau.shape == (6,) and np.all(np.isfinite(tau)), name
        assert c.fault is None and c.saturated.dtype == np.bool_


def test_holding_a_pose_at_rest_is_gravity_compensation(puma):
    """At the target, at rest, with no virtual motion, a torque controller only holds the arm
    against gravity (the physics: no task error, no velocity, nothing else to do)."""
    q = np.array([0.1, -0.4, 0.3, 0.2, 0.8, -0.1])
    g = puma.gravity(q)[[i for i, v in enumerate(puma.spec.is_virtual) if not v]]
    for name in ["virtual-osc", "plain-osc", "gravity-compensation"]:
        tau = vjoint.Controller(puma, name).step(q, np.zeros(6), puma.pose(q))
        assert np.allclose(tau, g, atol=1e-9), name


def test_non_finite_state_faults_with_a_safe_command(puma):
    c = vjoint.Controller(puma, "virtual-osc")
    q = np.zeros(6)
    q[2] = np.nan
    tau = c.step(q, np.zeros(6), np.eye(4))
    assert c.fault == "non-finite input" and np.all(np.isfinite(tau))


@pytest.mark.parametrize("name", ["puma560", "puma560_plain", "ur5e"])
def test_every_batch_kernel_equals_the_one_state_calls_bit_for_bit(name, rng):
    """The PUMA arms' batch calls go through the generated `<kernel>_batch` (four states per
    lane kernel, the remainder state by state), the UR5e's through the one-state loop: each
    row equals the one-state call exactly, and a failing row is named."""
    r = vjoint.Robot(vjoint.shipped_spec(name))
    rows = 11
    q = random_q(rng, r.spec, rows)
    qd, qdd, tau = (rng.uniform(-1, 1, (rows, r.dof)) for _ in range(3))
    calls = [
        ("mass_matrix", (q,)),
        ("gravity", (q,)),
        ("inverse_dynamics", (q, qd, qdd)),
        ("mass_matrix_inverse", (q,)),
        ("forward_dynamics", (q, qd, 20 * tau)),
        ("operational_space_inertia", (q,)),
    ]
    for kernel, args in calls:
        batch = getattr(r, kernel + "_batch")(*args)
        for k in range(rows):
            one = getattr(r, kernel)(*(a[k] for a in args))
            assert np.array_equal(batch[k], one), (name, kernel, k)
    bad = q.copy()
    bad[6, 0] = np.nan
    with pytest.raises(vjoint.KernelError, match="row 6"):
        r.forward_dynamics_batch(bad, qd, tau)
