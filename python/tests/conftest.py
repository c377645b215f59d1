"""Shared fixtures: the repository root, the vjoint CLI, seeded configurations."""

import json
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
ROBOTS = ROOT / "generated" / "robots"
SHIPPED = ["puma560", "puma560_plain", "planar2", "ur5e", "ur5e_plain", "panda", "panda_plain"]
REAL_ARMS = ["puma560", "ur5e", "panda", "planar2"]


def cli_command():
    """The vjoint CLI: $VJOINT_BIN, else the release binary of the checkout, else cargo run."""
    env = os.environ.get("VJOINT_BIN")
    if env:
        return [env]
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    binary = target / "release" / "vjoint"
    if binary.exists():
        return [str(binary)]
    if shutil.which("cargo"):
        return ["cargo", "run", "--quiet", "--release", "--manifest-path", str(ROOT / "Cargo.toml"), "--"]
    pytest.skip("no vjoint binary (set VJOINT_BIN)")


@pytest.fixture(scope="session")
def cli():
    return cli_command()


def run_cli(cli, *args):
    """Run the CLI, return (exit status, stdout, stderr)."""
    p = subprocess.run(cli + [str(a) for a in args], capture_output=True, text=True, cwd=ROOT)
    return p.returncode, p.stdout, p.stderr


def eval_json(cli, spec_path, q, qd, backend):
    fmt = lambda v: ",".join(repr(float(x)) for x in v)
    code, out, err = run_cli(cli, "eval", spec_path, "--q", fmt(q), "--qd", fmt(qd), "--json", "--backend", backend)
    assert code == 0, err
    return json.loads(out)


@pytest.fixture
def rng():
    return np.random.default_rng(20261218)


def random_q(rng, spec, count=None):
    """Configurations drawn from [-pi, pi] per joint (the kernels do not clamp to limits)."""
    shape = (spec.n_real,) if count is None else (count, spec.n_real)
    return rng.uniform(-np.pi, np.pi, size=shape)
