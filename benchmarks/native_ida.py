"""What the Python/scikit-sundae boundary costs per IDA step: IDA driven natively.

A measurement prototype, not a route for the library. The plain MondiCF immersion
(DW, 200 nodes, to 10 s, defaults) is integrated six ways in one process, interleaved
(CPU time: the machine is shared), with the same IDA options, initial state, band and
algebraic unknowns:

* ``mol_paper``: :func:`mol_paper.simulate` as users call it (residual hook with the
  step watch and wall-time guard, the per-step bounds check in IDA's root function);
* ``sksundae_trivial``: scikit-sundae's ``IDA`` with the same residual and Jacobian
  methods of mol_paper's integrator (deficit rows, the 2-D template) and nothing else:
  no step watch, no root function;
* ``sksundae_hook``: the same with mol_paper's own residual hook (step watch, wall-time
  guard, finiteness check), still without the root function;
* ``native``: the SUNDIALS 7 IDA library bundled in scikit-sundae's wheel, driven
  through ctypes, with the residual and the band Jacobian as numba ``@cfunc``
  callbacks that call the same compiled kernels (``compiled.residual``,
  ``compiled.evaluate_fields``, ``compiled.jacobian_values``) on the same work arrays,
  write the deficit rows themselves and the Jacobian's entries straight into
  SUNDIALS' band storage; no Python runs between ``IDASolve`` and the output times;
* ``native_bounds``: ``native`` plus a compiled root function that runs the bounds
  test of every accepted step (``compiled.breached``: the pore liquid's range and the
  fibers' [0, 1]; not the uptake-decrease test) as mol_paper's root function does;
* ``native_lapackband``: ``native`` with LAPACK's band LU (``SUNLinSol_LapackBand``,
  OpenBLAS from the same wheel) instead of SUNDIALS' own.

A further run of ``native_bounds`` reads the thread's CPU clock inside each callback
(its own cost, measured on empty intervals, subtracted): residual, Jacobian and root
function per step; the rest of the untimed run is SUNDIALS' own work.

The kernels' argument arrays are taken from mol_paper's own calls (the compiled
functions are replaced by recorders for one call, before any evaluation), so the
native run starts from the same untouched work arrays as mol_paper's.

Every run is checked against mol_paper's: the same steps, and the mean fiber saturation
at all 122 output times and the final state (``max_dsf``, ``max_dy``).

Usage: python benchmarks/native_ida.py [--rounds 5] [--nodes 200] [--t-end 10] [--out CSV]
Writes benchmarks/results/native_ida.csv (one row per variant and round, plus the timed
run ``native_bounds_timed``); Linux x86_64 wheels of scikit-sundae only (the library
names of auditwheel, ``sunindextype`` = int).
"""

from __future__ import annotations

import argparse
import csv
import ctypes
import glob
import inspect
import math
import os
import time

import numba
import numpy as np
import sksundae
from numba import carray, cfunc, types
from numba.core import cgutils
from numba.extending import intrinsic

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.integrate import IDA
from mol_paper.transport import compiled as cc
from mol_paper.transport.bounds import BoundsCheck

try:
    from _idastats import get as ida_get
    from _idastats import mem as ida_mem
except ImportError:   # run as a module from the repository root
    from benchmarks._idastats import get as ida_get
    from benchmarks._idastats import mem as ida_mem

try:
    from numpy._core.multiarray import _set_madvise_hugepage
except ImportError:
    _set_madvise_hugepage = None

RESULTS = os.path.join(os.path.dirname(__file__), "results", "native_ida.csv")

# --- the SUNDIALS libraries of scikit-sundae's wheel -------------------------------------
# (auditwheel names them libsundials_<name>-<hash>.so.<version>; importing sksundae has
# loaded them, so their mutual dependencies resolve by soname)
_LIBDIR = os.path.join(os.path.dirname(sksundae.__file__), "..", "scikit_sundae.libs")


def _lib(name: str) -> ctypes.CDLL:
    found = sorted(glob.glob(os.path.join(_LIBDIR, f"libsundials_{name}-*.so*")))
    if not found:
        raise RuntimeError(f"libsundials_{name} not found in {_LIBDIR}")
    return ctypes.CDLL(found[0])


CORE, IDALIB, NVEC = _lib("core"), _lib("ida"), _lib("nvecserial")
BANDMAT, BANDLS = _lib("sunmatrixband"), _lib("sunlinsolband")
VP, D, INT, LONG = ctypes.c_void_p, ctypes.c_double, ctypes.c_int, ctypes.c_long
IDX = ctypes.c_int   # sunindextype of this build (scikit-sundae's c_config.pxi: int)
IDA_NORMAL = 1


def _sig(lib, name, restype, *argtypes):
    f = getattr(lib, name)
    f.restype, f.argtypes = restype, list(argtypes)
    return f


# C signatures (SUNDIALS 7.x: ida.h, ida_ls.h, nvector_serial.h, sunmatrix_band.h,
# sunlinsol_band.h, sundials_context.h)
SUNContext_Create = _sig(CORE, "SUNContext_Create", INT, INT, ctypes.POINTER(VP))
SUNContext_Free = _sig(CORE, "SUNContext_Free", INT, ctypes.POINTER(VP))
N_VGetArrayPointer = _sig(CORE, "N_VGetArrayPointer", VP, VP)
N_VDestroy = _sig(CORE, "N_VDestroy", None, VP)
SUNMatDestroy = _sig(CORE, "SUNMatDestroy", None, VP)
SUNLinSolFree = _sig(CORE, "SUNLinSolFree", INT, VP)
N_VNew_Serial = _sig(NVEC, "N_VNew_Serial", VP, IDX, VP)
SUNBandMatrix = _sig(BANDMAT, "SUNBandMatrix", VP, IDX, IDX, IDX, VP)
SUNBandMatrix_Data = _sig(BANDMAT, "SUNBandMatrix_Data", VP, VP)
SUNBandMatrix_LDim = _sig(BANDMAT, "SUNBandMatrix_LDim", IDX, VP)
SUNBandMatrix_StoredUpperBandwidth = _sig(BANDMAT, "SUNBandMatrix_StoredUpperBandwidth",
                                          IDX, VP)
SUNLinSol_Band = _sig(BANDLS, "SUNLinSol_Band", VP, VP, VP, VP)
SUNLinSol_LapackBand = _sig(_lib("sunlinsollapackband"), "SUNLinSol_LapackBand", VP, VP, VP,
                            VP)
IDACreate = _sig(IDALIB, "IDACreate", VP, VP)
IDAFree = _sig(IDALIB, "IDAFree", None, ctypes.POINTER(VP))
IDAInit = _sig(IDALIB, "IDAInit", INT, VP, VP, D, VP, VP)
IDASVtolerances = _sig(IDALIB, "IDASVtolerances", INT, VP, D, VP)
IDASetUserData = _sig(IDALIB, "IDASetUserData", INT, VP, VP)
IDASetLinearSolver = _sig(IDALIB, "IDASetLinearSolver", INT, VP, VP, VP)
IDASetJacFn = _sig(IDALIB, "IDASetJacFn", INT, VP, VP)
IDASetId = _sig(IDALIB, "IDASetId", INT, VP, VP)
IDARootInit = _sig(IDALIB, "IDARootInit", INT, VP, INT, VP)
IDASolve = _sig(IDALIB, "IDASolve", INT, VP, D, ctypes.POINTER(D), VP, VP, INT)
IDASetStopTime = _sig(IDALIB, "IDASetStopTime", INT, VP, D)
_INT_SETTERS = ("MaxNonlinIters", "MaxConvFails", "MaxOrd")
_REAL_SETTERS = ("InitStep", "MinStep", "MaxStep")
SETTERS = {n: _sig(IDALIB, "IDASet" + n, INT, VP, INT) for n in _INT_SETTERS}
SETTERS.update({n: _sig(IDALIB, "IDASet" + n, INT, VP, D) for n in _REAL_SETTERS})
SETTERS["MaxNumSteps"] = _sig(IDALIB, "IDASetMaxNumSteps", INT, VP, LONG)
COUNTERS = ("NumSteps", "NumErrTestFails", "NumStepSolveFails", "NumNonlinSolvConvFails",
            "NumResEvals", "NumJacEvals", "NumNonlinSolvIters", "NumGEvals")
GETTERS = {n: _sig(IDALIB, "IDAGet" + n, INT, VP, ctypes.POINTER(LONG)) for n in COUNTERS}

# CPU time of this thread, read inside the callbacks of the timed run only
_LIBC = ctypes.CDLL(None)
clock_gettime = _sig(_LIBC, "clock_gettime", INT, INT, VP)
CLOCK_THREAD_CPUTIME_ID = 3


def _check(flag, what):
    if flag < 0:
        raise RuntimeError(f"{what} returned {flag}")


@intrinsic
def _as_pointer(typingctx, address):
    """An int64 address as a void pointer (for ``carray``)."""
    def codegen(context, builder, signature, args):
        return builder.inttoptr(args[0], cgutils.voidptr_t)
    return types.voidptr(address), codegen


# --- the problem as mol_paper sets it up ----------------------------------------------------
class _Captured(Exception):
    """Carries what mol_paper's IDA passes to scikit-sundae, before any evaluation."""


class _Recorder:
    """scikit-sundae's IDA replaced for one run: records the options and the initial
    state (IDA's unknowns) and stops before the first step."""

    def __init__(self, resfn, **options):
        self.resfn, self.options = resfn, options

    def init_step(self, t0, y0, yp0):
        raise _Captured(self, t0, np.array(y0, float), np.array(yp0, float))


def scene():
    return mp.Immersion(mp.Sheet(P.MONDI_CF, P.COATING, "none"), P.DW)


def output_times(t_end: float) -> np.ndarray:
    return np.concatenate([[0.0], np.logspace(-5, math.log10(t_end), 121)])


def capture(nodes: int, t_end: float) -> dict:
    """The phase, IDA options, initial state and the kernels' argument arrays of a
    fresh plain immersion (nothing evaluated yet)."""
    original = sksundae.ida.IDA
    sksundae.ida.IDA = _Recorder
    try:
        mp.simulate(scene(), t_end, t_eval=output_times(t_end), mesh=mp.Mesh(nodes))
    except _Captured as got:
        rec, t0, z0, zp0 = got.args
    else:
        raise RuntimeError("simulate did not reach IDA")
    finally:
        sksundae.ida.IDA = original
    opts = rec.options
    unknowns = opts["jacfn"].__self__        # mol_paper's map of IDA's unknowns
    aug, phase = unknowns.aug, unknowns.system
    disc, wet = phase.disc, phase.wet
    # the kernels' arguments, recorded from mol_paper's own calls (nothing is evaluated)
    calls = {}

    def recorder(name):
        def record(*args):
            calls[name] = args
            return 0
        return record

    saved = {k: getattr(cc, k) for k in ("residual", "evaluate_fields", "jacobian_values")}
    try:
        for k in saved:
            setattr(cc, k, recorder(k))
        y0 = aug.state(z0).copy()
        phase.residual(t0, y0, aug.rate(zp0).copy(), np.empty(len(y0)))
        disc.fields.compute(y0, wet)
        phase.jacobian_entries(t0, y0, aug.rate(zp0).copy(), 1.0)
    finally:
        for k, f in saved.items():
            setattr(cc, k, f)
    return dict(options=opts, t0=t0, z0=z0, zp0=zp0, unknowns=unknowns, aug=aug,
                phase=phase, disc=disc, wet=wet, calls=calls, resfn=rec.resfn,
                eventsfn=opts.get("eventsfn"))


def trajectory(disc, wet, states) -> np.ndarray:
    """:func:`mean_fiber_saturation` of each state (rows of ``states``, the system's y)."""
    return np.array([mean_fiber_saturation(disc, np.array(y, float), wet) for y in states])


def mean_fiber_saturation(disc, y, wet) -> float:
    """Volume-weighted mean fiber saturation of the paper at state ``y`` [-]."""
    obs = disc.observe(y, wet)
    s_f = obs["fiber_saturation"]
    ok = np.isfinite(s_f)
    w = disc.layout.ln_vol[ok]
    return float(s_f[ok] @ w / w.sum())


# --- the native callbacks -------------------------------------------------------------------
# argument names of the kernels, in mol_paper's order (compiled.py)
RES_ARGS = ("y", "yp", "res", "state", "wet", "ni", "nf", "li", "lpv", "ei", "ef", "fi", "ff",
            "ii", "iff", "face_i", "face_f", "kinds", "prm", "poff", "lsc", "c",
            "wn", "wl", "wf", "eflux")
FIELD_ARGS = ("y", "wet", "ni", "nf", "li", "lpv", "ei", "ef", "fi", "ff", "ii", "iff",
              "face_i", "face_f", "kinds", "prm", "poff", "lsc", "c", "wn", "wl",
              "wf", "eflux")
JAC_ARGS = ("vals", "raw", "cj", "wet", "slot", "held_slot", "wet_order", "ni", "nf", "li",
            "lpv", "ei", "ef", "fi", "ff", "face_i", "kinds", "prm", "poff", "lsc", "c",
            "wn", "wl", "wf", "wel")
for _kernel, _names in ((cc.residual, RES_ARGS), (cc.evaluate_fields, FIELD_ARGS),
                        (cc.jacobian_values, JAC_ARGS)):
    if tuple(inspect.signature(_kernel.py_func).parameters) != _names:
        raise RuntimeError(f"{_kernel.__name__}'s arguments changed: update this benchmark")
# the native arrays besides the kernels': the deficit map (pos ... epos), the band
# offsets of the entries (boff, eoff) and the deficit rows' values (evals), the
# bounds (hi, lo), the counters (ctl) and clocks (ts, clk)
# ctl: 0 residual calls, 1 Jacobian calls, 2 root calls, 3 checks, 4 timing on,
#      5 ns in residuals, 6 ns in Jacobians, 7 ns in root calls; the last residual's
#      time in ts[0]; clk: the callbacks' clock readings
C_NRES, C_NJAC, C_NROOT, C_NCHECK, C_TIMING, C_TRES, C_TJAC, C_TROOT = range(8)


class Native:
    """SUNDIALS IDA through ctypes with numba-compiled callbacks, for one problem."""

    def __init__(self, cap: dict, bounds_check: bool = False):
        self.bounds_check = bounds_check
        self._bind(cap)
        self._compile()

    def rebind(self, cap: dict) -> None:
        """The same compiled callbacks on the arrays of a fresh capture (the callbacks
        read every address and shape from ``user_data``)."""
        layout = [(k, a.dtype, a.ndim) for k, a in self.arrays.items()]
        self._bind(cap)
        if layout != [(k, a.dtype, a.ndim) for k, a in self.arrays.items()]:
            raise RuntimeError("the fresh capture's arrays differ from the compiled ones")

    def _bind(self, cap: dict) -> None:
        self.cap = cap
        aug, disc, opts = cap["aug"], cap["disc"], cap["options"]
        self.n = aug.size
        arrays, by_id = {}, {}
        # one array per name: the same buffers in the three kernels' calls
        for names, key in ((RES_ARGS, "residual"), (FIELD_ARGS, "evaluate_fields"),
                           (JAC_ARGS, "jacobian_values")):
            for name, val in zip(names, cap["calls"][key], strict=True):
                if name in ("y", "yp", "res", "cj"):
                    continue
                if not (isinstance(val, np.ndarray) and val.dtype in (np.float64, np.int64)):
                    raise RuntimeError(f"{key} argument {name} is not a float64/int64 array")
                if id(val) not in by_id:
                    by_id[id(val)] = np.ascontiguousarray(val)
                if name in arrays and arrays[name] is not by_id[id(val)]:
                    raise RuntimeError(f"{key} argument {name} is another buffer")
                arrays[name] = by_id[id(val)]
        m_y = len(aug.pos)
        arrays["y"], arrays["yp"], arrays["res"] = np.zeros(m_y), np.zeros(m_y), np.zeros(m_y)
        for name in ("pos", "ptheta", "kf", "pcols", "epos"):
            arrays[name] = np.ascontiguousarray(getattr(aug, name), np.int64)
        for name in ("offset", "coef"):
            arrays[name] = np.ascontiguousarray(getattr(aug, name), np.float64)
        # the band storage: entry (i, j) at data[j·ldim + i − j + smu] (column-major)
        self.lband, self.uband = int(opts["lband"]), int(opts["uband"])
        st = disc.jacobian_structure(cap["wet"])
        rows, cols = aug.pos[np.asarray(st.rows)], aug.pos[np.asarray(st.cols)]
        e_rows = np.concatenate([aug.epos, aug.epos, aug.epos[aug.kf]])
        e_cols = np.concatenate([aug.epos, aug.ptheta, aug.pcols])
        self.band_entries = (rows, cols, e_rows, e_cols)
        arrays["boff"] = np.zeros(len(rows), np.int64)     # set once the matrix exists
        arrays["eoff"] = np.zeros(len(e_rows), np.int64)
        arrays["evals"] = np.concatenate([np.ones(len(aug.epos)), -np.ones(len(aug.epos)),
                                          aug.coef]).astype(np.float64)
        if self.bounds_check:
            p_tol, tol = cap["phase"].bounds[:2]
            lay = disc.layout
            pore_volume = np.bincount(lay.ln_node, lay.ln_vol * lay.ln_porosity, lay.n_nodes)
            hi = BoundsCheck(disc).overpressure_content(p_tol)
            lo = -tol * pore_volume
            held = [lay.face_node[f] for f in cap["wet"]]
            hi[held], lo[held] = np.inf, -np.inf
            self.tol = float(tol)
        else:
            hi = lo = np.zeros(1)
            self.tol = 0.0
        arrays["hi"], arrays["lo"] = np.asarray(hi, np.float64), np.asarray(lo, np.float64)
        arrays["ctl"] = np.zeros(8, np.int64)
        arrays["ts"] = np.zeros(1, np.float64)   # the last residual's time [s]
        arrays["clk"] = np.zeros(4, np.int64)   # two struct timespec
        self.arrays = arrays
        self.names = tuple(arrays)
        # the table the callbacks read through user_data: address, s0, s1 per array
        self.table = np.zeros((len(self.names), 3), np.int64)
        for k, name in enumerate(self.names):
            a = arrays[name]
            self.table[k] = (a.ctypes.data, a.shape[0], a.shape[1] if a.ndim == 2 else 1)

    # the callbacks' source: unpack the arrays from user_data, then call the kernels
    def _unpack_source(self) -> str:
        lines = [f"    tab = carray(ud, ({len(self.names)}, 3), np.int64)"]
        for k, name in enumerate(self.names):
            a = self.arrays[name]
            dt = "np.float64" if a.dtype == np.float64 else "np.int64"
            shape = f"(tab[{k}, 1], tab[{k}, 2])" if a.ndim == 2 else f"(tab[{k}, 1],)"
            lines.append(f"    {name} = carray(_as_pointer(tab[{k}, 0]), {shape}, {dt})")
        return "\n".join(lines)

    def _compile(self) -> None:
        unpack = self._unpack_source()
        field_call = ", ".join(FIELD_ARGS)
        res_call = ", ".join(RES_ARGS)
        jac_call = ", ".join(JAC_ARGS)
        src = f'''
def _now(clk, k):
    # a struct timespec (seconds, nanoseconds: two int64) into clk[2k], clk[2k + 1]
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, _as_pointer(clk.ctypes.data + 16 * k))


def _elapsed(clk):
    return (clk[2] - clk[0]) * 1000000000 + clk[3] - clk[1]


def clock_floor(clk, k):
    """ns an empty interval reads (the clock's own cost inside each timed callback)."""
    total = 0
    for _ in range(k):
        _now(clk, 0)
        _now(clk, 1)
        total += _elapsed(clk)
    return total / k


def resfn(t, yy, ypv, rr, ud):
{unpack}
    ctl[C_NRES] += 1
    timing = ctl[C_TIMING] != 0
    if timing:
        _now(clk, 0)
    z = carray(_as_pointer(N_VGetArrayPointer(yy)), (N,), np.float64)
    zp = carray(_as_pointer(N_VGetArrayPointer(ypv)), (N,), np.float64)
    r = carray(_as_pointer(N_VGetArrayPointer(rr)), (N,), np.float64)
    for j in range(pos.size):
        y[j] = z[pos[j]]
        yp[j] = zp[pos[j]]
    cc.residual({res_call})
    # the system's rows at their positions, then the deficit rows e − (θ − offset − Σ coef v)
    for j in range(pos.size):
        r[pos[j]] = res[j]
    for k in range(epos.size):
        r[epos[k]] = z[ptheta[k]] - offset[k]
    for q in range(kf.size):
        r[epos[kf[q]]] -= coef[q] * z[pcols[q]]
    for k in range(epos.size):
        r[epos[k]] = z[epos[k]] - r[epos[k]]
    ts[0] = t
    bad = 0
    for i in range(N):
        if not np.isfinite(r[i]):
            bad = 1
    if timing:
        _now(clk, 1)
        ctl[C_TRES] += _elapsed(clk)
    return -1 if bad else 0


def jacfn(t, cj, yy, ypv, rr, jm, ud, t1, t2, t3):
{unpack}
    ctl[C_NJAC] += 1
    timing = ctl[C_TIMING] != 0
    if timing:
        _now(clk, 0)
    z = carray(_as_pointer(N_VGetArrayPointer(yy)), (N,), np.float64)
    data = carray(_as_pointer(SUNBandMatrix_Data(jm)), (NBAND,), np.float64)
    same = True
    for j in range(pos.size):
        y[j] = z[pos[j]]
        if y[j] != state[j]:
            same = False
    if not same:        # the fields of the last residual are of another state
        cc.evaluate_fields({field_call})
        for j in range(pos.size):
            state[j] = y[j]
    cc.jacobian_values({jac_call})
    for k in range(boff.size):
        data[boff[k]] = vals[k]
    for k in range(eoff.size):
        data[eoff[k]] = evals[k]
    if timing:
        _now(clk, 1)
        ctl[C_TJAC] += _elapsed(clk)
    return 0


def rootfn(t, yy, ypv, gout, ud):
{unpack}
    ctl[C_NROOT] += 1
    timing = ctl[C_TIMING] != 0
    if timing:
        _now(clk, 0)
    g = carray(gout, (1,), np.float64)
    g[0] = 1.0           # never a root: the check is the side effect
    fail = 0
    if t == ts[0]:       # the end of an accepted step (the last attempt's time)
        ctl[C_NCHECK] += 1
        z = carray(_as_pointer(N_VGetArrayPointer(yy)), (N,), np.float64)
        for j in range(pos.size):
            y[j] = z[pos[j]]
        if cc.breached(y, ni, nf, fi, ff, FLOOR, hi, lo, TOL):
            fail = -1
    if timing:
        _now(clk, 1)
        ctl[C_TROOT] += _elapsed(clk)
    return fail
'''
        phase = self.cap["phase"]
        ns = dict(np=np, carray=carray, cc=cc, _as_pointer=_as_pointer,
                  N_VGetArrayPointer=N_VGetArrayPointer, SUNBandMatrix_Data=SUNBandMatrix_Data,
                  clock_gettime=clock_gettime, CLOCK_THREAD_CPUTIME_ID=CLOCK_THREAD_CPUTIME_ID,
                  N=self.n, NBAND=self.n * (2 * self.lband + self.uband + 1),
                  FLOOR=float(phase.disc.options.fiber_floor), TOL=self.tol,
                  **{k: v for k, v in globals().items() if k.startswith("C_")})
        exec(compile(src, "<native_ida callbacks>", "exec"), ns)
        ns["_now"], ns["_elapsed"] = numba.njit(ns["_now"]), numba.njit(ns["_elapsed"])
        self.clock_floor = numba.njit(ns["clock_floor"])
        vp, dbl = types.voidptr, types.float64
        self.c_res = cfunc(types.intc(dbl, vp, vp, vp, vp), error_model="numpy")(ns["resfn"])
        self.c_jac = cfunc(types.intc(dbl, dbl, vp, vp, vp, vp, vp, vp, vp, vp),
                           error_model="numpy")(ns["jacfn"])
        self.c_root = cfunc(types.intc(dbl, vp, vp, vp, vp), error_model="numpy")(ns["rootfn"])

    def run(self, t_out, t_stop: float, timing: bool = False, lapack: bool = False) -> dict:
        """One integration from the captured initial state; the counters, the final
        state (IDA's unknowns) and the CPU time of the solve [s]. ``lapack``: LAPACK's
        band LU (OpenBLAS, in scikit-sundae's wheel) instead of SUNDIALS' own."""
        cap, n = self.cap, self.n
        opts = cap["options"]
        a = self.arrays
        a["ctl"][:] = 0
        a["ctl"][C_TIMING] = int(timing)
        a["ts"][:] = np.nan
        ctx = VP()
        _check(SUNContext_Create(0, ctypes.byref(ctx)), "SUNContext_Create")   # SUN_COMM_NULL
        yy, yp = N_VNew_Serial(n, ctx), N_VNew_Serial(n, ctx)
        atol, ident = N_VNew_Serial(n, ctx), N_VNew_Serial(n, ctx)

        def view(v):
            return np.ctypeslib.as_array(ctypes.cast(N_VGetArrayPointer(v),
                                                     ctypes.POINTER(D)), (n,))
        view(yy)[:], view(yp)[:] = cap["z0"], cap["zp0"]
        view(atol)[:] = np.broadcast_to(np.asarray(opts["atol"], float), (n,))
        idv = view(ident)
        idv[:] = 1.0
        idv[np.asarray(opts["algebraic_idx"], int)] = 0.0
        A = SUNBandMatrix(n, self.uband, self.lband, ctx)
        LS = (SUNLinSol_LapackBand if lapack else SUNLinSol_Band)(yy, A, ctx)
        ldim, smu = SUNBandMatrix_LDim(A), SUNBandMatrix_StoredUpperBandwidth(A)
        if ldim * n != self.n * (2 * self.lband + self.uband + 1):
            raise RuntimeError(f"band storage {ldim} × {n} is not the one compiled for")
        rows, cols, e_rows, e_cols = self.band_entries
        a["boff"][:] = cols * ldim + rows - cols + smu
        a["eoff"][:] = e_cols * ldim + e_rows - e_cols + smu
        mem = VP(IDACreate(ctx))
        cpu0 = time.process_time()
        wall0 = time.perf_counter()
        try:
            _check(IDASetUserData(mem, self.table.ctypes.data), "IDASetUserData")
            _check(IDAInit(mem, self.c_res.address, cap["t0"], yy, yp), "IDAInit")
            _check(IDASVtolerances(mem, float(opts["rtol"]), atol), "IDASVtolerances")
            _check(IDASetLinearSolver(mem, LS, A), "IDASetLinearSolver")
            _check(IDASetJacFn(mem, self.c_jac.address), "IDASetJacFn")
            for name, value in (("MaxNonlinIters", opts["max_nonlin_iters"]),
                                ("MaxConvFails", opts["max_conv_fails"])):
                _check(SETTERS[name](mem, int(value)), name)
            if self.bounds_check:
                _check(IDARootInit(mem, 1, self.c_root.address), "IDARootInit")
            _check(IDASetId(mem, ident), "IDASetId")
            for name, value in (("InitStep", 0.0), ("MinStep", 0.0), ("MaxStep", 0.0)):
                _check(SETTERS[name](mem, value), name)
            _check(SETTERS["MaxOrd"](mem, int(opts["max_order"])), "MaxOrd")
            _check(SETTERS["MaxNumSteps"](mem, int(opts["max_num_steps"])), "MaxNumSteps")
            tret = D()
            y_out = []
            status = 0
            for t in t_out:
                if t <= cap["t0"]:
                    y_out.append(view(yy).copy())
                    continue
                IDASetStopTime(mem, t_stop)   # as scikit-sundae's step(tstop=...)
                status = IDASolve(mem, float(t), ctypes.byref(tret), yy, yp, IDA_NORMAL)
                if status < 0:
                    break
                y_out.append(view(yy).copy())
            cpu = time.process_time() - cpu0
            wall = time.perf_counter() - wall0
            counts = {}
            for name in COUNTERS:
                box = LONG()
                GETTERS[name](mem, ctypes.byref(box))
                counts[name] = box.value
            z_end = view(yy).copy()
        finally:
            IDAFree(ctypes.byref(mem))
            SUNLinSolFree(LS)
            SUNMatDestroy(A)
            for v in (yy, yp, atol, ident):
                N_VDestroy(v)
            SUNContext_Free(ctypes.byref(ctx))
        ctl = a["ctl"].copy()
        return dict(status=status, cpu=cpu, wall=wall, t_end=tret.value, z_end=z_end,
                    steps=counts["NumSteps"],
                    # rejected attempts: error test, or a Newton failure not recovered by
                    # a fresh Jacobian (IDA's NumNonlinSolvConvFails counts those too)
                    failed=counts["NumErrTestFails"] + counts["NumStepSolveFails"],
                    newton_failures=counts["NumNonlinSolvConvFails"], y_out=np.array(y_out),
                    residuals=counts["NumResEvals"], jacobians=counts["NumJacEvals"],
                    newton_iterations=counts["NumNonlinSolvIters"],
                    root_calls=int(ctl[C_NROOT]), checks=int(ctl[C_NCHECK]),
                    callback_residuals=int(ctl[C_NRES]), callback_jacobians=int(ctl[C_NJAC]),
                    t_residual=ctl[C_TRES] * 1e-9, t_jacobian=ctl[C_TJAC] * 1e-9,
                    t_root=ctl[C_TROOT] * 1e-9)


# --- the other two ways -------------------------------------------------------------------
class _TimedIDA(IDA):
    """mol_paper's IDA, recording the CPU time and the final state of its run."""

    def run(self, system, t_start, y0, yp0, t_out, t_stop=None, *, progress=None):
        c = time.process_time()
        seg = super().run(system, t_start, y0, yp0, t_out, t_stop, progress=progress)
        object.__setattr__(self, "record", (time.process_time() - c, system, seg))
        return seg


def run_mol_paper(nodes: int, t_end: float) -> dict:
    solver = _TimedIDA()
    c, w = time.process_time(), time.perf_counter()
    sol = mp.simulate(scene(), t_end, t_eval=output_times(t_end), mesh=mp.Mesh(nodes),
                      solver=solver)
    cpu_total, wall = time.process_time() - c, time.perf_counter() - w
    cpu_run, phase, seg = solver.record
    st = sol.stats
    return dict(cpu=cpu_run, cpu_simulate=cpu_total, wall=wall, steps=st["steps"],
                failed=st["failed_steps"], residuals=st["residual_evaluations"],
                jacobians=st["jacobian_evaluations"],
                mean_sf=float(sol.mean_fiber_saturation()[-1]),
                sf_trajectory=np.asarray(sol.mean_fiber_saturation(), float),
                sf_own=trajectory(phase.disc, phase.wet, seg.y), y_end=seg.y_end.copy())


def run_sksundae(cap: dict, t_out, t_stop: float, own_hook: bool = False) -> dict:
    """scikit-sundae's IDA, the same options, mol_paper's residual and Jacobian methods
    of IDA's unknowns behind a hook that only calls them (no watch, no root function),
    or (``own_hook``) behind mol_paper's own residual hook (step watch, wall-time guard,
    finiteness check) without the root function."""
    opts = {k: v for k, v in cap["options"].items() if k not in ("eventsfn", "num_events")}
    unknowns = cap["unknowns"]
    count = [0]

    def trivial(t, z, zp, res):
        count[0] += 1
        unknowns.residual(t, z, zp, res)

    hook = cap["resfn"] if own_hook else trivial

    opts["jacfn"] = unknowns.jacobian
    solver = sksundae.ida.IDA(hook, **opts)
    c, w = time.process_time(), time.perf_counter()
    # as mol_paper's IDA: the dense Jacobian template allocated with ordinary pages
    # (numpy's switch), else it becomes resident with 2 MB pages at large meshes
    before = _set_madvise_hugepage(False) if _set_madvise_hugepage else None
    try:
        solver.init_step(cap["t0"], cap["z0"], cap["zp0"])
    finally:
        if _set_madvise_hugepage:
            _set_madvise_hugepage(before)
    m = ida_mem(solver)
    z_out = []
    for t in t_out:
        if t <= cap["t0"]:
            z_out.append(np.array(cap["z0"]))
            continue
        r = solver.step(float(t), method="normal", tstop=t_stop)
        if r.status < 0:
            raise RuntimeError(r.message)
        z_out.append(np.array(r.y, float))
    cpu, wall = time.process_time() - c, time.perf_counter() - w
    steps = ida_get(m, "NumSteps")
    failed = ida_get(m, "NumErrTestFails") + ida_get(m, "NumStepSolveFails")
    if own_hook:
        count[0] = hook.watch.nfev
    return dict(cpu=cpu, wall=wall, steps=steps, failed=failed, residuals=count[0],
                jacobians=ida_get(m, "NumJacEvals"), z_out=np.array(z_out))


def agreement(z_out, cap: dict, ref: dict) -> dict:
    """The mean fiber saturation at the end, its largest difference from mol_paper's
    run over the output times, and the largest difference of the final states."""
    aug = cap["aug"]
    states = np.asarray(z_out)[:, aug.pos]
    sf = trajectory(cap["disc"], cap["wet"], states)
    return dict(mean_sf=float(sf[-1]), max_dsf=float(np.max(np.abs(sf - ref["sf_own"]))),
                max_dy=float(np.max(np.abs(states[-1] - ref["y_end"]))))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--nodes", type=int, default=200)
    ap.add_argument("--t-end", type=float, default=10.0)
    ap.add_argument("--out", default=RESULTS)
    args = ap.parse_args()
    t_out = output_times(args.t_end)
    c = time.process_time()
    natives = {b: Native(capture(args.nodes, args.t_end), bounds_check=b)
               for b in (False, True)}
    print(f"callbacks compiled in {time.process_time() - c:.1f} s CPU")
    # warm-up: every compiled kernel loaded
    run_mol_paper(args.nodes, args.t_end)
    rows = []
    for rnd in range(args.rounds):
        ref = run_mol_paper(args.nodes, args.t_end)
        rows.append(dict(variant="mol_paper", round=rnd, **{k: ref[k] for k in (
            "cpu", "wall", "steps", "failed", "residuals", "jacobians")},
            mean_sf=ref["mean_sf"], cpu_simulate=ref["cpu_simulate"],
            max_dsf=float(np.max(np.abs(ref["sf_own"] - ref["sf_trajectory"])))))
        for own, name in ((False, "sksundae_trivial"), (True, "sksundae_hook")):
            cap = capture(args.nodes, args.t_end)
            tr = run_sksundae(cap, t_out, args.t_end, own_hook=own)
            rows.append(dict(variant=name, round=rnd, **{k: tr[k] for k in (
                "cpu", "wall", "steps", "failed", "residuals", "jacobians")},
                **agreement(tr["z_out"], cap, ref)))
        for bounds, lapack, name in ((False, False, "native"), (True, False, "native_bounds"),
                                     (False, True, "native_lapackband")):
            nat = natives[bounds]
            # a fresh problem each run: the work arrays of a new capture, untouched
            nat.rebind(capture(args.nodes, args.t_end))
            out = nat.run(t_out, args.t_end, lapack=lapack)
            if out["status"] < 0:
                raise RuntimeError(f"{name}: IDASolve returned {out['status']}")
            rows.append(dict(variant=name, round=rnd, **{k: out[k] for k in (
                "cpu", "wall", "steps", "failed", "residuals", "jacobians")},
                **agreement(out["y_out"], cap, ref), root_calls=out["root_calls"],
                checks=out["checks"]))
        print(f"round {rnd}: " + ", ".join(f"{r['variant']} {r['cpu']:.3f} s"
                                           for r in rows[-6:]))
    # the split of a native step (CPU time inside the callbacks; a separate run)
    natives[True].rebind(capture(args.nodes, args.t_end))
    split = natives[True].run(t_out, args.t_end, timing=True)
    floor = natives[True].clock_floor(np.zeros(4, np.int64), 20000) * 1e-9
    for key, calls in (("t_residual", split["callback_residuals"]),
                       ("t_jacobian", split["callback_jacobians"]),
                       ("t_root", split["root_calls"])):
        split[key] -= calls * floor
    print(f"clock: {1e9 * floor:.0f} ns per timed callback, subtracted")
    rows.append(dict(variant="native_bounds_timed", round=0, cpu=split["cpu"],
                     wall=split["wall"], steps=split["steps"], failed=split["failed"],
                     residuals=split["residuals"], jacobians=split["jacobians"],
                     t_residual=split["t_residual"], t_jacobian=split["t_jacobian"],
                     t_root=split["t_root"], root_calls=split["root_calls"],
                     checks=split["checks"]))
    os.makedirs(os.path.dirname(args.out), exist_ok=True)
    fields = ["variant", "round", "cpu", "wall", "steps", "failed", "residuals", "jacobians",
              "mean_sf", "max_dsf", "max_dy", "cpu_simulate", "root_calls", "checks",
              "t_residual", "t_jacobian", "t_root"]
    with open(args.out, "w", newline="") as fh:
        w = csv.DictWriter(fh, fields)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v)
                        for k, v in r.items() if k in fields})
    summarise(rows, ref)


def summarise(rows, ref) -> None:
    """Medians per variant, µs per step, ratios to mol_paper."""
    by = {}
    for r in rows:
        by.setdefault(r["variant"], []).append(r)
    base = np.median([r["cpu"] for r in by["mol_paper"]])
    for name, rs in by.items():
        cpu = float(np.median([r["cpu"] for r in rs]))
        r = rs[0]
        print(f"{name:20s} CPU {cpu:.3f} s  ({cpu / base:.2f}×)  steps {r['steps']} "
              f"({r['failed']} failed)  res/jac {r['residuals']}/{r['jacobians']}  "
              f"{1e6 * cpu / r['steps']:.1f} µs/step  mean S_f "
              f"{r.get('mean_sf', float('nan')):.10f}, max |Δ mean S_f(t)| "
              f"{r.get('max_dsf', float('nan')):.2g}, max |Δy(t_end)| "
              f"{r.get('max_dy', float('nan')):.2g}")
    t = by["native_bounds_timed"][0]
    n = t["steps"]
    untimed = float(np.median([r["cpu"] for r in by["native_bounds"]]))
    print(f"native split per step (callbacks timed in their own run, the clock's cost "
          f"subtracted; SUNDIALS = the untimed native_bounds run less the callbacks): "
          f"residual {1e6 * t['t_residual'] / n:.1f}, Jacobian "
          f"{1e6 * t['t_jacobian'] / n:.1f}, root {1e6 * t['t_root'] / n:.1f}, SUNDIALS "
          f"{1e6 * (untimed - t['t_residual'] - t['t_jacobian'] - t['t_root']) / n:.1f} µs; "
          f"root calls {t['root_calls']}, checks {t['checks']}")
    print(f"mol_paper mean S_f at t_end {ref['mean_sf']:.12f}, at the outputs "
          f"{np.round(ref['sf_trajectory'][::20], 6)}")


if __name__ == "__main__":
    main()
