"""The scene sections only the thin-film model reads: ``[evaporation]`` and ``[lubrication]``.

The Stokes solvers refuse a scene that asks for evaporation (``nem.registry.check_supported``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from nem.choices import VISCOSITY_LAWS
from nem.scene.rules import Choice, Integer, Number, Section, rule_field

MIN_CELLS = 20  # the thin film's grid: fewer cells cannot hold a drop's profile and its edge


@dataclass(frozen=True)
class Evaporation(Section):
    """Solvent evaporation and the solids it leaves (``nem.thin_film.evaporation``).

    ``rate`` E [m/s] of solvent thickness lost while solvent remains; ``solids_fraction`` c₀,
    the initial solids volume fraction; ``viscosity_law`` η(c): ``"constant"`` or
    ``"exponential"`` η₀ exp(β (c − c₀)) with β = ``viscosity_exponent``.
    """

    SECTION: ClassVar[str] = "evaporation"

    rate: float = rule_field(Number(ge=0, unit="m/s"), default=0.0)
    solids_fraction: float = rule_field(Number(ge=0, lt=1), default=0.0)
    viscosity_law: str = rule_field(Choice(VISCOSITY_LAWS), default="constant")
    viscosity_exponent: float = rule_field(Number(ge=0, le=100), default=0.0)

    def _cross_check(self) -> None:
        if self.viscosity_law == "constant" and self.viscosity_exponent != 0.0:
            self._refuse("viscosity_exponent", 'needs evaporation.viscosity_law = "exponential"')

    @property
    def active(self) -> bool:
        """Whether the section asks for anything (a scene without it has E = 0, c₀ = 0)."""
        return self != Evaporation()


@dataclass(frozen=True)
class LubricationOptions(Section):
    """The thin-film solver's grid and tolerance (``nem.thin_film``).

    ``cells``: uniform finite-volume cells in r; ``precursor``: the precursor film beyond a
    drop's edge, as a fraction of H; ``rtol``: the Rosenbrock integrator's relative tolerance
    (its estimate is conservative: the paper drop's h and front move less than ``rtol`` from
    a run 1000× tighter, ``test_integrator_error_is_below_rtol`` in
    ``tests/test_thin_film_integrator.py``).
    """

    SECTION: ClassVar[str] = "lubrication"

    cells: int = rule_field(Integer(MIN_CELLS, 1_000_000), default=1000)
    precursor: float = rule_field(Number(gt=0, le=0.1), default=1e-3)
    rtol: float = rule_field(Number(gt=0, le=1e-2), default=1e-4)
