"""The FEM baseline's choices, in a module that imports nothing heavy.

The scene validates ``[fem]`` against these lists, and the modules that implement them check
against the same ones: ``MESH_KINDS`` in ``fem_baseline.mesh``, ``SMOOTHINGS`` in
``fem_baseline.ale``. They sit apart from those modules so that reading a scene (or running NEM)
does not import scikit-fem.
"""

#: Triangulations of the initial domain: one diagonal per quad, or both (``fem_baseline.mesh``).
MESH_KINDS: tuple[str, ...] = ("structured", "criss-cross")
#: Extensions of the boundary motion to the interior (``fem_baseline.ale``).
SMOOTHINGS: tuple[str, ...] = ("laplacian", "harmonic")
#: Default smallest angle [deg] below which ``fem.remesh`` remeshes (``fem_baseline.stepper``):
#: gmsh's Frontal–Delaunay meshes stay above it wherever the boundary spacing allows.
REMESH_MIN_ANGLE: float = 15.0
