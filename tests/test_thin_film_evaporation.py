"""The evaporating thin film against the uniform-film model, integrated independently.

Uniform film (Meyerhofer's model, solids conserved): with the solids s = c h and the solvent
L = h − s, flow carries both at the film's fraction and evaporation takes solvent only:

    ds/dt = −2K(c) h² s,   dL/dt = −2K(c) h² L − E,   K(c) = ρω² / (3η(c)),

until L = 0: the dry thickness is s there. Here scipy's DOP853 integrates it to rtol 1e-12 with
a terminal event at L = 0, and the scene runs the thin-film PDE (``--solver lubrication``) on
the window of an infinite film, which must land on it to 1e-3 for seeded random E, c₀, ω,
viscosity laws and initial thicknesses. Meyerhofer's two-stage estimate is checked where it
holds (c₀ small, h₀ ≫ h*): at c₀ → 0 the model gives h_f = c₀ h₀ (1 + (h₀/h*)³)^{-1/3}
exactly (d ln s = −2K h² dt along dh = −(2K h³ + E) dt), so the estimate errs by about
(h*/h₀)³/3, and its (1 − c₀)^{-1/3} by about c₀/3: the test allows c₀/2 + (h*/h₀)³.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

from nem.driver import run
from nem.registry import make_stepper
from nem.scene import load_scene
from nem.thin_film.evaporation import meyerhofer_thickness, transition_thickness

SCENE = Path(__file__).resolve().parents[1] / "scenes" / "evaporating_film.toml"


def uniform_film_dry_thickness(scene) -> float:
    """The dry thickness of the uniform-film model of ``scene`` (DOP853, rtol 1e-12, event)."""
    f, ev, h0 = scene.fluid, scene.evaporation, scene.geometry.height
    c0, rate = ev.solids_fraction, ev.rate
    beta = ev.viscosity_exponent if ev.viscosity_law == "exponential" else 0.0

    def rhs(_t, y):
        s, solvent = y
        h = s + solvent
        k = f.density * f.omega**2 / (3.0 * f.viscosity * math.exp(beta * (s / h - c0)))
        return [-2.0 * k * h * h * s, -2.0 * k * h * h * solvent - rate]

    def dry(_t, y):
        return y[1]

    dry.terminal, dry.direction = True, -1
    sol = solve_ivp(
        rhs,
        (0.0, 10.0 * h0 / rate),
        [c0 * h0, (1.0 - c0) * h0],
        method="DOP853",
        rtol=1e-12,
        atol=1e-12 * c0 * h0,
        events=dry,
    )
    assert sol.status == 1  # it dried
    return float(sol.y_events[0][0][0])


def run_dry(scene) -> dict:
    """Run ``scene`` with the thin-film solver until it is dry; the last record."""
    h0, ev = scene.geometry.height, scene.evaporation
    end = 2.0 * h0 * (1.0 - ev.solids_fraction) / ev.rate  # evaporation alone: (1 − c₀) h₀ / E
    scene = scene.with_overrides({"time.end": end, "time.dt": end / 20.0})
    result = run(scene, make_stepper(scene, "lubrication"), None, progress=False)
    assert result.status == "ok", result.reason
    last = result.records[-1]
    assert last["dry"] and last["t"] < end
    return last


def test_dry_thickness_matches_the_uniform_film_model():
    """For random E, c₀, ω, η(c) and h₀: is the dry thickness the model's to 1e-3?"""
    rng = np.random.default_rng(34)
    base = load_scene(SCENE)
    for _ in range(8):
        law = str(rng.choice(["constant", "exponential"]))
        case = {
            "evaporation.rate": float(10 ** rng.uniform(-8.0, -5.5)),
            "evaporation.solids_fraction": float(rng.uniform(0.02, 0.6)),
            "evaporation.viscosity_law": law,
            "evaporation.viscosity_exponent": float(rng.uniform(0.0, 8.0))
            if law != "constant"
            else 0.0,
            "fluid.omega_rpm": float(rng.uniform(500.0, 8000.0)),
            "fluid.viscosity": float(10 ** rng.uniform(-2.5, -0.5)),
            "geometry.height": float(10 ** rng.uniform(-5.0, -3.5)),
        }
        scene = base.with_overrides(case)
        expected = uniform_film_dry_thickness(scene)
        got = run_dry(scene)["h_solids"]
        assert abs(got / expected - 1.0) < 1e-3, (case, got, expected)


def _meyerhofer_case(base, omega_rpm: float, c0: float, h0_over_hstar: float):
    scene = base.with_overrides({"fluid.omega_rpm": omega_rpm, "evaporation.solids_fraction": c0})
    f, rate = scene.fluid, scene.evaporation.rate
    h_star = transition_thickness(
        rate=rate, viscosity=f.viscosity, density=f.density, omega=f.omega
    )
    estimate = meyerhofer_thickness(
        rate=rate, solids_fraction=c0, viscosity=f.viscosity, density=f.density, omega=f.omega
    )
    return scene, h_star, estimate


def test_dry_thickness_near_meyerhofer_in_its_range():
    """With c₀ small and h₀ ≫ h*: is the dry thickness Meyerhofer's within c₀/2 + (h*/h₀)³?"""
    base = load_scene(SCENE)
    for c0 in (0.01, 0.05):
        for ratio in (10.0, 30.0):
            scene, h_star, estimate = _meyerhofer_case(base, 3000.0, c0, ratio)
            scene = scene.with_overrides({"geometry.height": ratio * h_star})
            got = run_dry(scene)["h_solids"]
            assert abs(got / estimate - 1.0) < c0 / 2.0 + ratio**-3, (c0, ratio, got, estimate)


def test_dry_thickness_falls_as_omega_to_the_minus_two_thirds():
    """At constant E: is the fitted exponent of h_f(ω) −2/3 (to 0.01)?"""
    base = load_scene(SCENE)
    speeds = np.array([1000.0, 2000.0, 4000.0, 8000.0])
    _, h_star_max, _ = _meyerhofer_case(base, speeds[0], 0.01, 30.0)
    thickness = []
    for rpm in speeds:
        scene, _, _ = _meyerhofer_case(base, float(rpm), 0.01, 30.0)
        scene = scene.with_overrides({"geometry.height": 30.0 * h_star_max})
        thickness.append(run_dry(scene)["h_solids"])
    slope = np.polyfit(np.log(speeds), np.log(thickness), 1)[0]
    assert abs(slope + 2.0 / 3.0) < 0.01, (slope, thickness)
