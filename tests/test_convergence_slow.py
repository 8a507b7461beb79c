"""Do the methods converge at their expected rates? (slow; `pytest -m slow`)

scikit-fem style: refine, fit the log–log slope of the relative error against h, assert it
against the theoretical rate minus a margin, plus an absolute ceiling on the finest error, and
print the observed rates on failure. Problems and boundary conditions are those of the
verification study 4 (``verification.study_convergence``). Known defects are ``xfail(strict=True)``
with the measured symptom as the reason, so that a fix shows up as an XPASS failure.
"""

from __future__ import annotations

import pytest

pytest.importorskip("sympy")

from verification.study_convergence import case, slope  # noqa: E402

pytestmark = pytest.mark.slow

LEVELS = (4, 8, 16, 32)
MARGIN = 0.2  # observed slope may fall this far below the theoretical rate

# (problem, method, norm, theoretical rate, ceiling on the finest relative error)
CASES = [
    ("flat_film", "nem", "velocity_l2", 2, 1e-3),
    ("flat_film", "nem", "velocity_h1", 1, 5e-2),
    ("flat_film", "nem_laplace", "velocity_l2", 2, 1e-3),
    ("flat_film", "nem_gauss", "velocity_l2", 2, 1e-3),
    ("flat_film", "fem_p1p0_stab", "velocity_l2", 2, 1e-3),
    ("flat_film", "fem_p1p0_stab", "pressure_l2", 1, 2e-2),
    ("flat_film", "fem_p2p1", "velocity_l2", 3, 1e-5),
    ("flat_film", "fem_p2p1", "velocity_h1", 2, 1e-3),
    ("flat_film", "fem_p2p1", "pressure_l2", 2, 1e-3),
    ("manufactured_np0", "fem_p2p1", "velocity_l2", 3, 1e-5),
    ("manufactured", "fem_p2p1", "velocity_h1", 2, 1e-3),
    ("manufactured", "fem_p2p1", "pressure_l2", 2, 5e-3),
    ("manufactured", "fem_p1p0_stab", "velocity_l2", 2, 1e-3),
    ("manufactured", "fem_p1p0_stab", "velocity_h1", 1, 3e-2),
    ("manufactured", "fem_p1p0_stab", "pressure_l2", 1, 6e-2),
    ("manufactured", "nem_gauss", "velocity_l2", 2, 1e-3),
    ("manufactured", "nem_gauss", "velocity_h1", 1, 3e-2),
    ("manufactured", "nem", "velocity_l2", 2, 1e-3),
    ("manufactured", "nem", "velocity_h1", 1, 3e-2),
    ("manufactured", "nem", "pressure_l2", 1, 6e-2),
    ("quadratic", "nem", "velocity_h1", 1, 3e-2),
    ("manufactured", "nem_laplace", "velocity_h1", 1, 3e-2),
]

KNOWN = [
    pytest.param(
        "manufactured", "fem_p2p1", "velocity_l2", 3, 1e-5,
        marks=pytest.mark.xfail(
            strict=True,
            reason="a is interpolated as P1 from the vertices: O(h²) viscosity error caps the "
            "L² rate at 2 (3 with Np = 0 on the same fields)",
        ),
    ),
    pytest.param(
        "manufactured", "nem_scni", "velocity_h1", 1, 3e-2,
        marks=pytest.mark.xfail(
            strict=True,
            reason="SCNI with one cell per node: H¹ error does not decrease (0.10, 0.067, 0.10 "
            "at nz 4, 8, 16); errors concentrate on the axis nodes (sub-cells cure it)",
        ),
    ),
    pytest.param(
        "quadratic", "nem_scni", "velocity_h1", 1, 3e-2,
        marks=pytest.mark.xfail(
            strict=True, reason="SCNI, one cell per node: v_z = r² H¹ error stalls near 0.046"
        ),
    ),
    pytest.param(
        "manufactured", "nem_gauss", "pressure_l2", 1, 1.0,
        marks=pytest.mark.xfail(
            strict=True,
            reason="Gauss integration with eq. 23 node pressure: the node values oscillate and "
            "the eq. 23 field they define converges slowly, relative L² error above 1 (3.3, 1.8, "
            "1.4, 1.2 at nz 4–32, rate 0.46)",
        ),
    ),
    pytest.param(
        "flat_film", "fem_p1p0", "velocity_l2", 2, 1e-3,
        marks=pytest.mark.xfail(
            strict=True,
            reason="criss-cross P1–P0 is singular at nz = 32: velocity L² error rises again "
            "(6.7e-4 at nz 16, 2.5e-3 at nz 32)",
        ),
    ),
    pytest.param(
        "manufactured", "fem_p1p0", "velocity_l2", 2, 1e-3,
        marks=pytest.mark.xfail(
            strict=True, reason="criss-cross P1–P0 locks here: velocity L² error stays at 5 %"
        ),
    ),
]  # fmt: skip


@pytest.mark.parametrize(("problem", "method", "norm", "rate", "ceiling"), CASES + KNOWN)
def test_observed_rate(problem, method, norm, rate, ceiling):
    cases = [case(problem, method, nz) for nz in LEVELS]
    h = [c["h"] for c in cases]
    err = [c[norm] for c in cases]
    observed = slope(h, err)
    info = (
        f"{problem}/{method} {norm}: observed rate {observed:.3f} (theory {rate}), "
        f"errors {', '.join(f'{e:.3e}' for e in err)} at h = {', '.join(f'{x:.3g}' for x in h)}"
    )
    print(info)
    assert observed > rate - MARGIN, info
    assert err[-1] < ceiling, info
