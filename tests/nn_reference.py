"""Slow, independent natural-neighbour coordinates for the tests: clipped Voronoi polygons.

No triangulation and no circumcircles: the Voronoi cell of x among the nodes is a big box clipped
by the half-planes {y : |y - x| <= |y - x_J|} (Sutherland–Hodgman), each edge labelled with the
node whose bisector made it. Sibson: A_I = area of that cell clipped further to the old cell of
node I. Laplace: s_I = total length of the edges labelled I, φ_I ∝ s_I / |x - x_I|.
"""

from __future__ import annotations

import numpy as np

BOX = -1  # label of the edges of the initial box


def _clip(poly: list, labels: list, normal: np.ndarray, offset: float, label: int):
    """Keep {y : normal · y <= offset} of a convex polygon; labels[i] is edge i -> i+1."""
    out, out_labels = [], []
    n = len(poly)
    for i in range(n):
        s, e, lab = poly[i], poly[(i + 1) % n], labels[i]
        s_in = normal @ s <= offset
        e_in = normal @ e <= offset
        if s_in:
            out.append(s)
            out_labels.append(lab)
        if s_in != e_in:
            t = (offset - normal @ s) / (normal @ (e - s))
            out.append(s + t * (e - s))
            out_labels.append(label if s_in else lab)
    return out, out_labels


def _closer(p: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, float]:
    """Half-plane {y : |y - p| <= |y - q|} as (normal, offset)."""
    return 2.0 * (q - p), float(q @ q - p @ p)


def voronoi_cell(site: np.ndarray, others: np.ndarray, box: float):
    """Labelled Voronoi cell of `site` against `others` (rows), inside [-box, box]²."""
    poly = [np.array(c, dtype=float) for c in ((-box, -box), (box, -box), (box, box), (-box, box))]
    labels = [BOX] * 4
    for j, q in enumerate(others):
        if len(poly):
            poly, labels = _clip(poly, labels, *_closer(site, q), j)
    return poly, labels


def _area(poly: list) -> float:
    if len(poly) < 3:
        return 0.0
    p = np.array(poly)
    return 0.5 * float(np.sum(p[:, 0] * np.roll(p[:, 1], -1) - p[:, 1] * np.roll(p[:, 0], -1)))


def _nearest(nodes: np.ndarray, x: np.ndarray, k: int) -> np.ndarray:
    """Indices of the k nodes nearest to x: the only ones that can shape its cell here."""
    return np.argsort(np.hypot(*(nodes - x).T))[:k]


def sibson_reference(nodes: np.ndarray, x: np.ndarray, box: float = 1e3, k: int = 40):
    """Sibson coordinates of one point x, shape (n,), from its k nearest nodes."""
    near = _nearest(nodes, x, k)
    out = np.zeros(len(nodes))
    out[near] = _sibson(nodes[near], x, box)
    return out


def laplace_reference(nodes: np.ndarray, x: np.ndarray, box: float = 1e3, k: int = 40):
    """Laplace coordinates of one point x, shape (n,), from its k nearest nodes."""
    near = _nearest(nodes, x, k)
    out = np.zeros(len(nodes))
    out[near] = _laplace(nodes[near], x, box)
    return out


def _sibson(nodes: np.ndarray, x: np.ndarray, box: float) -> np.ndarray:
    cell, labels = voronoi_cell(x, nodes, box)
    assert BOX not in labels, "the cell of x reaches the box: x is not inside the hull"
    area = np.zeros(len(nodes))
    for i in set(labels):
        poly, lab = cell, list(labels)
        for j, q in enumerate(nodes):
            if j != i and len(poly):
                poly, lab = _clip(poly, lab, *_closer(nodes[i], q), -2)
        area[i] = _area(poly)
    return area / area.sum()


def _laplace(nodes: np.ndarray, x: np.ndarray, box: float) -> np.ndarray:
    cell, labels = voronoi_cell(x, nodes, box)
    assert BOX not in labels, "the cell of x reaches the box: x is not inside the hull"
    weight = np.zeros(len(nodes))
    for i, lab in enumerate(labels):
        edge = cell[(i + 1) % len(cell)] - cell[i]
        weight[lab] += np.hypot(*edge) / np.hypot(*(nodes[lab] - x))
    return weight / weight.sum()
