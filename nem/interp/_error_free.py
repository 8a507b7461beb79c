"""Error-free transformations of floating-point sums and products (compiled).

``two_sum(a, b) = (s, e)`` and ``two_prod(a, b) = (p, e)`` return the rounded result and its exact
rounding error, a + b = s + e and a·b = p + e exactly. They let the shape-function quotient
φ_I = w_I / W, ∇φ_I = (∇w_I W − w_I ∇W) / W² be formed without the cancellation that costs digits
when |∇W| / W is much larger than |∇φ_I| (points near the hull, or between two close nodes).

References
----------
D. E. Knuth, The Art of Computer Programming, vol. 2, 3rd ed., §4.2.2 (TwoSum).
T. Ogita, S. M. Rump, S. Oishi, "Accurate sum and dot product", SIAM J. Sci. Comput. 26 (2005)
1955-1988. doi:10.1137/030601818
"""

from __future__ import annotations

from llvmlite import ir
from numba import types
from numba.extending import intrinsic

from nem.jit import helper


@intrinsic
def fma(typingctx, a, b, c):
    """a·b + c rounded once (LLVM's ``llvm.fma``: the FMA instruction, or libm's exact fma)."""
    sig = types.float64(types.float64, types.float64, types.float64)

    def codegen(context, builder, signature, args):
        double = ir.DoubleType()
        fn = builder.module.declare_intrinsic(
            "llvm.fma", [double], ir.FunctionType(double, [double, double, double])
        )
        return builder.call(fn, args)

    return sig, codegen


@helper
def two_sum(a, b):
    """s = fl(a + b) and the error e with a + b = s + e exactly (Knuth)."""
    s = a + b
    bb = s - a
    return s, (a - (s - bb)) + (b - bb)


@helper
def two_prod(a, b):
    """p = fl(a·b) and the error e with a·b = p + e exactly (one fused multiply-add)."""
    p = a * b
    return p, fma(a, b, -p)
