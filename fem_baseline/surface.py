"""What the ALE move does to the boundary vertices after each step: plate contact and the volume.

- Plate contact: a vertex at or below the plate (or on it by the boundary rule) is put on z = 0
  and is a no-slip plate vertex from then on, also one that landed in a midpoint's half step
  (the cloud's rule, ``nem.solver.contact.land``; ``tests/test_fem_landing.py``). A vertex
  whose landing would put all three vertices of one of its triangles on the plate (a flattened
  triangle: at a contact line whose wedge is thinner than one step's fall) waits instead at
  half its height; a later remesh lands it at the contact line (``fem_baseline.resample``).
- The volume (``fem.remesh``): the discrete velocity conserves it exactly (the constant is in
  the pressure space, so ∮ r u_h·n dΓ = 0), but the boundary polygon moves with its vertex
  velocities alone (not the flux through the P2 midsides) and straight along curved paths,
  and the landing cuts off what went below the plate. As the NEM cloud does
  (``time.volume_correction``), the free-surface vertices off the plate are moved along the
  volume gradient, each in proportion to the square of its displacement, by the one amount that
  restores the step's starting volume (``nem.solver.volume.restore_moved_volume``;
  ``tests/test_resample.py``); the step records what it put back.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from numpy.typing import NDArray
from skfem import MeshTri

from fem_baseline.mesh import plate_facets
from fem_baseline.remesh import boundary_loops
from nem.geometry.boundary import edge_spacing, on_line
from nem.solver.volume import polygon_volume, restore_moved_volume

__all__ = ["landed", "mesh_volume", "volume_restored"]


def landed(mesh: MeshTri, on_plate: NDArray[np.bool_], start: NDArray) -> tuple[MeshTri, NDArray]:
    """``mesh`` (moved from vertex positions ``start`` (2, n)) with the vertices that reach the
    plate on it, and the new plate flags (module doc); the plate tag gets their facets."""
    z = mesh.p[1]
    reach = ((z <= 0.0) | on_line(z, 0.0, edge_spacing(mesh.p.T, mesh.t.T))) & ~on_plate
    # a vertex that landed in a midpoint's half step is no-slip in the full step's rates, so that
    # move leaves it at its start height: it goes back on the plate (the cloud's rule, ``land``)
    lifted = on_plate & (z != 0.0)
    if not (reach.any() or lifted.any()):
        return mesh, on_plate
    after = on_plate | reach
    flat = after[mesh.t].all(axis=0) & ~on_plate[mesh.t].all(axis=0)
    wait = np.zeros_like(reach)
    wait[mesh.t[:, flat].ravel()] = True
    wait &= reach
    p = mesh.p.copy()
    p[1, wait] = 0.5 * np.maximum(start[1, wait], 0.0)
    after = on_plate | (reach & ~wait)
    p[1, after] = 0.0
    return plate_facets(replace(mesh, doflocs=p), after), after


def volume_restored(
    old: MeshTri, new: MeshTri, on_plate: NDArray[np.bool_], volume: float | None = None
) -> MeshTri:
    """``new`` (moved from ``old``, same numbering) with its free surface moved back to
    ``volume`` (default ``old``'s; module doc); unchanged if no free vertex moved."""
    edges = _edges(new)
    free_facets = new.boundaries.get("free", np.zeros(0, dtype=np.int64))
    free = np.zeros(new.nvertices, dtype=bool)
    free[new.facets[:, free_facets].ravel()] = True
    free &= ~on_plate
    on_axis = on_line(new.p[0], 0.0, edge_spacing(new.p.T, new.t.T))
    volume = polygon_volume(old.p.T, edges) if volume is None else volume
    p = restore_moved_volume(old.p.T, new.p.T, edges, volume, free, on_axis).T
    return replace(new, doflocs=np.ascontiguousarray(p))


def mesh_volume(mesh: MeshTri) -> float:
    """2π ∫ r dA of ``mesh``'s domain (its boundary polygon, ``polygon_volume``)."""
    return polygon_volume(mesh.p.T, _edges(mesh))


def _edges(mesh: MeshTri) -> NDArray:
    return np.vstack([np.column_stack([lp, np.roll(lp, -1)]) for lp in boundary_loops(mesh)])
