"""nem-spincoat: the Natural Element Method and finite-element baselines for spin coating.

The Python API (``nem.api``; ``docs/api.md``)::

    import nem

    scene = nem.load_scene("scenes/paper_drop.toml", overrides={"time.steps": 3})
    result = nem.run(scene, solver="nem")
    result.records["h_axis"], result.table(), result.mesh(), result.to_pyvista()

The names below load their module on first use (PEP 562): ``import nem`` imports neither numba
nor scikit-fem (``tests/test_layers.py``); a run imports its solver when it starts.
"""

from nem.lazy import lazy_exports

_EXPORTS = {
    "load_scene": "nem.api",
    "run": "nem.api",
    "Result": "nem.api",
    "Scene": "nem.scene",
    "SceneError": "nem.scene",
    "SOLVERS": "nem.registry",
    "InputError": "nem.errors",
    "BlowUp": "nem.errors",
}

__all__ = sorted(_EXPORTS)

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, globals())
