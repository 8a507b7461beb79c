"""Registry of solvers: ``nem run --solver NAME`` → a stepper for the scene.

What only the thin-film model carries (surface tension, evaporation) is refused here, once for
every Stokes stepper, before one is built.
"""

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
    "lubrication": "nem.thin_film.stepper:LubricationStepper",
}
#: Solvers that carry fluid.surface_tension > 0 and [evaporation].
THIN_FILM = ("lubrication",)


def check_supported(scene: Scene, name: str) -> None:
    """Refuse what the solver ``name`` does not model (InputError naming the field)."""
    if name in THIN_FILM:
        return
    gamma = scene.fluid.surface_tension
    if gamma > 0.0:
        raise InputError(
            f"fluid.surface_tension = {gamma!r} is not allowed with --solver {name}: "
            "fluid.surface_tension > 0 is supported only by --solver lubrication"
        )
    if scene.evaporation.active:
        raise InputError(
            f"[evaporation] is not allowed with --solver {name}: evaporation (rate, "
            "solids_fraction, viscosity_law) is supported only by --solver lubrication; "
            "leave the section out"
        )


def make_stepper(scene: Scene, name: str = "nem"):
    """Build the stepper ``name`` (one of ``SOLVERS``) for ``scene``."""
    if name not in SOLVERS:
        raise InputError(f"solver {name!r} is not known: choose one of {sorted(SOLVERS)}")
    check_supported(scene, name)
    module, cls = SOLVERS[name].split(":")
    return getattr(import_module(module), cls)(scene, solver=name)
