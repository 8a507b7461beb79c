"""Registry of solvers: ``nem run --solver NAME`` → a stepper for the scene."""

from __future__ import annotations

from importlib import import_module

from nem.errors import InputError
from nem.scene import Scene

SOLVERS: dict[str, str] = {
    "nem": "nem.solver.stepper:NemStepper",
    "fem-p1p0": "fem_baseline.stepper:FemStepper",
    "fem-p1p0-stab": "fem_baseline.stepper:FemStepper",
    "fem-p2p1": "fem_baseline.stepper:FemStepper",
    "fem-mini": "fem_baseline.stepper:FemStepper",
    # finite elements on the NEM's own Lagrangian cloud, re-triangulated every step
    "pfem-p2p1": "fem_baseline.pfem:PfemStepper",
    "pfem-mini": "fem_baseline.pfem:PfemStepper",
}


def make_stepper(scene: Scene, name: str = "nem"):
    """Build the stepper ``name`` (one of ``SOLVERS``) for ``scene``."""
    if name not in SOLVERS:
        raise InputError(f"solver {name!r} is not known: choose one of {sorted(SOLVERS)}")
    module, cls = SOLVERS[name].split(":")
    return getattr(import_module(module), cls)(scene, solver=name)
