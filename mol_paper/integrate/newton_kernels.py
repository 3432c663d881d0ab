"""Compiled pieces of backward Euler's Newton iteration (numba;
:mod:`mol_paper.laws.kernels`), run as plain Python with ``MOL_PAPER_JIT=0``.

:func:`banded_solve` is the banded LU solve of each Newton update. LAPACK's ``dgbsv``
(through :func:`scipy.linalg.solve_banded`) spends almost all of a solve of a few hundred
unknowns in bands of 2–6 in the BLAS call it makes per column (vectors of 2–6 entries)
and in scipy's argument checks; the same elimination as one loop is 4× cheaper
(docs/backward_euler.md, "Cost per step"). It makes LAPACK's operations in LAPACK's
order (``dgbtf2``: the partial pivoting, the reciprocal of the pivot, the rank-1
updates; ``dgbtrs``: the row interchanges, the forward and the banded back
substitution), every multiply-add fused as OpenBLAS's kernels fuse them, so that the
update is the one scipy's ``solve_banded`` returns to the bit with the OpenBLAS that
scipy ships; with another BLAS the two may differ by
round-off (and for bands (1, 1), where scipy takes LAPACK's tridiagonal ``gtsv``).
:func:`damped_update` and :func:`safeguarded_newton_step` are the line search's update
and the pressure inversion's step, each one loop instead of several numpy calls.
"""

from __future__ import annotations

import math

from ..laws.kernels import JIT, pointwise

__all__ = ["banded_solve", "damped_update", "safeguarded_newton_step"]


def _fma(a, b, c):
    """a·b + c, rounded once in the compiled code (LLVM's ``llvm.fma``: the CPU's
    instruction, or libm's correctly rounded ``fma`` where it has none) and in plain
    Python from 3.13 on (``math.fma``), twice before."""
    return _PY_FMA(a, b, c)


_PY_FMA = getattr(math, "fma", lambda a, b, c: a * b + c)

if JIT:
    from llvmlite import ir
    from numba import types
    from numba.core.extending import intrinsic, overload

    @intrinsic
    def _llvm_fma(typingctx, a, b, c):
        sig = types.float64(types.float64, types.float64, types.float64)

        def codegen(context, builder, signature, args):
            d = ir.DoubleType()
            f = builder.module.declare_intrinsic("llvm.fma", [d], ir.FunctionType(d, [d] * 3))
            return builder.call(f, args)
        return sig, codegen

    @overload(_fma)
    def _fma_compiled(a, b, c):
        return lambda a, b, c: _llvm_fma(a, b, c)


@pointwise
def banded_solve(rows, cols, vals, rhs, kl, ku, lu, piv, x):
    """``x`` of ``A x = rhs`` for the n×n matrix A of bandwidths ``kl`` (below the
    diagonal) and ``ku`` (above) given by its entries ``A[rows[e], cols[e]] = vals[e]``
    (int64, int64, float64; a repeated entry takes its last value): LAPACK's ``dgbsv``.

    ``lu`` (n, 2 kl + ku + 1) and ``piv`` (n, int64) are work arrays: on return they
    hold LAPACK's factors and pivots (0-based), the factors in LAPACK's band storage
    transposed (``A[i, j]`` at ``lu[j, kl + ku + i − j]``: each column's band is
    contiguous, which made the elimination five times faster than LAPACK's layout).
    Returns 0, or k ≥ 1 when the k-th pivot is exactly zero (``x`` is then not
    computed), −1 when an entry lies outside the bands, −2 when ``x`` has a non-finite
    entry."""
    n = x.size
    kv = ku + kl
    for j in range(n):
        for i in range(lu.shape[1]):
            lu[j, i] = 0.0
    for e in range(vals.size):
        b = ku + rows[e] - cols[e]
        if b < 0 or b > kl + ku or cols[e] < 0 or cols[e] >= n:
            return -1
        lu[cols[e], kl + b] = vals[e]
    for i in range(n):
        x[i] = rhs[i]
    # dgbtf2: the LU factors with partial pivoting, column by column
    info = 0
    ju = 0   # the last column that the pivots so far have filled in
    for j in range(n):
        km = min(kl, n - 1 - j)
        jp = 0
        big = abs(lu[j, kv])
        for i in range(1, km + 1):   # the first largest |entry| (idamax)
            if abs(lu[j, kv + i]) > big:
                big = abs(lu[j, kv + i])
                jp = i
        piv[j] = j + jp
        if lu[j, kv + jp] != 0.0:
            ju = max(ju, min(j + ku + jp, n - 1))
            if jp != 0:   # rows j and j + jp interchanged in columns j … ju
                for k in range(ju - j + 1):
                    s = lu[j + k, kv + jp - k]
                    lu[j + k, kv + jp - k] = lu[j + k, kv - k]
                    lu[j + k, kv - k] = s
            if km > 0:
                r = 1.0 / lu[j, kv]
                for i in range(1, km + 1):
                    lu[j, kv + i] *= r
                for k in range(1, ju - j + 1):   # the rank-1 update (dger)
                    t = -lu[j + k, kv - k]
                    for i in range(1, km + 1):
                        lu[j + k, kv + i - k] = _fma(lu[j, kv + i], t, lu[j + k, kv + i - k])
        elif info == 0:
            info = j + 1
    if info != 0:
        return info
    # dgbtrs: L⁻¹ with the row interchanges, then the banded back substitution (dtbsv)
    for j in range(n - 1):
        p = piv[j]
        if p != j:
            s = x[p]
            x[p] = x[j]
            x[j] = s
        t = -x[j]
        for i in range(1, min(kl, n - 1 - j) + 1):
            x[j + i] = _fma(lu[j, kv + i], t, x[j + i])
    for j in range(n - 1, -1, -1):
        if x[j] != 0.0:
            x[j] /= lu[j, kv]
            t = -x[j]
            for i in range(max(0, j - kv), j):
                x[i] = _fma(t, lu[j, kv + i - j], x[i])
    for i in range(n):
        if not math.isfinite(x[i]):
            return -2
    return 0


@pointwise
def safeguarded_newton_step(x, f, df, target, lo, hi):
    """One step of a safeguarded Newton for ``g(x) = target`` per entry, ``g``
    strictly decreasing, bracketed by [``lo``, ``hi``]: ``f``, ``df`` are g and g' at
    ``x``. Each entry not yet converged (|g − target| to round-off of the target, or
    of x where g' is large: 1e-14 |target| or 1e-15 |g'|) moves the bracket's end
    beyond which its root lies to ``x`` and takes the Newton step if it lands inside
    the bracket, else the bracket's midpoint (``x``, ``lo``, ``hi`` updated in
    place). Returns whether every entry had converged (``x`` then unchanged)."""
    converged = True
    for i in range(x.size):
        r = f[i] - target[i]
        if abs(r) <= 1e-14 * abs(target[i]) or abs(r) <= 1e-15 * abs(df[i]):
            continue
        converged = False
        if r < 0.0:     # decreasing: g too low means x too high
            hi[i] = x[i]
        elif r > 0.0:
            lo[i] = x[i]
        step = x[i] - r / df[i] if df[i] != 0.0 else hi[i]
        x[i] = step if lo[i] < step < hi[i] else 0.5 * (lo[i] + hi[i])
    return converged


@pointwise
def damped_update(x, dx, lam, lo, hi, x_try, x_kept):
    """The damped Newton update ``x_try = x − lam·dx`` and ``x_kept``, it clipped to
    [``lo``, ``hi``] as :func:`numpy.clip` clips (a NaN stays NaN, signed zeros as
    numpy leaves them); returns whether the clip changed an entry (a NaN counts as
    changed, as in ``not (x_kept == x_try).all()``)."""
    changed = False
    for i in range(x.size):
        v = x[i] - lam * dx[i]
        c = v
        if not math.isnan(c):
            c = c if c > lo[i] else lo[i]
        if not math.isnan(c):
            c = c if c < hi[i] else hi[i]
        x_try[i] = v
        x_kept[i] = c
        if not c == v:
            changed = True
    return changed
