"""The fixed sets of choices a scene names, in a module that imports nothing.

The scene validates its fields against these tuples (``nem.scene.schema``) and the modules that
implement them dispatch on the same ones (named beside each), so a new option is added here and
where it is implemented. They live apart from those modules so that reading or checking a scene
imports neither numba nor scikit-fem (``tests/test_layers.py``). Choices whose implementing
module is itself light stay there: closures (``nem.physics.closures.CLOSURES``) and orientation
integrators (``nem.physics.orientation.METHODS``).
"""

#: Degrees of the triangle quadrature rules (``nem.solver.quadrature``, which imports
#: scipy.special: too heavy for reading a scene).
TRIANGLE_DEGREES: tuple[int, ...] = (1, 2, 4, 5)

#: Natural-neighbour interpolants (``nem.interp``).
INTERPOLANTS: tuple[str, ...] = ("sibson", "laplace")
#: Integration rules of the weak form (``nem.solver.integration``).
INTEGRATIONS: tuple[str, ...] = ("sscni", "scni", "gauss")
#: NEM's nodal velocity gradients (the orientation's L): the SCNI cell average, or the gradient
#: of a quadratic fitted to each node's two-ring patch (``nem.solver.gradient_recovery``).
NODAL_GRADIENTS: tuple[str, ...] = ("scni", "ppr")
#: Pressure spaces of NEM (``nem.solver.pressure``).
PRESSURES: tuple[str, ...] = ("node", "triangle")
#: Weights of NEM's pressure jump with inertia (``nem.solver.stokes.pressure_jump_matrix``):
#: δ|e|²/(η + ρc₀|e|²/Δt), PSPG's transient scaling, or the Stokes weight δ|e|²/η at any Δt.
JUMP_SCALINGS: tuple[str, ...] = ("transient", "stokes")
#: Spatial forms of the capillary load (``nem.physics.capillarity``): −γ κ ∂V_h/∂x, balanced
#: against the pressure's load, or the area gradient −γ ∂A_h/∂x everywhere.
CAPILLARY_FORMS: tuple[str, ...] = ("balanced", "area")
#: What α and the edit lengths are measured against (``nem.solver.cloud``).
SPACINGS: tuple[str, ...] = ("local", "initial")
#: The lengths the cloud is triangulated and its natural neighbours are taken in
#: (``nem.solver.cloud_edits``): Euclidean, or the cloud's median target spacing (s_r, s_z).
METRICS: tuple[str, ...] = ("euclidean", "spacing")
#: Time integrators of ρ Dv/Dt (``nem.solver.inertia``).
INERTIA_SCHEMES: tuple[str, ...] = ("bdf2", "euler")
#: Mass matrices of the inertia term (``nem.solver.inertia``).
MASSES: tuple[str, ...] = ("consistent", "lumped")
#: Linear-solver paths (``nem.linalg.solver``).
LINEAR_METHODS: tuple[str, ...] = ("auto", "direct", "krylov")
#: Triangulations of the initial FEM domain: one diagonal per quad, or both
#: (``fem_baseline.mesh``).
MESH_KINDS: tuple[str, ...] = ("structured", "criss-cross")
#: Extensions of the FEM boundary motion to the interior (``fem_baseline.ale``).
SMOOTHINGS: tuple[str, ...] = ("laplacian", "harmonic", "lagrangian")
#: Viscosity laws η(c) of ``[evaporation] viscosity_law`` (``nem.thin_film.evaporation``).
VISCOSITY_LAWS: tuple[str, ...] = ("constant", "exponential")
#: Default smallest angle [deg] below which ``fem.remesh`` remeshes (``fem_baseline.stepper``):
#: gmsh's Frontal–Delaunay meshes stay above it wherever the boundary spacing allows.
REMESH_MIN_ANGLE: float = 15.0
