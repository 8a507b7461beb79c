"""The boundary polygon a remesh meshes: a target size that follows the film, resampled edges,
plate contact at the contact line, and the volume restored.

The ALE mesh's boundary vertices are material points; as a film thins and spreads its free
surface stretches (long edges) and its axis compresses (short ones). Before each remesh
(``fem_baseline.remesh``) the boundary polygon is resampled against a target size S(x):

- S = clip(h(r) / LAYERS, FLOOR Δ₀, Δ₀), h the film's top above r (``nem.solver.cloud``'s
  ``film_thickness``), Δ₀ the initial mean spacing; scaled up uniformly where the mesh would
  need more than BUDGET N₀ vertices (N₀ the initial count), as the NEM cloud's radial spacing is;
- an edge longer than SPLIT S is split into equal pieces on its chord (no change of volume);
- of a run of boundary vertices with one tag, a vertex whose two edges add up to less than
  MERGE S is removed (never a corner, where the tag changes, never two neighbours at once): on
  the plate and the axis a straight line, elsewhere a change of volume;
- a free-surface vertex beside a contact vertex that has rolled past it and is lower than the
  NEM's CONTACT_LAND_SPACINGS S lands on the plate at the radius that keeps the volume
  (``nem.solver.contact.contact_line_landings``, the cloud's rule); the contact vertex it
  passed is removed when the landing is within CROWD_SPACINGS S of it
  (``nem.solver.contact.crowds_contact``, the cloud's rule: on a straight stretch, as a split
  edge leaves, the volume-keeping radius is the contact vertex's own, and two coinciding
  vertices would give gmsh a zero-area triangle; ``tests/test_resample.py``);
- where the free surface crosses itself (a nose that has rolled over onto the film ahead of
  it), the loop is cut at the crossing and its smaller part dropped: the air under the nose
  closes, as the cloud's overhang touch-down closes it (decision 0018);
- the volume the removals changed is put back by ``nem.solver.volume.restore_volume`` (the
  free-surface vertices off the plate, uniform weights along the volume gradient), so the remesh
  changes no volume to round-off (``tests/test_resample.py``).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from types import SimpleNamespace

import numpy as np
from numpy.typing import NDArray
from skfem import MeshTri

from fem_baseline.quality import signed_areas
from nem.geometry.polygon import crossing_pairs
from nem.solver.cloud import ON_FREE, film_thickness
from nem.solver.contact import contact_line_landings, crowds_contact
from nem.solver.volume import polygon_volume, restore_volume

__all__ = ["LAYERS", "Polygon", "SizeRule", "mesh_polygon", "resampled"]

#: target cells across the film's thickness
LAYERS = 4.0
#: the vertex count the target size may need, in initial counts (then the size grows)
BUDGET = 3.0
#: the smallest target size, in Δ₀ (a contact-line wedge has h → 0)
FLOOR = 1.0 / 16.0
#: an edge longer than SPLIT target sizes is split
SPLIT = 1.5
#: a vertex whose two edges add up to less than MERGE target sizes is removed
MERGE = 1.0
#: the most crossings one resampling cuts out (``_untangled``); more are left to the remesh's
#: refusal, which names them
MAX_CUTS = 8
#: vertices per unit area of a mesh of equilateral triangles of side S, times S²
DENSITY = 2.0 / np.sqrt(3.0)


@dataclass(frozen=True)
class Polygon:
    """Boundary loops of a mesh to remesh: vertex k at ``xy[k]``, on the old edge ``ends[:, k]``
    at parameter ``s[k]`` (0: old vertex ``ends[0, k]`` itself), the edge from k to the next
    vertex of its loop tagged ``tags[k]`` ("" untagged), target size ``size[k]``."""

    xy: NDArray[np.float64]
    loops: list[NDArray[np.int64]]
    ends: NDArray[np.int64]
    s: NDArray[np.float64]
    tags: NDArray
    size: NDArray[np.float64]

    def edges(self) -> NDArray[np.int64]:
        """(e, 2) directed edges of the loops."""
        return np.vstack([np.column_stack([loop, np.roll(loop, -1)]) for loop in self.loops])

    def volume(self) -> float:
        """2π ∫ r dA inside the loops (``nem.solver.volume.polygon_volume``)."""
        return polygon_volume(self.xy, self.edges())


def mesh_polygon(mesh: MeshTri, loops: list[NDArray[np.int64]]) -> Polygon:
    """The boundary ``loops`` (old vertex ids) of ``mesh`` as a Polygon, every vertex kept, with
    its edges' tags and the mean length of its two edges as target size."""
    n = mesh.nvertices
    name_of = {}
    for name, facets in (mesh.boundaries or {}).items():
        a, b = mesh.facets[:, facets]
        name_of.update(dict.fromkeys((np.minimum(a, b) * n + np.maximum(a, b)).tolist(), name))
    ids = np.concatenate(loops)
    heads = np.concatenate([np.roll(loop, -1) for loop in loops])
    keys = (np.minimum(ids, heads) * n + np.maximum(ids, heads)).tolist()
    tags = np.array([name_of.get(k, "") for k in keys], dtype=object)
    xy = mesh.p.T[ids]
    offsets = np.cumsum([0] + [len(loop) for loop in loops])
    new_loops = [np.arange(offsets[i], offsets[i + 1]) for i in range(len(loops))]
    size = np.zeros(len(ids))
    for loop in new_loops:
        length = np.linalg.norm(xy[np.roll(loop, -1)] - xy[loop], axis=1)
        size[loop] = 0.5 * (length + np.roll(length, 1))
    return Polygon(xy, new_loops, np.vstack([ids, ids]), np.zeros(len(ids)), tags, size)


@dataclass(frozen=True)
class SizeRule:
    """The target size field S(x) of a run (module doc): Δ₀ and N₀ of its initial mesh."""

    initial: float  # Δ₀ [m]
    nodes: int  # N₀

    @classmethod
    def of(cls, mesh: MeshTri) -> SizeRule:
        """Δ₀ = √(DENSITY A / N₀): the side at which the mesh's area A holds its N₀ vertices."""
        spacing = float(np.sqrt(DENSITY * np.sum(_areas(mesh)) / mesh.nvertices))
        return cls(spacing, int(mesh.nvertices))

    def sizes(self, mesh: MeshTri, poly: Polygon, points: NDArray) -> NDArray:
        """S at ``points`` (m, 2) for the film bounded by ``poly`` on ``mesh``'s domain."""
        free = poly.tags == "free"
        free = free | np.roll(free, 1) if free.any() else np.ones(len(poly.xy), dtype=bool)
        surface = SimpleNamespace(nodes=poly.xy[free], node_flags=np.full(free.sum(), ON_FREE))

        def raw(x):
            h = film_thickness(surface, x[:, 0], np.full(len(x), self.initial))
            return np.clip(np.maximum(h, x[:, 1]) / LAYERS, FLOOR * self.initial, self.initial)

        # the vertex count that field needs on the mesh's domain, from its vertices' shares
        share = np.bincount(mesh.t.ravel(), np.repeat(_areas(mesh) / 3.0, 3), mesh.nvertices)
        count = DENSITY * float(np.sum(share / raw(mesh.p.T) ** 2))
        return raw(points) * max(1.0, np.sqrt(count / (BUDGET * self.nodes)))


def _areas(mesh: MeshTri) -> NDArray:
    return np.abs(signed_areas(mesh.p, mesh.t))


def resampled(
    mesh: MeshTri, poly: Polygon, rule: SizeRule, on_plate: NDArray[np.bool_]
) -> tuple[Polygon, NDArray[np.bool_], float, int]:
    """``poly`` (every boundary vertex of ``mesh``, ``mesh_polygon``) resampled against ``rule``
    (module doc); ``on_plate`` flags ``mesh``'s plate vertices.

    Returns the new polygon (its target sizes set), which of its vertices are on the plate, the
    relative change of volume its edits made before ``restore_volume`` put it back, and how
    many overhanging noses touched down (``_untangled``).
    """
    volume = poly.volume()
    size = rule.sizes(mesh, poly, poly.xy)
    plate = on_plate[poly.ends[0]].copy()
    poly, retired = _landed(poly, plate, size)
    pieces = [_resampled_loop(poly, loop, size, retired) for loop in poly.loops]
    loops, start = [], 0
    for piece in pieces:
        loops.append(np.arange(start, start + len(piece)))
        start += len(piece)
    keys = np.concatenate(pieces) if pieces else np.zeros(0, dtype=int)
    # a vertex is (i, j, m, n): m/n of the way along the old edge from vertex i to vertex j
    i, j, m, n = keys.T
    s = m / n
    xy = (1.0 - s)[:, None] * poly.xy[i] + s[:, None] * poly.xy[j]
    ends = np.vstack([poly.ends[0, i], np.where(m == 0, poly.ends[0, i], poly.ends[0, j])])
    new = Polygon(xy, loops, ends, s, poly.tags[i], np.zeros(len(i)))
    new_plate = plate[i] & ((m == 0) | plate[j])
    new, new_plate, overhangs = _untangled(new, new_plate)
    change = new.volume() / volume - 1.0
    incoming = np.concatenate([np.roll(new.tags[loop], 1) for loop in new.loops])
    free = (new.tags == "free") & (incoming == "free") & ~new_plate
    if free.any() and change != 0.0:
        xy = restore_volume(new.xy, new.edges(), volume, free.astype(float), np.zeros_like(free))
        new = replace(new, xy=xy)
    return replace(new, size=rule.sizes(mesh, poly, new.xy)), new_plate, float(change), overhangs


def _resampled_loop(poly: Polygon, loop: NDArray, size: NDArray, retired: NDArray) -> NDArray:
    """Rows (i, j, m, n) of the new vertices of one loop (``resampled``): the ``retired``
    contact vertices (not corners) and short runs removed, then long edges between two old
    neighbours split into n equal pieces."""
    tags = poly.tags[loop]
    corner = tags != np.roll(tags, 1)
    if not corner.any():
        corner[0] = True
    xy = poly.xy[loop]
    kept = [k for k in range(len(loop)) if corner[k] or not retired[loop[k]]]
    for _ in range(8):  # passes until no vertex is removed (each removes at most every other)
        out, removed, last_removed = [], False, True
        for pos, k in enumerate(kept):
            prev, nxt = kept[pos - 1], kept[(pos + 1) % len(kept)]
            span = np.linalg.norm(xy[k] - xy[prev]) + np.linalg.norm(xy[nxt] - xy[k])
            if not corner[k] and not last_removed and span < MERGE * size[loop[k]]:
                removed = last_removed = True
                continue
            out.append(k)
            last_removed = False
        kept = out
        if not removed or len(kept) <= 3:
            break
    rows = []
    for pos, k in enumerate(kept):
        nxt = kept[(pos + 1) % len(kept)]
        rows.append((loop[k], loop[k], 0, 1))
        if nxt != (k + 1) % len(loop):
            continue  # a chord over removed vertices: not split
        mean = 0.5 * (size[loop[k]] + size[loop[nxt]])
        pieces = int(np.ceil(np.linalg.norm(xy[nxt] - xy[k]) / mean))
        if np.linalg.norm(xy[nxt] - xy[k]) > SPLIT * mean and pieces > 1:
            rows.extend((loop[k], loop[nxt], q, pieces) for q in range(1, pieces))
    return np.array(rows, dtype=np.int64)


def _landed(poly: Polygon, plate: NDArray, size: NDArray) -> tuple[Polygon, NDArray]:
    """``poly`` with the free vertices past a contact vertex, and low enough, on the plate
    (module doc); ``plate`` is updated in place, their edges on the plate tagged so. Also
    returns which vertices are retired: the contact vertices a landing crowds."""
    domain = SimpleNamespace(boundary_edges=poly.edges())  # what the cloud's rule reads
    x, c, u = contact_line_landings(poly.xy, domain, plate, size)
    retired = np.zeros(len(poly.xy), dtype=bool)
    if not x.size:
        return poly, retired
    retired[c[crowds_contact(u, poly.xy[c, 0], size[c])]] = True
    xy, tags = poly.xy.copy(), poly.tags.copy()
    xy[x] = np.column_stack([u, np.zeros(x.size)])
    plate[x] = True
    for loop in poly.loops:
        tags[loop[plate[loop] & plate[np.roll(loop, -1)]]] = "plate"
    return replace(poly, xy=xy, tags=tags), retired


def _untangled(poly: Polygon, plate: NDArray[np.bool_]) -> tuple[Polygon, NDArray[np.bool_], int]:
    """``poly`` with every crossing of two free edges of one loop cut out (module doc): the loop
    is split at the crossing point X and its part with fewer vertices dropped, so a nose that
    has rolled onto the film closes the air under it; ``resampled`` then restores the volume.
    X takes the transfer coordinates (``ends``, ``s``) of the nearer end of the edge it cuts.
    Returns the polygon, its plate flags and the number of cuts."""
    cuts = 0
    while True:
        e = poly.edges()
        i, j = crossing_pairs(poly.xy[e], depth=0.0)
        loop_of = np.concatenate([np.full(len(loop), k) for k, loop in enumerate(poly.loops)])
        ok = (poly.tags[e[i, 0]] == "free") & (poly.tags[e[j, 0]] == "free")
        ok &= loop_of[e[i, 0]] == loop_of[e[j, 0]]
        if not ok.any() or cuts == MAX_CUTS:
            return poly, plate, cuts
        first, second = sorted((int(i[ok][0]), int(j[ok][0])))
        k = loop_of[e[first, 0]]
        loop = poly.loops[k]
        p, q = (np.flatnonzero(loop == e[g, 0])[0] for g in (first, second))
        a, b = poly.xy[loop[p]], poly.xy[loop[(p + 1) % len(loop)]]
        c, d = poly.xy[loop[q]], poly.xy[loop[(q + 1) % len(loop)]]
        t = _cross(c - a, d - c) / _cross(b - a, d - c)  # X = a + t (b − a)
        inner = loop[p + 1 : q + 1]
        if len(inner) <= len(loop) - len(inner):
            kept, tag = np.concatenate([loop[: p + 1], [-1], loop[q + 1 :]]), poly.tags[loop[q]]
        else:
            kept, tag = np.concatenate([[-1], inner]), poly.tags[loop[p]]
        near = loop[p] if t < 0.5 else loop[(p + 1) % len(loop)]
        loops = [*poly.loops[:k], kept, *poly.loops[k + 1 :]]
        order = np.concatenate(loops)
        order = np.where(order < 0, len(poly.xy), order)  # X goes after the old vertices
        xy = np.vstack([poly.xy, a + t * (b - a)])[order]
        ends = np.column_stack([poly.ends, poly.ends[:, near]])[:, order]
        s = np.append(poly.s, poly.s[near])[order]
        tags = np.append(poly.tags, tag)[order]
        size = np.append(poly.size, poly.size[near])[order]
        plate = np.append(plate, False)[order]
        offsets = np.cumsum([0] + [len(loop) for loop in loops])
        loops = [np.arange(offsets[m], offsets[m + 1]) for m in range(len(loops))]
        poly = Polygon(xy, loops, ends, s, tags, size)
        cuts += 1


def _cross(u: NDArray, v: NDArray) -> float:
    return float(u[0] * v[1] - u[1] * v[0])
