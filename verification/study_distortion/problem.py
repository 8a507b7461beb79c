"""The flat-film problem of the distortion study and the two distortions applied to its nodes."""

from __future__ import annotations

import numpy as np

from nem.exact_solutions import flat_film
from nem.geometry.boundary import rectangle_sides
from verification.methods import Problem

R, H = 2e-3, 1e-3
ETA, RHO, OMEGA = 10.0, 1150.0, 209.44
EXACT = flat_film(H, eta=ETA, density=RHO, omega=OMEGA)


def centrifugal(r, z):
    return RHO * OMEGA**2 * r, np.zeros_like(r)


PROBLEM = Problem(
    "flat_film",
    R,
    H,
    EXACT,
    {"plate": "dirichlet", "axis": "symmetry", "top": "traction", "lateral": "traction"},
    body_force=centrifugal,
)


def shear(gamma: float):
    """r' = r + γ (z/H) R sin(π r/R) / π: sides stay, ∂r'/∂r ≥ 1 − γ (invertible for γ < 1)."""

    def move(p):
        q = p.copy()
        q[:, 0] = p[:, 0] + gamma * (p[:, 1] / H) * R * np.sin(np.pi * p[:, 0] / R) / np.pi
        q[:, 0] = np.clip(q[:, 0], 0.0, R)  # sin(π) is 1e-16, not 0: keep r = R nodes on r = R
        return q

    return move


def jitter(amplitude: float, h: float, seed: int = 1):
    """Interior nodes moved by a uniform offset in [−amplitude h, amplitude h]²; fixed seed."""

    def move(p):
        q = p.copy()
        inner = ~np.logical_or.reduce(list(rectangle_sides(p, R, H).values()))
        rng = np.random.default_rng(seed)
        q[inner] += rng.uniform(-amplitude * h, amplitude * h, (int(inner.sum()), 2))
        return q

    return move
