"""The NEM stepper: the Lagrangian cloud (``nem.solver.cloud_stepper``) with NEM on it.

The seed's updated-Lagrangian scheme (Cueto et al. 2008, §Discrete model): the cloud layer
moves, edits and re-triangulates the nodes, ``nem.solver.nem_discretisation`` solves the mixed
Stokes problem on them with the scene's ``[nem]`` variant.
"""

from __future__ import annotations

from numpy.typing import NDArray

from nem.scene import Scene
from nem.solver.cloud_stepper import CloudStepper
from nem.solver.nem_discretisation import NemDiscretisation


class NemStepper(CloudStepper):
    """One NEM discretisation of one scene (driver protocol: see ``nem.driver``)."""

    def __init__(self, scene: Scene, *, solver: str = "nem", nodes: NDArray | None = None):
        super().__init__(scene, NemDiscretisation.from_scene(scene), solver=solver, nodes=nodes)
