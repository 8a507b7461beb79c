"""(a) shear and (b) jitter sweeps: every method on the same progressively distorted nodes."""

from __future__ import annotations

import sys
import time

import numpy as np

from fem_baseline import mesh_quality, mesh_rectangle
from nem.geometry.alpha_shape import alpha_shape
from verification.methods import FEM_METHODS, solve
from verification.study_distortion.problem import PROBLEM, H, R


def _fem_quality(kind: str, nr: int, nz: int, distort) -> tuple[float, int]:
    mesh = mesh_rectangle(R, H, nr, nz, kind)
    q = mesh_quality(distort(mesh.p.T).T, mesh.t)
    return q.min_angle_deg, q.n_inverted


def _nem_quality(nr: int, nz: int, distort) -> float:
    p = distort(mesh_rectangle(R, H, nr, nz, "structured").p.T)
    d = alpha_shape(p, 1.5)
    return mesh_quality(d.nodes.T, d.triangles.T).min_angle_deg


def sweep(report, kind: str, amplitudes, make, nz: int, methods) -> dict:
    """Errors of every method over the distortion amplitudes; figures and a table."""
    nr = round(nz * R / H)
    out = {m: [] for m in methods}
    quality = []
    for a in amplitudes:
        distort = make(a)
        q_s = _fem_quality("structured", nr, nz, distort)
        q_c = _fem_quality("criss-cross", nr, nz, distort)
        quality.append((q_s[0], q_s[1], q_c[0], q_c[1], _nem_quality(nr, nz, distort)))
        for m in methods:
            tic = time.perf_counter()
            try:
                res = solve(m, PROBLEM, nz, distort=distort)
            except Exception as exc:  # a failed solve is a result, recorded as such
                res = {"status": f"failed: {type(exc).__name__}", "velocity_l2": np.nan}
                res.update(velocity_h1=np.nan, pressure_l2=np.nan)
            out[m].append(res)
            print(
                f"  distortion {kind} {a:g} {m}: {res['status']} "
                f"v_l2={res['velocity_l2']:.3g} ({time.perf_counter() - tic:.1f} s)",
                file=sys.stderr,
                flush=True,
            )
    rows = []
    for i, a in enumerate(amplitudes):
        qs, ns, qc, nc, qn = quality[i]
        for m in methods:
            r = out[m][i]
            mq = qn if m.startswith("nem") else (qc if FEM_METHODS[m][1] == "criss-cross" else qs)
            inv = 0 if m.startswith("nem") else (nc if FEM_METHODS[m][1] == "criss-cross" else ns)
            rows.append(
                [a, m, r["status"], r["velocity_l2"], r["velocity_h1"], r["pressure_l2"], mq, inv]
            )
    report.table(
        [
            "amplitude",
            "method",
            "status",
            "velocity L2",
            "velocity H1",
            "pressure L2",
            "min angle [deg]",
            "inverted",
        ],
        rows,
    )
    summary = {}
    for m in methods:
        v = np.array([r["velocity_l2"] for r in out[m]], float)
        h1 = np.array([r["velocity_h1"] for r in out[m]], float)
        summary[m] = {
            "error_undistorted": float(v[0]),
            "error_max": float(v[-1]),
            "error_growth": float(v[-1] / v[0]),
            "h1_growth": float(h1[-1] / h1[0]),
        }
        for key, value in summary[m].items():
            report.figure(f"distortion.{kind}.{m}.{key}", value)
    qs, ns, qc, nc, qn = quality[-1]
    report.figure(f"distortion.{kind}.fem_structured.min_angle_max", qs)
    report.figure(f"distortion.{kind}.fem_criss_cross.min_angle_max", qc)
    report.figure(f"distortion.{kind}.nem_delaunay.min_angle_max", qn)
    report.figure(f"distortion.{kind}.fem_structured.inverted_max", ns)
    return {"errors": out, "quality": quality, "summary": summary}
