"""The cloud's edits in a step: node insertion and removal applied to the stepper's state.

``nem.solver.cloud`` plans them (pure functions of arrays); :class:`CloudEdits` carries them out
on the per-node arrays of the cloud layer, ``nem.solver.cloud_stepper.CloudStepper``, which
inherits it. It reads the
stepper's ``scene``, ``nodes``, ``target``, ``a``, ``layers``, ``inside``, the boundary masks
``on_plate``, ``on_axis``, ``on_lateral``, the step's carried boundary ``region``
(``nem.carried_region``) and what the nodes carry of the last solves (``HISTORIES``), and
updates them and ``cloud_record``; its ``_alpha_shape`` (the fluid
domain of a cloud, or BlowUp) is also the stepper's.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from nem.errors import BlowUp, InputError
from nem.geometry.alpha_shape import AlphaShape, alpha_shape
from nem.interp import sibson
from nem.solver import cloud
from nem.solver.contact import CROWD_SPACINGS, contact_line_landings
from nem.solver.volume import polygon_volume

# Per-node arrays that insertion extends and removal thins (and the HISTORIES).
NODE_ARRAYS = ("nodes", "inside", "a", "layers", "target", "on_plate", "on_axis", "on_lateral")
# What the nodes carry of the last solves (inertia.VelocityHistory): velocities, gradients (ab2).
HISTORIES = ("history", "gradient_history")
# A removal that changes the fluid volume by more than this fraction is undone: removing an
# interior, plate or axis node changes nothing unless the α-shape drops a triangle.
REMOVAL_VOLUME_RTOL = 1e-4


def cloud_record() -> dict:
    """What one step did to the cloud, and the volume change [m³] it split into: the move
    (the volume inside the last domain's boundary, carried: its triangles' signed volumes, so
    a triangle the move inverted counts negative), its correction (``time.volume_correction``), the
    contact-line landings (zero but for round-off:
    they keep the volume by construction), the removal, and the rest (the new α-shape keeps
    other triangles: re-triangulation, insertion, the changed spacing); nothing yet.
    """
    return {
        "n_inserted": 0,
        "n_removed": 0,
        "n_contact": 0,
        "volume_moved": 0.0,
        "volume_corrected": 0.0,
        "volume_contact": 0.0,
        "volume_removed": 0.0,
        "volume_remeshed": 0.0,
    }


class CloudEdits:
    """Insertion and removal of nodes on a ``NemStepper`` (see the module docstring)."""

    def _shape(self, nodes: NDArray, target: NDArray, inside: NDArray | None) -> AlphaShape:
        """``alpha_shape`` of a cloud against its target spacing, remembered for the last
        inputs (compared by value): a step asks for the same cloud's shape up to three times
        (the check after an insertion, the removal's "before", the solve), and each is a
        Delaunay triangulation."""
        region = self.region if inside is not None else None  # the region needs the inside
        memo = self._shape_memo
        if (
            memo is not None
            and all(map(_same, memo[:3], (nodes, target, inside)))
            and memo[4] is region
        ):
            return memo[3]
        o = self.scene.nem
        domain = alpha_shape(nodes, o.alpha, spacing=target, inside=inside, region=region)
        self._shape_memo = (
            *(None if a is None else a.copy() for a in (nodes, target, inside)),
            domain,
            region,
        )
        return domain

    def _alpha_shape(
        self, nodes: NDArray, target: NDArray, inside: NDArray | None = None
    ) -> AlphaShape:
        """α-shape of ``nodes`` against their target spacing; BlowUp if the film tore."""
        try:
            domain = self._shape(nodes, target, inside)
        except InputError as exc:
            raise BlowUp(f"α-shape failed: {exc}") from exc
        if len(domain.orphans):
            raise BlowUp(
                f"α-shape left {len(domain.orphans)} node(s) outside the fluid "
                f"(first: {int(domain.orphans[0])}); "
                f"the film tore at α = {self.scene.nem.alpha}"
            )
        return domain

    def _split_long_edges(self, start: NDArray, start_domain: AlphaShape) -> None:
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
        follows sees it as the split did.
        """
        o = self.scene.nem
        crowd = o.remove_length if o.remove_length > 0.0 else cloud.MIN_INSERT_SPACING
        # with removal on, an axis midpoint is judged against the axis alone (split_plan)
        on_axis = self.on_axis if o.remove_length > 0.0 else None
        plan = cloud.split_plan(
            start_domain.triangles, self.nodes, self.target, o.split_length, crowd, on_axis
        )
        i, j = plan.i, plan.j
        if not len(i):
            return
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
        n = len(self.nodes)
        self.nodes = np.concatenate([self.nodes, 0.5 * (self.nodes[i] + self.nodes[j])])
        self.a = np.concatenate([self.a, (weights @ self.a.reshape(n, 9)).reshape(-1, 3, 3)])
        self.layers = np.concatenate([self.layers, weights @ self.layers])
        self.target = np.concatenate([self.target, 0.5 * (self.target[i] + self.target[j])])
        for name in HISTORIES:
            if getattr(self, name) is not None:
                setattr(self, name, getattr(self, name).appended(weights))
        for flag in ("on_plate", "on_axis", "on_lateral", "inside"):
            mask = getattr(self, flag)
            if mask is not None:
                setattr(self, flag, np.concatenate([mask, mask[i] & mask[j]]))
        if self.inside is not None:
            self._drop_tearing_surface_nodes(n)
        self.cloud_record = {**self.cloud_record, "n_inserted": len(self.nodes) - n}

    def _drop_tearing_surface_nodes(self, n: int) -> None:
        """Undo the new nodes on free-surface edges (from index ``n`` on) if the α-shape of the
        enlarged cloud leaves a node out: a midpoint on the surface changes the Delaunay
        triangles of its neighbours, and a surface node may lose all of them (at a rolled rim).
        New nodes inside the fluid keep their triangles anyway.
        """
        domain = self._shape(self.nodes, self.target, self.inside)
        if not len(domain.orphans):
            return
        keep = np.ones(len(self.nodes), dtype=bool)
        keep[n:] = self.inside[n:]
        self._keep_nodes(keep)

    def _keep_nodes(self, keep: NDArray) -> None:
        """Thin every per-node array (and the HISTORIES) to the nodes in ``keep``."""
        for name in NODE_ARRAYS:
            if getattr(self, name) is not None:
                setattr(self, name, getattr(self, name)[keep])
        for name in HISTORIES:
            if getattr(self, name) is not None:
                setattr(self, name, getattr(self, name).kept(keep))

    def _advance_contact_line(self, start_domain: AlphaShape) -> NDArray:
        """Land the rolling nodes at the contact lines (``contact.contact_line_landings``).

        A landed node is a plate node and the new contact node. The old contact node, now
        between two plate nodes, is returned for removal when the landing point is closer to it
        than CROWD_SPACINGS initial spacings (the two would nearly coincide), unless it is also
        on the axis. The volume of the boundary polygon the step started from, moved, changes by
        round-off only; that change is recorded (``volume_contact``).

        Only where the cloud follows the film (``nem.spacing = "local"``): s_z then measures the
        layer nearest the plate. With one spacing everywhere, a spreading lamella thinner than
        half of it lands node by node, each pulled back up to 1.2 spacings towards the contact
        node, until the tip hangs with no plate node under it and the α-shape orphans it (the
        impact's Reynolds sweep, ``impact.sweep.*``). Contact there is ``contact.land``'s.
        """
        if not self.spacing_rule.local:
            return np.zeros(0, dtype=np.intp)
        x, c, u = contact_line_landings(self.nodes, start_domain, self.on_plate, self.target[:, 1])
        if not len(x):
            return np.zeros(0, dtype=np.intp)
        edges = start_domain.boundary_edges
        before = polygon_volume(self.nodes, edges)
        self.nodes[x] = np.column_stack([u, np.zeros(len(x))])
        self.on_plate = self.on_plate.copy()
        self.on_plate[x] = True
        self.cloud_record = {
            **self.cloud_record,
            "n_contact": len(x),
            "volume_contact": polygon_volume(self.nodes, edges) - before,
        }
        close = np.abs(u - self.nodes[c, 0]) < CROWD_SPACINGS * self.spacing
        return c[close & ~self.on_axis[c]]

    def _remove_crowded(self, start_domain: AlphaShape, waiting: NDArray, retired: NDArray) -> None:
        """Remove one node of each pair closer than ``nem.remove_length`` local spacings, and
        the ``waiting`` nodes (``contact.land``) inside the fluid: such a node has reached the
        plate where a plate node already is, so it merges into it (left waiting above a
        stagnation point, nodes pile up on the axis until two nearly coincide and the solve goes
        unstable). A waiting free-surface node stays: the
        surface is its polygon. The ``retired`` contact nodes (``_advance_contact_line``) go too.

        Which one (an interior, plate or axis node; never a corner, never a free-surface node)
        is ``cloud.removal_plan``'s choice. The removal is undone for this step if the α-shape
        of the thinned cloud leaves a node out, opens a hole (more free edges) or changes the
        fluid volume by more than REMOVAL_VOLUME_RTOL; its volume change is recorded. (The
        cloud before the removal may itself leave a crowded node out: that is what it cures.)
        """
        n = len(self.nodes)
        # boundary bits: the last domain's for the old nodes, the masks for the new ones (a
        # new node on the free surface is not known to be there yet: it is kept as interior
        # only if its partner is interior too, see removal_plan)
        bits = np.zeros(n, dtype=np.int64)
        bits[: len(start_domain.nodes)] = start_domain.node_flags
        bits |= cloud.ON_LATERAL * self.on_lateral
        bits |= cloud.ON_PLATE * self.on_plate | cloud.ON_AXIS * self.on_axis
        gone = cloud.removal_plan(self.nodes, self.target, bits, self.scene.nem.remove_length)
        merged = waiting[(bits[waiting] & (cloud.ON_FREE | cloud.ON_LATERAL)) == 0]
        gone = np.union1d(np.union1d(gone, merged), retired).astype(np.intp)
        if not len(gone):
            return
        keep = np.ones(n, dtype=bool)
        keep[gone] = False
        inside = self.inside
        before = self._shape(self.nodes, self.target, inside)
        try:
            after = self._alpha_shape(
                self.nodes[keep], self.target[keep], None if inside is None else inside[keep]
            )
        except BlowUp:
            return  # it would tear the film: keep the crowded nodes this step
        change = after.volume - before.volume
        if abs(change) > REMOVAL_VOLUME_RTOL * before.volume or cloud.free_edge_count(
            after
        ) > cloud.free_edge_count(before):
            return
        self._keep_nodes(keep)
        self.cloud_record = {
            **self.cloud_record,
            "n_removed": len(gone),
            "volume_removed": float(change),
        }


def _same(a: NDArray | None, b: NDArray | None) -> bool:
    """Both None, or arrays of one shape and equal values."""
    if a is None or b is None:
        return a is b
    return a.shape == b.shape and bool(np.array_equal(a, b))
