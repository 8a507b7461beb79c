"""(e) the stretched film: a thinning film's cloud keeps its layers, so its columns spread apart.

The exact EBP film on ``LAYERS`` layers whose columns are A layer spacings apart, interior nodes
jittered (``verification.stretched_film``), solved once by NEM and by P2–P1 on the same α-shape
triangles, with the cloud triangulated in Euclidean lengths and in its spacing
(``nem.metric``). A 60 s spin's centre reaches A ≈ H/h ≈ 20.
"""

from __future__ import annotations

from verification.stretched_film import compare

#: Layers across the film and the jitter (in spacings) of its interior nodes.
LAYERS, JITTER = 6, 0.15


def stretched(report, quick: bool) -> None:
    """The table and figures of part (e) (module doc)."""
    aspects = (1.0, 10.0) if quick else (1.0, 2.0, 5.0, 10.0, 20.0)
    rows, error = [], {}
    for metric in (False, True):
        tag = "spacing" if metric else "euclidean"
        for aspect in aspects:
            for line in compare(LAYERS, aspect, JITTER, metric):
                key = f"distortion.stretched.{tag}.{line['method']}.a{aspect:g}"
                for name in ("area_fraction", "velocity_l2", "rate_error"):
                    report.figure(f"{key}.{name}", line[name])
                error[tag, line["method"], aspect] = line["velocity_l2"]
                rows.append(
                    [tag, aspect, line["method"], line["area_fraction"], line["velocity_l2"]]
                    + [line["rate_error"], line["status"]]
                )
    report.text(
        f"**(e) stretched film**: the exact EBP film (h = 0.1 mm, R = 2 mm) on {LAYERS} layers "
        f"whose columns are A layer spacings apart, interior nodes jittered by up to {JITTER:g} "
        "spacings (`python -m verification.stretched_film`), solved once by NEM and by P2–P1 on "
        "the same α-shape triangles; the cloud triangulated in Euclidean lengths or in its "
        "spacing (`nem.metric`). A 60 s spin's centre reaches A ≈ H/h ≈ 20. Rate: the centre's "
        "v_z against EBP's −2Kh³, minus 1."
    )
    report.table(
        ["metric", "A", "method", "area kept", "velocity L2 error", "rate error", "status"], rows
    )
    top = aspects[-1]
    growth = {
        (tag, m): error[tag, m, top] / error[tag, m, aspects[0]]
        for tag in ("euclidean", "spacing")
        for m in ("nem", "pfem-p2p1")
    }
    for (tag, m), value in growth.items():
        report.figure(f"distortion.stretched.{tag}.{m}.error_growth", value)
    report.text(
        f"From A = {aspects[0]:g} to {top:g} the velocity error grows "
        + "; ".join(f"{growth[tag, m]:.3g}× for {m} ({tag})" for tag, m in growth)
        + "."
    )
