"""How the compiled kernels are built: numba, on first use, cached on disk.

``cache=True`` writes a kernel's machine code next to the sources (``__pycache__``, or
``NUMBA_CACHE_DIR``); later processes load it instead of compiling. Helpers are inlined into the
kernels that call them and cached with them. Kernels allocate nothing (callers pass every
array): numpy's allocation routines cost more to compile than the kernels.
"""

from numba import njit

#: entry points called from Python; they release the GIL so parts of a call can run in threads
kernel = njit(cache=True, nogil=True)

#: helpers called only from compiled code: no Python wrapper, inlined into their callers
helper = njit(no_cpython_wrapper=True, forceinline=True)
