"""scikit-fem ALE baseline for axisymmetric spin coating (DESIGN §4).

Plain function API (used by the verification suite):

- ``mesh_rectangle(R, H, nr, nz, kind="structured" | "criss-cross") -> skfem.MeshTri`` and
  ``mesh_profile(profile, R, nr, nz, kind)``: tagged meshes (plate / axis / free / lateral).
- ``solve_stokes(mesh, pair, *, eta, Np=0, a=None, closure="quadratic", body_force=None,
  dirichlet={"plate": "noslip"}, traction=None, penalty=0.1) -> StokesSolution``; pairs
  ``"fem-p1p0"``, ``"fem-p1p0-stab"``, ``"fem-p2p1"``, ``"fem-mini"``. Dirichlet values are
  ``"noslip"`` or ``g(r, z) -> (v_r, v_z)``; tractions ``t(r, z, n) -> (t_r, t_z)``; only
  u_r = 0 on the axis. ``StokesSolution`` has ``status`` (``"ok"``/``"singular"``/…),
  ``diagnostics``, ``velocity_at_vertices()``, ``pressure_at_vertices()``, and ``cells`` /
  ``evaluate(bary)``: its fields for the error norms of ``verification.norms``.
- Exact solutions (patch, flat film) live in ``nem.exact_solutions``, shared with the NEM solver.
- ``mesh_quality(p, t) -> MeshQuality(min_angle_deg, max_aspect, n_inverted)``.
- ``FemStepper(scene, solver)`` (``fem_baseline.stepper``): the driver protocol.
"""

from nem.lazy import lazy_exports

# PEP 562 lazy exports: ``import fem_baseline`` alone must not pull scikit-fem
_EXPORTS = {
    "mesh_profile": "fem_baseline.mesh",
    "mesh_rectangle": "fem_baseline.mesh",
    "PAIRS": "fem_baseline.pairs",
    "get_pair": "fem_baseline.pairs",
    "mesh_quality": "fem_baseline.quality",
    "StokesSolution": "fem_baseline.stokes",
    "solve_stokes": "fem_baseline.stokes",
}
__all__ = list(_EXPORTS)

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, globals())
