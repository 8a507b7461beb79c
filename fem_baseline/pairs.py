"""Velocity–pressure element pairs offered by the FEM baseline (DESIGN §4).

- ``fem-p1p0``: P1 velocity, P0 pressure, the seed's finite-element analogue. On a general
  triangulation it has about as many pressures as free velocities: singular or locking. Kept
  plain, so that this shows.
- ``fem-p1p0-stab``: the same, plus the pressure-jump penalty of Burman & Hansbo (2006).
- ``fem-p2p1``: Taylor–Hood, inf-sup stable (the fair reference).
- ``fem-mini``: P1 + cubic bubble velocity, P1 pressure (Arnold, Brezzi & Fortin 1984).

References
----------
Arnold D. N., Brezzi F., Fortin M. (1984). A stable finite element for the Stokes equations.
Calcolo 21, 337–344. https://doi.org/10.1007/BF02576171
Burman E., Hansbo P. (2006). https://doi.org/10.1016/j.cma.2005.05.009
"""

from __future__ import annotations

from dataclasses import dataclass

from skfem import Element, ElementTriMini, ElementTriP0, ElementTriP1, ElementTriP2, ElementVector

__all__ = ["Pair", "PAIRS", "get_pair"]


@dataclass(frozen=True)
class Pair:
    """A mixed element pair.

    Attributes
    ----------
    name : str
        Solver name (``fem-…``).
    velocity : skfem.Element
        Scalar element of each velocity component.
    pressure : skfem.Element
        Pressure element.
    stabilised : bool
        Whether the pressure-jump penalty is added.
    intorder : int
        Quadrature order of the cell integrals (the weight r raises the degree by one).
    """

    name: str
    velocity: Element
    pressure: Element
    stabilised: bool
    intorder: int

    @property
    def velocity_element(self) -> ElementVector:
        """Vector element (u_r, u_z)."""
        return ElementVector(self.velocity)

    @property
    def discontinuous_pressure(self) -> bool:
        """True for a piecewise-constant pressure (averaged to the vertices for output)."""
        return isinstance(self.pressure, ElementTriP0)


PAIRS: dict[str, Pair] = {
    "fem-p1p0": Pair("fem-p1p0", ElementTriP1(), ElementTriP0(), False, 3),
    "fem-p1p0-stab": Pair("fem-p1p0-stab", ElementTriP1(), ElementTriP0(), True, 3),
    "fem-p2p1": Pair("fem-p2p1", ElementTriP2(), ElementTriP1(), False, 5),
    "fem-mini": Pair("fem-mini", ElementTriMini(), ElementTriP1(), False, 7),
}


def get_pair(name: str | Pair) -> Pair:
    """Return the pair called ``name``; raise ``ValueError`` naming it and the allowed ones."""
    if isinstance(name, Pair):
        return name
    if name not in PAIRS:
        raise ValueError(f"unknown element pair {name!r}; allowed: {', '.join(PAIRS)}")
    return PAIRS[name]
