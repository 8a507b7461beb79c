"""How the compiled kernels are built: numba, on first use, cached on disk.

``cache=True`` writes a kernel's machine code to disk; later processes load it instead of
compiling. Helpers are inlined into the kernels that call them and cached with them. Kernels
allocate nothing (callers pass every array): numpy's allocation routines cost more to compile
than the kernels.

numba checks a cached kernel against its own source file only, so a kernel whose inlined helper
(in another file) changed would load stale machine code. The cache therefore lives in a folder
named by a digest of every source file that holds compiled code (``jit.py`` and the modules that
import it): ``$NUMBA_CACHE_DIR/nem-<digest>``, or ``nem/__pycache__/numba/nem-<digest>`` without
that variable. A changed source opens a new folder and recompiles; in the package's own folder
the old ones are removed (a shared ``NUMBA_CACHE_DIR`` may serve other checkouts: kept).

Arithmetic follows numpy's error model: a division by zero gives inf or nan, not an exception,
which spares a branch per division (the kernels check their results, not their divisions).
"""

import hashlib
import os
import shutil
from pathlib import Path

from numba import config, njit

_PACKAGE = Path(__file__).resolve().parent


def _cache_dir() -> Path:
    """The cache folder of this version of the compiled sources."""
    digest = hashlib.sha1()
    for path in sorted(_PACKAGE.rglob("*.py")):
        text = path.read_bytes()
        if path.name == "jit.py" or b"from nem.jit import" in text:
            digest.update(path.relative_to(_PACKAGE).as_posix().encode() + b"\0" + text)
    user = os.environ.get("NUMBA_CACHE_DIR")
    base = Path(user) if user else _PACKAGE / "__pycache__" / "numba"
    folder = base / f"nem-{digest.hexdigest()[:16]}"
    if not user and not folder.is_dir():
        for old in base.glob("nem-*"):
            shutil.rmtree(old, ignore_errors=True)
    return folder


_CACHE_DIR = str(_cache_dir())
_compiled = njit(cache=True, nogil=True, error_model="numpy")


def kernel(fn):
    """Entry point called from Python: compiled on first use, cached in ``_CACHE_DIR``, and
    releasing the GIL so parts of a call can run in threads."""
    before = config.CACHE_DIR  # numba picks a kernel's cache folder when it is decorated
    config.CACHE_DIR = _CACHE_DIR
    try:
        return _compiled(fn)
    finally:
        config.CACHE_DIR = before


#: helpers called only from compiled code: no Python wrapper, inlined into their callers
helper = njit(no_cpython_wrapper=True, forceinline=True, error_model="numpy")
