"""vjoint from Python: singularity-robust manipulator control with virtual joints.

Specs (load, import, check, suggest, generate, export to MuJoCo), robots on the generated or the
reference kernels, the controllers, scenario runs: the same Rust code as the ``vjoint`` CLI, the
same numbers.

>>> import numpy as np, vjoint
>>> robot = vjoint.Robot(vjoint.shipped_spec("puma560"))
>>> robot.kernels
'generated (puma560)'
>>> robot.mass_matrix(np.zeros(6)).shape
(10, 10)
"""

from ._vjoint import (  # noqa: F401
    CONTROLLERS,
    Controller,
    KernelError,
    Robot,
    Scenario,
    Spec,
    SpecError,
    controller_defaults,
    import_urdf,
    load_spec,
    shipped_spec,
    shipped_specs,
    spec_from_toml,
    table,
)

__all__ = [
    "CONTROLLERS",
    "Controller",
    "KernelError",
    "Robot",
    "Scenario",
    "Spec",
    "SpecError",
    "controller_defaults",
    "import_urdf",
    "load_spec",
    "shipped_spec",
    "shipped_specs",
    "spec_from_toml",
    "table",
]
