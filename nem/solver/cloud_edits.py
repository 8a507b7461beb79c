"""The cloud's edits in a step: the carried region, contact-line landing, insertion, removal.

``nem.solver.cloud`` plans them (pure functions of arrays); :class:`CloudEdits`, a component
of the cloud layer (``nem.solver.cloud_stepper.CloudStepper`` owns one), carries them out. It
holds the settings they need (``nem.alpha``, ``nem.split_length``, ``nem.remove_length``,
``nem.carried_region``, the spacing rule, Δ₀) and the last α-shape it built; each edit takes
the per-node state (:class:`NodeState`) and the step's carried boundary ``region`` and returns
the edited state with what it adds to the step's ``cloud_record``. Its ``alpha_shape`` (the
fluid domain of a cloud, or BlowUp) is also the stepper's.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from nem.errors import BlowUp, InputError, StepRejected
from nem.geometry.alpha_shape import AlphaShape, alpha_shape
from nem.geometry.polygon import crosses_itself, small_pockets
from nem.interp import sibson
from nem.scene.schema import NemOptions
from nem.solver import cloud
from nem.solver.contact import (
    contact_line_landings,
    crowds_contact,
    overhang_landings,
    plate_notches,
    shortcut_boundary,
)
from nem.solver.inertia import VelocityHistory
from nem.solver.timestep import RETRY_FACTOR
from nem.solver.volume import polygon_volume

# Per-node arrays that insertion extends and removal thins (and the HISTORIES).
NODE_ARRAYS = ("nodes", "inside", "a", "layers", "target", "on_plate", "on_axis", "on_lateral")
BOUNDARY_FLAGS = ("on_plate", "on_axis", "on_lateral", "inside")
# What the nodes carry of the last solves (inertia.VelocityHistory): velocities, gradients (ab2).
HISTORIES = ("history", "gradient_history")
# A removal that changes the fluid volume by more than this fraction is undone: removing an
# interior, plate or axis node changes nothing unless the α-shape drops a triangle.
REMOVAL_VOLUME_RTOL = 1e-4
# With nem.carried_region a pocket of air (a clockwise loop of the boundary) smaller than this
# many target cells s_r s_z is closed: the carried boundary never closes one by itself, so a
# trapped pocket would only shrink until its triangles degenerate, and a cloud does not resolve
# a pocket smaller than its cells.
POCKET_CELLS = 0.1


def cloud_record() -> dict:
    """What one step did to the cloud, and the volume change [m³] it split into: the move
    (the volume inside the last domain's boundary, carried: its triangles' signed volumes, so
    a triangle the move inverted counts negative), its correction (``time.volume_correction``), the
    contact-line landings (zero but for round-off: they keep the volume by construction), notch
    closures (``contact.plate_notches``) and overhangs touched down (the air they close,
    ``contact.overhang_landings``), the removal, and the rest (the new α-shape keeps
    other triangles: re-triangulation, insertion, the changed spacing); nothing yet.
    """
    return {
        "n_inserted": 0,
        "n_removed": 0,
        "n_contact": 0,
        "n_notch": 0,
        "n_overhang": 0,
        "volume_moved": 0.0,
        "volume_corrected": 0.0,
        "volume_contact": 0.0,
        "volume_removed": 0.0,
        "volume_remeshed": 0.0,
    }


@dataclass(frozen=True)
class NodeState:
    """The per-node state of the cloud the edits change: positions, interior mask (None until
    the first local-spacing solve), orientation a, layer counts (None until the first solve),
    target spacings, boundary masks, and what the nodes carry of the last solves (HISTORIES,
    None when not carried)."""

    nodes: NDArray
    inside: NDArray | None
    a: NDArray
    layers: NDArray | None
    target: NDArray
    on_plate: NDArray
    on_axis: NDArray
    on_lateral: NDArray
    history: VelocityHistory | None
    gradient_history: VelocityHistory | None

    def kept(self, keep: NDArray) -> NodeState:
        """The state of the nodes in ``keep`` (a mask) only."""
        thinned = {name: getattr(self, name) for name in (*NODE_ARRAYS, *HISTORIES)}
        for name in NODE_ARRAYS:
            if thinned[name] is not None:
                thinned[name] = thinned[name][keep]
        for name in HISTORIES:
            if thinned[name] is not None:
                thinned[name] = thinned[name].kept(keep)
        return replace(self, **thinned)


#: With ``nem.metric = "spacing"`` the metric's aspect m_r/m_z (or m_z/m_r) is capped here: the
#: film's median spacing is not the rim's, whose s_z is the cloud's largest, and a metric as
#: stretched as the thinnest film makes the rim a cloud stretched the other way, where a
#: contact-line node can hang by a sliver (``python -m verification.spin_refinement nem 500
#: --set suspension.Np=0 --set nem.metric=spacing`` shows it with the cap lifted).
METRIC_MAX_ASPECT = 10.0


class CloudEdits:
    """Insertion, contact-line landing and removal of nodes (see the module docstring).

    Parameters
    ----------
    options
        The scene's ``[nem]`` table: ``alpha``, ``split_length``, ``remove_length``,
        ``carried_region``, ``metric`` (``"spacing"``: every α-shape is triangulated in the
        coordinates (r/m_r, z/m_z), m the median target spacing, so that a cloud stretched
        like its film is triangulated, and its natural neighbours taken, as the isotropic cloud
        it is in those units: ``tests/test_metric.py``).
    local
        True where the cloud follows the film (``nem.spacing = "local"``).
    spacing
        The initial spacing Δ₀ [m].
    """

    def __init__(self, options: NemOptions, *, local: bool, spacing: float):
        self.alpha = options.alpha
        self.split_length = options.split_length
        self.remove_length = options.remove_length
        self.carried = options.carried_region
        self.metric = options.metric
        self.local = local
        self.spacing = spacing
        # the last α-shape and the (nodes, target, inside, region) it was built from
        self._memo: tuple | None = None

    def shape(
        self,
        nodes: NDArray,
        target: NDArray,
        inside: NDArray | None,
        region: NDArray | None = None,
    ) -> AlphaShape:
        """``alpha_shape`` of a cloud against its target spacing, remembered for the last
        inputs (compared by value; the region by identity): a step asks for the same cloud's
        shape up to three times (the check after an insertion, the removal's "before", the
        solve), and each is a Delaunay triangulation. BlowUp where nodes (nearly) coincide."""
        region = region if inside is not None else None  # the region needs the inside
        memo = self._memo
        if (
            memo is not None
            and all(map(_same, memo[:3], (nodes, target, inside)))
            and memo[4] is region
        ):
            return memo[3]
        metric = None
        if self.metric == "spacing":  # the α-criterion is the same in the scaled coordinates
            metric = np.median(target, axis=0)
            metric = np.maximum(metric, metric[::-1] / METRIC_MAX_ASPECT)
        try:
            domain = alpha_shape(
                nodes, self.alpha, spacing=target, inside=inside, region=region, metric=metric
            )
        except InputError as exc:  # coincident nodes: the step fails (and may be retried)
            raise BlowUp(f"α-shape failed: {exc}") from exc
        self._memo = (
            *(None if a is None else a.copy() for a in (nodes, target, inside)),
            domain,
            region,
        )
        return domain

    def alpha_shape(
        self,
        nodes: NDArray,
        target: NDArray,
        inside: NDArray | None = None,
        region: NDArray | None = None,
    ) -> AlphaShape:
        """α-shape of ``nodes`` against their target spacing; BlowUp if the film tore."""
        domain = self.shape(nodes, target, inside, region)
        if len(domain.orphans):
            raise BlowUp(
                f"α-shape left {len(domain.orphans)} node(s) outside the fluid "
                f"(first: {int(domain.orphans[0])}); "
                f"the film tore at α = {self.alpha}"
            )
        return domain

    def carried_region(
        self,
        start_domain: AlphaShape,
        nodes: NDArray,
        target: NDArray,
        dt: float,
        moved: NDArray,
        boundary: NDArray | None = None,
    ) -> NDArray | None:
        """With ``nem.carried_region``: the last domain's boundary at the positions ``nodes`` is
        the fluid region the next α-shapes of this step keep (``alpha_shape(region=...)``);
        None without it.

        A step whose boundary crosses itself under the move ``moved`` = start + Δt v is refused
        (StepRejected): the even–odd rule would count a loop the move turned over as fluid. The
        snaps that follow the move at any Δt (a node put on the plate or on the axis, a
        contact-line landing, the volume correction) are not judged: a step that only they
        make cross would be refused at every Δt.
        Pockets of air smaller than POCKET_CELLS target cells (``target``) are left out of the
        region: they close (``polygon.small_pockets``). ``boundary`` is that boundary with the
        overhangs that touched down closed (``advance_contact_line``): the region is it.
        """
        if not self.carried:
            return None
        cell = np.prod(target, axis=1)

        def without_pockets(edges: NDArray) -> NDArray:
            return edges[~small_pockets(start_domain.nodes, edges, cell, POCKET_CELLS)]

        edges = without_pockets(start_domain.boundary_edges)
        if crosses_itself(moved[edges]):
            raise StepRejected(
                f"the carried boundary crosses itself in a step of {dt:g} s: "
                "the step is too long for the rim",
                RETRY_FACTOR * dt,
            )
        if boundary is not None:
            edges = without_pockets(boundary)
        return nodes[edges]

    def split_long_edges(
        self,
        state: NodeState,
        start: NDArray,
        start_domain: AlphaShape,
        region: NDArray | None = None,
    ) -> tuple[NodeState, dict]:
        """Insert a node at the midpoint of every material edge stretched too far.

        The edges are those of the last step's α-shape triangles, carried by the moving nodes
        (a midpoint lies in the fluid), measured in local target spacings. Lagrangian nodes
        spread radially while the film thins; without new nodes the stretched triangles outgrow
        α and the film tears (PFEM practice, DESIGN §3). A new node takes a and the layer count
        by Sibson interpolation at the material point it is, on the domain
        the step started from (a convex combination: a stays symmetric, of unit trace and
        positive semi-definite), what it carries of the last solves (HISTORIES) the same way,
        and the boundary flags its two ends share. Its target spacing until the next solve is
        the mean of its ends', the one ``split_plan`` measured it with: the removal that
        follows sees it as the split did. Returns the state and ``n_inserted``.
        """
        crowd = self.remove_length if self.remove_length > 0.0 else cloud.MIN_INSERT_SPACING
        # with removal on, an axis midpoint is judged against the axis alone (split_plan)
        on_axis = state.on_axis if self.remove_length > 0.0 else None
        plan = cloud.split_plan(
            start_domain.triangles, state.nodes, state.target, self.split_length, crowd, on_axis
        )
        i, j = plan.i, plan.j
        if not len(i):
            return state, {}
        try:
            weights = sibson(
                start,
                0.5 * (start[i] + start[j]),
                start_domain,
                containing=plan.owner,
                gradients=False,
            ).values
        except InputError as exc:
            raise BlowUp(f"interpolation onto new nodes failed: {exc}") from exc
        n = len(state.nodes)
        grown = {
            "nodes": np.concatenate([state.nodes, 0.5 * (state.nodes[i] + state.nodes[j])]),
            "a": np.concatenate([state.a, (weights @ state.a.reshape(n, 9)).reshape(-1, 3, 3)]),
            "layers": np.concatenate([state.layers, weights @ state.layers]),
            "target": np.concatenate([state.target, 0.5 * (state.target[i] + state.target[j])]),
        }
        for name in HISTORIES:
            if getattr(state, name) is not None:
                grown[name] = getattr(state, name).appended(weights)
        for flag in BOUNDARY_FLAGS:
            mask = getattr(state, flag)
            if mask is not None:
                grown[flag] = np.concatenate([mask, mask[i] & mask[j]])
        state = replace(state, **grown)
        if state.inside is not None:
            state = self._drop_tearing_surface_nodes(state, n, region)
        return state, {"n_inserted": len(state.nodes) - n}

    def _drop_tearing_surface_nodes(
        self, state: NodeState, n: int, region: NDArray | None
    ) -> NodeState:
        """Undo the new nodes on free-surface edges (from index ``n`` on) if the α-shape of the
        enlarged cloud leaves a node out: a midpoint on the surface changes the Delaunay
        triangles of its neighbours, and a surface node may lose all of them (at a rolled rim).
        New nodes inside the fluid keep their triangles anyway.
        """
        domain = self.shape(state.nodes, state.target, state.inside, region)
        if not len(domain.orphans):
            return state
        keep = np.ones(len(state.nodes), dtype=bool)
        keep[n:] = state.inside[n:]
        return state.kept(keep)

    def advance_contact_line(
        self, state: NodeState, start_domain: AlphaShape
    ) -> tuple[NodeState, NDArray, dict, NDArray | None]:
        """Land the rolling nodes at the contact lines (``contact.contact_line_landings``),
        touch the overhangs down (``contact.overhang_landings``) and close the notches of the
        boundary into the plate (``contact.plate_notches``).

        A landed node is a plate node and the new contact node. The old contact node, now
        between two plate nodes, is returned for removal when the landing point is closer to it
        than CROWD_SPACINGS initial spacings (the two would nearly coincide), unless it is also
        on the axis. A notch node lands where it is, or is returned for removal when that is
        closer than CROWD_SPACINGS initial spacings to a plate node. The volume of the boundary
        polygon the step started from, moved, changes by round-off for a contact landing and by
        the notch for a notch, and by the air it closes for an overhang; that change is recorded
        (``volume_contact``). Returns the state, the nodes to remove, the record and the
        boundary with the touched overhangs closed (None if none touched), which the step's
        carried region follows.

        Contact landings only where the cloud follows the film (``nem.spacing = "local"``): s_z
        then measures the layer nearest the plate. With one spacing everywhere, a spreading
        lamella thinner than half of it lands node by node, each pulled back up to 1.2 spacings
        towards the contact node, until the tip hangs with no plate node under it and the
        α-shape orphans it (the impact's Reynolds sweep, ``impact.sweep.*``). Contact there is
        ``contact.land``'s.
        """
        nodes, on_plate = state.nodes.copy(), state.on_plate.copy()
        spacing_z = state.target[:, 1]
        landed = retired = touched = np.zeros(0, dtype=np.intp)
        runs: list[NDArray] = []
        if self.local:
            landed, c, u = contact_line_landings(nodes, start_domain, on_plate, spacing_z)
            nodes[landed] = np.column_stack([u, np.zeros(len(landed))])
            on_plate[landed] = True
            retired = c[crowds_contact(u, nodes[c, 0], self.spacing) & ~state.on_axis[c]]
            touched, runs = overhang_landings(
                nodes, start_domain, on_plate, spacing_z, self.spacing
            )
            nodes[touched, 1] = 0.0
            on_plate[touched] = True
        notch = plate_notches(nodes, start_domain, on_plate, spacing_z)
        plate_r = nodes[on_plate, 0]
        crowded = crowds_contact(nodes[notch, 0, None], plate_r, self.spacing).any(axis=1)
        nodes[notch[~crowded], 1] = 0.0
        on_plate[notch[~crowded]] = True
        if not len(landed) and not len(notch) and not len(touched):
            return state, retired, {}, None
        edges = start_domain.boundary_edges
        boundary = shortcut_boundary(edges, runs)
        record = {
            "n_contact": len(landed),
            "n_notch": len(notch),
            "n_overhang": len(touched),
            "volume_contact": polygon_volume(nodes, boundary) - polygon_volume(state.nodes, edges),
        }
        state = replace(state, nodes=nodes, on_plate=on_plate)
        retired = np.union1d(retired, notch[crowded]).astype(np.intp)
        return state, retired, record, boundary if runs else None

    def remove_crowded(
        self,
        state: NodeState,
        start_domain: AlphaShape,
        waiting: NDArray,
        retired: NDArray,
        region: NDArray | None = None,
    ) -> tuple[NodeState, dict]:
        """Remove one node of each pair closer than ``nem.remove_length`` local spacings, the
        free-surface nodes crowded along the surface (``cloud.crowded_surface_nodes``), and
        the ``waiting`` nodes (``contact.land``) inside the fluid: such a node has reached the
        plate where a plate node already is, so it merges into it (left waiting above a
        stagnation point, nodes pile up on the axis until two nearly coincide and the solve goes
        unstable). A waiting free-surface node stays: the
        surface is its polygon. The ``retired`` contact nodes (``advance_contact_line``) go too.

        Which one (an interior, plate or axis node; never a corner, never a free-surface node)
        is ``cloud.removal_plan``'s choice. The removal is undone for this step if the α-shape
        of the thinned cloud leaves a node out, opens a hole (more free edges) or changes the
        fluid volume by more than REMOVAL_VOLUME_RTOL; its volume change is recorded. (The
        cloud before the removal may itself leave a crowded node out: that is what it cures.)
        Returns the state and the record.
        """
        n = len(state.nodes)
        # boundary bits: the last domain's for the old nodes, the masks for the new ones (a
        # new node on the free surface is not known to be there yet: it is kept as interior
        # only if its partner is interior too, see removal_plan)
        bits = np.zeros(n, dtype=np.int64)
        bits[: len(start_domain.nodes)] = start_domain.node_flags
        bits |= cloud.ON_LATERAL * state.on_lateral
        bits |= cloud.ON_PLATE * state.on_plate | cloud.ON_AXIS * state.on_axis
        gone = cloud.removal_plan(state.nodes, state.target, bits, self.remove_length)
        surface = cloud.crowded_surface_nodes(
            state.nodes, state.target, bits, start_domain.boundary_edges, self.remove_length
        )
        merged = waiting[(bits[waiting] & (cloud.ON_FREE | cloud.ON_LATERAL)) == 0]
        gone = np.union1d(np.union1d(gone, surface), np.union1d(merged, retired)).astype(np.intp)
        if not len(gone):
            return state, {}
        keep = np.ones(n, dtype=bool)
        keep[gone] = False
        inside = state.inside
        before = self.shape(state.nodes, state.target, inside, region)
        try:
            after = self.alpha_shape(
                state.nodes[keep],
                state.target[keep],
                None if inside is None else inside[keep],
                region,
            )
        except BlowUp:
            return state, {}  # it would tear the film: keep the crowded nodes this step
        change = after.volume - before.volume
        if abs(change) > REMOVAL_VOLUME_RTOL * before.volume or cloud.free_edge_count(
            after
        ) > cloud.free_edge_count(before):
            return state, {}
        return state.kept(keep), {"n_removed": len(gone), "volume_removed": float(change)}


def _same(a: NDArray | None, b: NDArray | None) -> bool:
    """Both None, or arrays of one shape and equal values."""
    if a is None or b is None:
        return a is b
    return a.shape == b.shape and bool(np.array_equal(a, b))
