"""CVODE without Python in its steps: the SUNDIALS libraries that scikit-sundae ships, called
through ctypes, with the compiled kernel's right-hand side and Jacobian as C callbacks.

Why: scikit-sundae calls back into Python for every right-hand side and every Jacobian. Each
crossing (the N_Vectors wrapped as numpy arrays, the Python callback, the inputs looked up, numba's
dispatch) costs some 10 us, about what the compiled kernel itself takes on the half car (152
states), and a band Jacobian is filled as an n-by-n array that is then copied into band storage.
``tools/bench.py`` times both paths (its row "through scikit-sundae's Python callbacks"). Here CVODE
is created and driven by ctypes calls (one ``CVode`` call per output time), and it calls two numba
``cfunc`` callbacks, :func:`_rhs_cb` and :func:`_jac_cb`, which read the state from CVODE's vectors
and call the kernel (:mod:`hisnet.assembly.compiled`) directly; the Jacobian is written straight into
CVODE's band matrix. The integration is the same (the same CVODE, BDF order, tolerances, band
half-bandwidths, grouped finite-difference Jacobian, maximum step and stop time), so the steps
match scikit-sundae's to round-off; ``tests/unit/test_native.py`` holds them together.

Used by :func:`hisnet.run.solve.integrate_scenario` for a segment whose loads and source flows
cannot change inside it (the paper's pulses between their edges) and whose road is flat or one the
callbacks evaluate themselves (:func:`pack_road`: an ISO 8608 road at a constant speed), when the
compiled kernel and the band solver are in use; any other segment, or a machine where the
libraries cannot be found or their layout is not the one expected (:func:`available` says why),
keeps scikit-sundae.

The linear solver here is, by default (``linear_solver: auto``), the sparse LU of
:mod:`hisnet.run.sparselu` rather than CVODE's band LU: CVODE forms its Newton matrix in a
SUNDIALS sparse matrix (CSC) and a band solver object is handed the LU's callbacks (its content
pointer and its setup, solve and housekeeping operations replaced, :meth:`NativeCvodeStepper._hand_over`;
SUNDIALS has no constructor for a solver written outside it that ctypes could reach). Measured
with ``linear_solver`` ``auto`` against ``band``, medians of 11 to 21 alternating runs of
``integrate_scenario`` on one machine: full car ``roll_100kNm`` 0.99 s against 1.34 s (the same
accuracy: 18,935 steps against 18,972), half car ``roll_50kNm`` 0.138 s against 0.145 s, full car
air-free 0.471 s against 0.656 s, and 2 s of the class C ride 2.71 s against 3.60 s.

With ``trace_steps`` a stepper takes CVODE's steps one at a time (:meth:`NativeCvodeStepper._traced`)
and records after each which state's weighted local error was the largest, for
:func:`hisnet.run.solve.step_limits`: the same integration, slower by the Python of each step.

The callbacks read CVODE's vectors through the serial N_Vector's layout (its content pointer, then
the data pointer after the length and ownership flag: SUNDIALS 6 and 7), which :func:`available`
checks against ``N_VGetArrayPointer`` before any run. A non-finite rate makes the right-hand side
return 1, SUNDIALS' recoverable failure: CVODE retries with a smaller step, and after its retries
the run fails with the first such state kept for the message. The callbacks' module is generated
beside the compiled kernel's (``_CALLBACKS_SOURCE``), compiled once per machine and kernel (with
the kernel 20.6 s from an empty cache on the project's machine, 17.9 s before the sparse LU's
callbacks) and then loaded from numba's cache (some 0.4 s).
"""

from __future__ import annotations

import ctypes
import functools
import glob
import hashlib
import os

import numpy as np

#: CVODE's constants (cvode.h)
CV_BDF = 2
CV_NORMAL = 1
CV_ONE_STEP = 2
CV_SUCCESS = 0
CV_TSTOP_RETURN = 1

#: output times one ``step()`` of :class:`NativeCvodeStepper` passes before it returns to the
#: solver's loop, which then writes them and checks the fluid mass (hisnet.run.solve._MassGuard,
#: every as many samples) and the progress: the loop's Python, some 30 us a pass, paid once for
#: fifty output times
BATCH = 50

#: user-data slots (an int64 array whose address CVODE hands to the callbacks)
(
    U_N,  # number of states
    U_DATA_OFF,  # byte offset of the data pointer in a serial N_Vector's content
    U_PERM,
    U_YSYS,
    U_FSYS,
    U_FEXT,
    U_N_FEXT,
    U_QSRC,
    U_N_QSRC,
    U_ZR,
    U_ZRD,
    U_N_ROAD,
    U_FP,
    U_N_FP,
    U_IP,
    U_N_IP,
    U_BAND,  # the values of CVODE's matrix (band or sparse: the one given to CVodeSetLinearSolver)
    U_N_BAND,
    U_POS,  # int64[nnz]: each Jacobian pattern entry's place among those values
    U_NNZ,
    U_JDATA,
    U_Y0,  # the kernel's Jacobian slots: the state and rates it differences about
    U_F0,
    U_BAD,  # float64[2 + n]: flag, time, state of the earliest non-finite rate
    U_ROAD_I,  # a road driven at a constant speed (see pack_road): its int64 and float64 arrays
    U_N_ROAD_I,
    U_ROAD_F,
    U_N_ROAD_F,
    # the sparse LU (hisnet.run.sparselu) when it is CVODE's linear solver: the SUNDIALS sparse
    # matrix's index values and pointers (int32, restored at each Jacobian: SUNMatZero clears
    # them), their values to restore, each pattern entry's place in the matrix's data, the LU's
    # index arrays (one int64 array, LU_* offsets at its head), its filled storage, its factors
    # as the solve reads them (L and U row by row, the pivots' inverses) and scratch
    U_SP_IV,
    U_SP_IP,
    U_SP_IV0,
    U_SP_IP0,
    U_SP_NNZ,
    U_LU_I,
    U_LU_A,
    U_N_LU_A,
    U_LU_L,
    U_LU_U,
    U_LU_DINV,
    U_LU_Z,
    U_SIZE,
) = range(41)

#: the index arrays of hisnet.run.sparselu.plan that the callbacks read, in their order in U_LU_I
LU_ARRAYS = ("src", "diag", "dsrc", "lp", "lpos", "up", "upos", "upd", "lfrom", "order", "lrp", "lcol", "ucol")
(LU_SRC, LU_DIAG, LU_DSRC, LU_LP, LU_LPOS, LU_UP, LU_UPOS, LU_UPD, LU_LFROM, LU_ORDER, LU_LRP, LU_LCOL, LU_UCOL) = (
    range(13)
)


class NativeUnavailable(RuntimeError):
    """The SUNDIALS libraries could not be used directly (the reason is the message)."""


def _lib_dir() -> str:
    import sksundae

    root = os.path.dirname(os.path.dirname(sksundae.__file__))
    for name in ("scikit_sundae.libs", "sksundae.libs"):
        d = os.path.join(root, name)
        if os.path.isdir(d):
            return d
    raise NativeUnavailable(f"scikit-sundae's bundled libraries are not in {root}")


def _find(d: str, stem: str) -> str:
    hits = sorted(glob.glob(os.path.join(d, f"lib{stem}-*.so*")) + glob.glob(os.path.join(d, f"lib{stem}.so*")))
    if not hits:
        raise NativeUnavailable(f"lib{stem} is not among scikit-sundae's libraries in {d}")
    return hits[0]


class _Sundials:
    """The functions of SUNDIALS' core, CVODE, serial vector, band matrix and band solver that a
    run calls, with their argument types."""

    def __init__(self):
        import sksundae._cy_common as common
        import sksundae._cy_cvode  # noqa: F401 - loads the libraries into the process

        cfg = common.config
        if cfg.get("SUNDIALS_FLOAT_TYPE") != "double":
            raise NativeUnavailable(f"SUNDIALS was built for {cfg.get('SUNDIALS_FLOAT_TYPE')}, not double")
        idx = {"int": ctypes.c_int32, "long int": ctypes.c_int64}.get(cfg.get("SUNDIALS_INT_TYPE"))
        if idx is None:
            raise NativeUnavailable(f"unknown SUNDIALS index type {cfg.get('SUNDIALS_INT_TYPE')!r}")
        self.index = idx
        d = _lib_dir()
        libs = [ctypes.CDLL(_find(d, s)) for s in ("sundials_core", "sundials_nvecserial", "sundials_sunmatrixband")]
        libs += [
            ctypes.CDLL(_find(d, s)) for s in ("sundials_sunlinsolband", "sundials_cvode", "sundials_sunmatrixsparse")
        ]
        core, nvec, mat, ls, cv, smat = libs
        P, I, D, L = ctypes.c_void_p, ctypes.c_int, ctypes.c_double, ctypes.c_long
        PL = ctypes.POINTER(ctypes.c_long)

        def fn(lib, name, res, *args):
            f = getattr(lib, name)
            f.restype, f.argtypes = res, list(args)
            setattr(self, name, f)

        fn(smat, "SUNSparseMatrix", P, idx, idx, idx, I, P)
        fn(smat, "SUNSparseMatrix_Data", ctypes.POINTER(D), P)
        fn(smat, "SUNSparseMatrix_IndexValues", ctypes.POINTER(idx), P)
        fn(smat, "SUNSparseMatrix_IndexPointers", ctypes.POINTER(idx), P)
        # the band solver's operations, by address: a band solver's operations table is found by
        # them, and its setup and solve replaced by the sparse LU's (see NativeCvodeStepper)
        self.band_ops = {
            op: ctypes.cast(getattr(ls, f"SUNLinSol{op}_Band"), ctypes.c_void_p).value
            for op in ("GetType", "GetID", "Initialize", "Setup", "Solve", "LastFlag", "Space", "Free")
        }

        fn(core, "SUNContext_Create", I, I, ctypes.POINTER(P))
        fn(core, "SUNContext_Free", I, ctypes.POINTER(P))
        fn(core, "SUNContext_ClearErrHandlers", I, P)
        fn(nvec, "N_VNew_Serial", P, idx, P)
        fn(nvec, "N_VGetArrayPointer", ctypes.POINTER(D), P)
        fn(core, "N_VDestroy", None, P)
        fn(mat, "SUNBandMatrix", P, idx, idx, idx, P)
        fn(mat, "SUNBandMatrix_Data", ctypes.POINTER(D), P)
        fn(mat, "SUNBandMatrix_LDim", idx, P)
        fn(mat, "SUNBandMatrix_StoredUpperBandwidth", idx, P)
        fn(core, "SUNMatDestroy", None, P)
        fn(ls, "SUNLinSol_Band", P, P, P, P)
        fn(core, "SUNLinSolFree", I, P)
        fn(cv, "CVodeCreate", P, I, P)
        fn(cv, "CVodeInit", I, P, P, D, P)
        fn(cv, "CVodeSVtolerances", I, P, D, P)
        fn(cv, "CVodeSetUserData", I, P, P)
        fn(cv, "CVodeSetLinearSolver", I, P, P, P)
        fn(cv, "CVodeSetJacFn", I, P, P)
        fn(cv, "CVodeSetMaxOrd", I, P, I)
        fn(cv, "CVodeSetMaxNumSteps", I, P, L)
        fn(cv, "CVodeSetMaxStep", I, P, D)
        fn(cv, "CVodeSetStopTime", I, P, D)
        fn(cv, "CVode", I, P, D, P, ctypes.POINTER(D), I)
        fn(cv, "CVodeGetDky", I, P, D, I, P)
        fn(cv, "CVodeGetNumSteps", I, P, PL)
        fn(cv, "CVodeGetNumRhsEvals", I, P, PL)
        fn(cv, "CVodeGetNumJacEvals", I, P, PL)
        fn(cv, "CVodeGetNumLinSolvSetups", I, P, PL)
        fn(cv, "CVodeGetReturnFlagName", ctypes.c_char_p, L)
        fn(cv, "CVodeGetEstLocalErrors", I, P, P)
        fn(cv, "CVodeGetErrWeights", I, P, P)
        fn(cv, "CVodeGetLastStep", I, P, ctypes.POINTER(D))
        fn(cv, "CVodeGetCurrentTime", I, P, ctypes.POINTER(D))
        fn(cv, "CVodeFree", None, ctypes.POINTER(P))
        self.data_offset = self._data_offset()

    def _data_offset(self) -> int:
        """The byte offset of the data pointer in a serial N_Vector's content, found by reading a
        new vector's content against ``N_VGetArrayPointer`` (the callbacks read it so)."""
        ctx = ctypes.c_void_p()
        if self.SUNContext_Create(0, ctypes.byref(ctx)) != 0:
            raise NativeUnavailable("SUNContext_Create failed")
        try:
            v = self.N_VNew_Serial(3, ctx)
            try:
                want = ctypes.cast(self.N_VGetArrayPointer(v), ctypes.c_void_p).value
                content = ctypes.c_void_p.from_address(v).value
                for off in (8, 16):
                    if ctypes.c_void_p.from_address(content + off).value == want:
                        return off
                raise NativeUnavailable("the serial N_Vector's layout is not the one the callbacks read")
            finally:
                self.N_VDestroy(v)
        finally:
            self.SUNContext_Free(ctypes.byref(ctx))


@functools.lru_cache(maxsize=1)
def _sundials() -> _Sundials:
    return _Sundials()


# the callbacks' module, written next to the compiled kernel's (it imports the kernel's functions
# from it by name) so that numba caches both; ``{kernel}`` is the kernel module's name, ``{slots}``
# the user-data slot numbers
_CALLBACKS_SOURCE = '''"""hisnet's CVODE callbacks, generated by hisnet.run.native: do not edit."""

import math

from numba import carray, cfunc, njit, types
from numba.extending import intrinsic

from {kernel} import _jacobian_kernel, _rhs_ordered

from hisnet.run import sparselu

{slots}


def _pointer_to(dtype):
    """An intrinsic reading an int64 address as a pointer to ``dtype`` (for carray)."""
    pointer = types.CPointer(dtype)

    @intrinsic
    def cast(typingctx, addr):
        def codegen(context, builder, signature, args):
            return builder.inttoptr(args[0], context.get_value_type(pointer))

        return pointer(types.int64), codegen

    return cast


_f64p = _pointer_to(types.float64)
_i64p = _pointer_to(types.int64)
_i32p = _pointer_to(types.int32)
_lu_factor = njit(cache=True)(sparselu.factor)
_lu_solve = njit(cache=True)(sparselu.solve)


@intrinsic
def _addr(typingctx, ptr):
    sig = types.int64(types.voidptr)

    def codegen(context, builder, signature, args):
        return builder.ptrtoint(args[0], context.get_value_type(types.int64))

    return sig, codegen


@njit(inline="always", cache=True)
def _vec(u, nv):
    """The data of the serial N_Vector ``nv`` (a pointer) as a float64 array of u[U_N]."""
    content = carray(_i64p(_addr(nv)), 1)[0]
    return carray(_f64p(carray(_i64p(content + u[U_DATA_OFF]), 1)[0]), u[U_N])


@njit(inline="always", cache=True)
def _f(u, slot, n):
    return carray(_f64p(u[slot]), n)


@njit(cache=True)
def _road(u, t):
    """The tyre contacts' heights and rates at time ``t`` into the ZR and ZRD slots, from the road
    of hisnet.run.native.pack_road (nothing when there is none): TrackWheel.__call__ and
    _Periodic.__call__ of hisnet.input, operation for operation."""
    ni = u[U_N_ROAD_I]
    if ni == 0:
        return
    ri = carray(_i64p(u[U_ROAD_I]), ni)
    rf = _f(u, U_ROAD_F, u[U_N_ROAD_F])
    zr = _f(u, U_ZR, u[U_N_ROAD])
    zrd = _f(u, U_ZRD, u[U_N_ROAD])
    for k in range(u[U_N_ROAD]):
        zr[k] = 0.0
        zrd[k] = 0.0
    n_entries = ri[0]
    for e in range(n_entries):
        k = ri[1 + 2 * e]
        p = ri[2 + 2 * e]
        n_int = ri[1 + 2 * n_entries + 2 * p]
        base = ri[2 + 2 * n_entries + 2 * p]
        v = rf[3 * e + 2]
        x = rf[3 * e] + v * t + rf[3 * e + 1]
        length = rf[3 * n_entries + 2 * p]
        spacing = rf[3 * n_entries + 2 * p + 1]
        xm = x % length
        i = min(int(xm / spacing), n_int - 1)
        uu = xm - i * spacing
        c0 = rf[base + 4 * i]
        c1 = rf[base + 4 * i + 1]
        c2 = rf[base + 4 * i + 2]
        c3 = rf[base + 4 * i + 3]
        zr[k] += ((c0 * uu + c1) * uu + c2) * uu + c3
        zrd[k] += ((3.0 * c0 * uu + 2.0 * c1) * uu + c2) * v


RHS_SIG = types.int32(types.float64, types.voidptr, types.voidptr, types.voidptr)
JAC_SIG = types.int32(types.float64, *([types.voidptr] * 7))


@cfunc(RHS_SIG, nopython=True, cache=True)
def rhs_cb(t, y, ydot, ud):
    """CVRhsFn: the kernel's rates of CVODE's state ``y`` into ``ydot``; 1 (retry) if one is not finite."""
    u = carray(_i64p(_addr(ud)), U_SIZE)
    n = u[U_N]
    yv = _vec(u, y)
    perm = carray(_i64p(u[U_PERM]), n)
    _road(u, t)
    ok = _rhs_ordered(
        yv,
        perm,
        _f(u, U_YSYS, n),
        _f(u, U_FSYS, n),
        _f(u, U_FEXT, u[U_N_FEXT]),
        _f(u, U_QSRC, u[U_N_QSRC]),
        _f(u, U_ZR, u[U_N_ROAD]),
        _f(u, U_ZRD, u[U_N_ROAD]),
        _vec(u, ydot),
        _f(u, U_FP, u[U_N_FP]),
        carray(_i64p(u[U_IP]), u[U_N_IP]),
    )
    if ok:
        return 0
    bad = _f(u, U_BAD, n + 2)
    if bad[0] == 0.0 or t < bad[1]:  # the earliest non-finite rate, in the system's order
        bad[0] = 1.0
        bad[1] = t
        for k in range(n):
            bad[2 + perm[k]] = yv[k]
    return 1


@cfunc(JAC_SIG, nopython=True, cache=True)
def jac_cb(t, y, fy, jm, ud, tmp1, tmp2, tmp3):
    """CVLsJacFn: the kernel's grouped difference Jacobian about ``y`` (rates ``fy``), written into
    the band matrix whose data, leading dimension and stored upper bandwidth the user data holds."""
    u = carray(_i64p(_addr(ud)), U_SIZE)
    n = u[U_N]
    yv = _vec(u, y)
    fv = _vec(u, fy)
    perm = carray(_i64p(u[U_PERM]), n)
    y0 = _f(u, U_Y0, n)
    f0 = _f(u, U_F0, n)
    for k in range(n):
        y0[perm[k]] = yv[k]
        f0[perm[k]] = fv[k]
    _road(u, t)
    nnz = u[U_NNZ]
    data = _f(u, U_JDATA, nnz)
    _jacobian_kernel(
        _f(u, U_FEXT, u[U_N_FEXT]),
        _f(u, U_QSRC, u[U_N_QSRC]),
        _f(u, U_ZR, u[U_N_ROAD]),
        _f(u, U_ZRD, u[U_N_ROAD]),
        False,
        data,
        _f(u, U_FP, u[U_N_FP]),
        carray(_i64p(u[U_IP]), u[U_N_IP]),
    )
    if u[U_LU_I] != 0:  # the sparse matrix of the sparse LU: its structure restored first
        sn = u[U_SP_NNZ]
        iv = carray(_i32p(u[U_SP_IV]), sn)
        iv0 = carray(_i32p(u[U_SP_IV0]), sn)
        ip = carray(_i32p(u[U_SP_IP]), n + 1)
        ip0 = carray(_i32p(u[U_SP_IP0]), n + 1)
        for e in range(sn):
            iv[e] = iv0[e]
        for e in range(n + 1):
            ip[e] = ip0[e]
    values = _f(u, U_BAND, u[U_N_BAND])
    pos = carray(_i64p(u[U_POS]), nnz)
    finite = True
    for e in range(nnz):
        values[pos[e]] = data[e]
        if not math.isfinite(data[e]):
            finite = False
    return 0 if finite else 1


@njit(inline="always", cache=True)
def _user(ls):
    """The user data of a sparse-LU linear solver ``ls``: its content pointer, set to it."""
    return carray(_i64p(carray(_i64p(_addr(ls)), 1)[0]), U_SIZE)


@njit(inline="always", cache=True)
def _lu(u, k):
    """Index array ``k`` (LU_*) of the sparse LU."""
    head = carray(_i64p(u[U_LU_I]), k + 2)
    return carray(_i64p(u[U_LU_I] + 8 * head[k]), head[k + 1] - head[k])


@cfunc(types.int32(types.voidptr), nopython=True, cache=True)
def lu_none_cb(ls):
    """SUNLinSolInitialize, SUNLinSolLastFlag, SUNLinSolFree: nothing to do, no failure to report
    (the solver is freed as a band solver, see close())."""
    return 0


@cfunc(types.int32(types.voidptr, types.voidptr, types.voidptr), nopython=True, cache=True)
def lu_space_cb(ls, lenrw, leniw):
    u = _user(ls)
    n_lu = u[U_N_LU_A] + len(_lu(u, LU_LFROM)) + len(_lu(u, LU_UPOS)) + 2 * u[U_N]
    carray(_i64p(_addr(lenrw)), 1)[0] = n_lu
    carray(_i64p(_addr(leniw)), 1)[0] = 0
    return 0


@cfunc(types.int32(types.voidptr, types.voidptr), nopython=True, cache=True)
def lu_setup_cb(ls, mat):
    """SUNLinSolSetup: the sparse LU of CVODE's M = I - gamma*J (its data, the plan's structure);
    1 (recoverable: CVODE retries with a smaller step) when a pivot is too small."""
    u = _user(ls)
    lfrom = _lu(u, LU_LFROM)
    upos = _lu(u, LU_UPOS)
    return _lu_factor(
        _f(u, U_BAND, u[U_SP_NNZ]),
        _f(u, U_LU_A, u[U_N_LU_A]),
        _lu(u, LU_SRC),
        _lu(u, LU_DIAG),
        _lu(u, LU_DSRC),
        _lu(u, LU_LP),
        _lu(u, LU_LPOS),
        _lu(u, LU_UP),
        upos,
        _lu(u, LU_UPD),
        _f(u, U_LU_L, len(lfrom)),
        lfrom,
        _f(u, U_LU_U, len(upos)),
        _f(u, U_LU_DINV, u[U_N]),
        _f(u, U_LU_Z, u[U_N]),  # the solve's scratch: the pivot's row while it is eliminated
    )


LU_SOLVE_SIG = types.int32(types.voidptr, types.voidptr, types.voidptr, types.voidptr, types.float64)


@cfunc(LU_SOLVE_SIG, nopython=True, cache=True)
def lu_solve_cb(ls, mat, x, b, tol):
    """SUNLinSolSolve: x = M^-1 b from the last setup's factors."""
    u = _user(ls)
    n = u[U_N]
    _lu_solve(
        _f(u, U_LU_L, len(_lu(u, LU_LFROM))),
        _f(u, U_LU_U, len(_lu(u, LU_UPOS))),
        _f(u, U_LU_DINV, n),
        _vec(u, b),
        _vec(u, x),
        _f(u, U_LU_Z, n),
        _lu(u, LU_ORDER),
        _lu(u, LU_LRP),
        _lu(u, LU_LCOL),
        _lu(u, LU_UP),
        _lu(u, LU_UCOL),
    )
    return 0
'''


@functools.lru_cache(maxsize=1)
def _callbacks():
    """The two C callbacks (numba cfunc objects): the module of ``_CALLBACKS_SOURCE``, written
    beside the compiled kernel's and imported, compiled once per machine and kernel (numba's
    cache), then loaded."""
    import importlib.util
    import sys

    from hisnet.assembly import compiled

    compiled._jit()  # the kernel module imported, its functions made dispatchers
    kernel = compiled.kernel_file()
    slots = "\n".join(
        f"{k} = {v}" for k, v in sorted(globals().items()) if k.startswith(("U_", "LU_")) and isinstance(v, int)
    )
    text = _CALLBACKS_SOURCE.format(kernel=kernel.stem, slots=slots)
    key = hashlib.sha256(text.encode()).hexdigest()[:12]
    path = kernel.with_name(f"{kernel.stem}_cvode_{key}.py")
    if not path.is_file() or path.read_text(encoding="utf-8") != text:
        tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, path)  # atomic: another process may be reading it
    name = path.stem
    module = sys.modules.get(name)
    if module is None:
        spec = importlib.util.spec_from_file_location(name, path)
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        spec.loader.exec_module(module)
    return module


def pack_road(scenario, corners) -> tuple[np.ndarray, np.ndarray] | None:
    """The road of ``scenario`` at ``corners`` as the callbacks evaluate it, or None when it is not
    one they can: every input a wheel on a track (:class:`hisnet.input.scenarios.TrackWheel`)
    driven at a constant speed, on an ISO 8608 profile (a periodic cubic spline on a uniform grid,
    :class:`hisnet.input.roads._Periodic`); ramps, bumps, speed tables and measured profiles keep
    the Python callbacks. The arithmetic is :meth:`TrackWheel.__call__`'s and ``_Periodic``'s, in
    the same order, so the heights are the same to the last bit.

    Layout: ints ``[n_entries, (corner, path) per entry, (n_intervals, offset) per path]``;
    floats ``[(start_distance, x, v) per entry, (length, spacing) per path, coefficients]``, ``x``
    the entry's corner offset, ``v`` its speed and ``offset`` where in the floats the path's
    coefficients ``(c0, c1, c2, c3)`` start, interval by interval; a wheel is at
    ``(start_distance + v*t) + x``."""
    from hisnet.input import roads
    from hisnet.input.scenarios import TrackWheel

    road = getattr(scenario, "road", None)
    if not road:
        return None
    entries, paths, path_ids = [], [], {}
    for k, c in enumerate(corners):
        for pr in road.get(c, ()):
            if type(pr) is not TrackWheel or pr.track.speed.constant is None:
                return None
            path = pr._path
            if type(path) is not roads._Periodic:
                return None
            p = path_ids.setdefault(id(path), len(paths))
            if p == len(paths):
                paths.append(path)
            entries.append(((k, p), (pr.track.start_distance, pr.x, pr.track.speed.constant)))
    coefs = [np.ascontiguousarray(p.coef.T).ravel() for p in paths]  # c0..c3 of each interval in turn
    offsets = 3 * len(entries) + 2 * len(paths) + np.cumsum([0] + [len(c) for c in coefs[:-1]])
    ints = [len(entries)] + [i for ids, _ in entries for i in ids]
    ints += [i for p, off in zip(paths, offsets) for i in (p.coef.shape[1], int(off))]
    head = [x for _, xs in entries for x in xs] + [x for p in paths for x in (p.length, p.spacing)]
    return np.asarray(ints, dtype=np.int64), np.concatenate([np.asarray(head, dtype=np.float64)] + coefs)


def available() -> str | None:
    """None when CVODE can be driven directly here, else why not."""
    try:
        _sundials()
        from hisnet.assembly import compiled

        if not compiled.available():
            return "numba is not installed"
    except (NativeUnavailable, OSError, AttributeError, ImportError) as exc:
        return str(exc)
    return None


#: the band solver's operations the sparse LU takes over (NativeCvodeStepper._hand_over)
LU_OPS = ("Initialize", "Setup", "Solve", "LastFlag", "Space", "Free")


def _ops_table(ls: int):
    """The operations table (16 pointers) of the band linear solver ``ls``: the pointer among its
    first fields after the content (SUNDIALS 7.9 has ``content, python, ops, sunctx``; earlier
    versions ``content, ops, sunctx``) to a table holding the band solver's setup."""
    setup = _sundials().band_ops["Setup"]
    for field in (1, 2, 3):
        ops = ctypes.c_void_p.from_address(ls + 8 * field).value
        if ops:
            table = (ctypes.c_void_p * 16).from_address(ops)
            if setup in table[:]:
                return table
    raise NativeUnavailable("the band solver's operations table was not found")


def _op_slots(table) -> dict[str, int]:
    """Where each of the band solver's operations sits in its operations ``table``."""
    where = {}
    for k in range(16):
        for op, addr in _sundials().band_ops.items():
            if table[k] == addr:
                where[op] = k
    missing = set(LU_OPS) - set(where)
    if missing:
        raise NativeUnavailable(f"the band solver's operations table lacks {', '.join(sorted(missing))}")
    return where


@functools.lru_cache(maxsize=1)
def sparse_lu() -> str | None:
    """None when the sparse LU (:mod:`hisnet.run.sparselu`) can be CVODE's linear solver here, else
    why not: its callbacks read the sparse matrix's indices as 32-bit integers (SUNDIALS' index
    type in scikit-sundae's build), and a band solver's operations table must be found (a small one
    is made and looked at)."""
    try:
        lib = _sundials()
        if lib.index is not ctypes.c_int32:
            return "SUNDIALS' index type is not 32-bit"
        ctx = ctypes.c_void_p()
        if lib.SUNContext_Create(0, ctypes.byref(ctx)) != 0:
            return "SUNContext_Create failed"
        try:
            y = lib.N_VNew_Serial(3, ctx)
            a = lib.SUNBandMatrix(3, 0, 0, ctx)
            ls = lib.SUNLinSol_Band(y, a, ctx)
            try:
                _op_slots(_ops_table(ls))
            finally:
                lib.SUNLinSolFree(ls)
                lib.SUNMatDestroy(a)
                lib.N_VDestroy(y)
        finally:
            lib.SUNContext_Free(ctypes.byref(ctx))
    except (NativeUnavailable, OSError, AttributeError) as exc:
        return str(exc)
    return None


def _address(a: np.ndarray) -> int:
    return int(a.ctypes.data)


class SegmentOutputs:
    """The output times a CVODE segment stops at, and its samples: the part of a CVODE stepper that
    does not depend on how CVODE is called (:class:`NativeCvodeStepper` here, scikit-sundae's in
    :mod:`hisnet.run.solve`). A subclass calls :meth:`_start` and gives :meth:`_interpolate`."""

    def _start(self, t0, y0, t_bound, grid) -> None:
        self.t, self.y = float(t0), np.array(y0, dtype=float)
        self.t_bound = float(t_bound)
        # the output times this segment passes, then its end; one within round-off of the start
        # takes the start's state (CVODE refuses an output time that close: "tout too close to t0")
        near = 64.0 * np.finfo(float).eps * max(abs(t0), abs(t_bound))
        self._y0, self._near = self.y, t0 + near
        inside = grid[(grid > self._near) & (grid < t_bound)]
        self._targets = [float(tk) for tk in inside] + [float(t_bound)]
        self._next = 0
        self.status = "running"

    def _reached(self, t, y, target) -> None:
        """A ``step()`` to ``target`` returned at time ``t`` with the state ``y`` (system order)."""
        if t >= target:
            self._next += 1
        self._set(float(t), y)

    def _set(self, t, y) -> None:
        """The time and state (system order) a ``step()`` ends at."""
        self.t, self.y = t, y
        if self.t >= self.t_bound:
            self.status = "finished"

    def _interpolate(self, tk: float) -> np.ndarray:  # pragma: no cover - each subclass gives its own
        raise NotImplementedError

    def sample(self, ts):
        """The states at output times ``ts`` (s), none later than the last ``step()``'s time: each
        is a time ``step()`` stopped at (the last one) or lies within round-off of the segment's
        start (its state), so CVODE is never asked to interpolate outside its last step."""
        out = np.empty((len(ts), len(self.y)))
        for k, tk in enumerate(ts):
            if tk >= self.t:
                out[k] = self.y
            elif tk <= self._near:
                out[k] = self._y0
            else:
                out[k] = self._interpolate(float(tk))
        return out


class NativeCvodeStepper(SegmentOutputs):
    """CVODE's BDF with the band solver, or the sparse LU of the plan ``lu``
    (:func:`hisnet.run.sparselu.plan`, in CVODE's order), over one segment whose inputs are constant: the interface
    of :class:`hisnet.run.solve._CvodeStepper` (``step``, ``sample``, ``t``, ``y``, ``status``,
    ``steps``, ``nfev``, ``njev``, ``nlu``), with ``ordered`` an
    :class:`hisnet.assembly.compiled.OrderedRHS` (its ``perm`` is CVODE's order) and ``inputs``
    the segment's loads, source flows and road (``(f_ext, q_src, road)``, road None: flat, or
    ``road`` the :func:`pack_road` of a track the callbacks evaluate themselves). When a
    step fails, ``bad`` (a dict, the solver's record of the earliest non-finite rate) gets that
    rate's time, state and rates, as scikit-sundae's Python callback would have written them."""

    def __init__(
        self, ordered, inputs, t0, y0, t_bound, opts, atol, lower, upper, max_step, grid, bad=None, road=None, lu=None
    ):
        lib = _sundials()
        cbs = _callbacks()
        rhs_cb, jac_cb = cbs.rhs_cb, cbs.jac_cb
        self._lib = lib
        base = ordered.base
        n = base.n_states
        self._perm = perm = ordered.perm
        self._iperm = np.argsort(perm)
        f_ext, q_src, zr, zrd = base._inputs(*inputs)
        # every array whose address the callbacks read is kept on self for the stepper's life
        self._keep = keep = dict(
            perm=perm,
            ysys=np.empty(n),
            fsys=np.empty(n),
            f_ext=np.array(f_ext, dtype=float),
            q_src=np.array(q_src, dtype=float),
            zr=np.array(zr, dtype=float),
            zrd=np.array(zrd, dtype=float),
            fp=base._fp,
            ip=base._ip,
            jdata=np.empty(base.jac_pattern.nnz),
            bad=np.zeros(n + 2),
            road_i=np.zeros(1, dtype=np.int64) if road is None else road[0],
            road_f=np.zeros(1) if road is None else road[1],
        )
        self._bad = keep["bad"]
        self._bad_record = bad
        self._base = base
        self.calls_per_jacobian = base.calls_per_jacobian
        self._ctx = ctypes.c_void_p()
        self._mem = ctypes.c_void_p()
        self._vectors = []
        self.linear_solver = "band" if lu is None else "sparse"
        self._A = self._LS = self._A_band = None
        self._ls_restore = None  # the band solver's content and operations, while the sparse LU holds them
        if lib.SUNContext_Create(0, ctypes.byref(self._ctx)) != 0:
            raise RuntimeError("SUNContext_Create failed")
        lib.SUNContext_ClearErrHandlers(self._ctx)  # failures come back as return flags
        self._y = self._vector(np.asarray(y0, dtype=float)[perm])
        tol = self._vector(np.asarray(atol, dtype=float)[perm])
        self._out = self._vector(np.zeros(n))
        if lu is None:
            self._A = lib.SUNBandMatrix(n, upper, lower, self._ctx)
            self._LS = lib.SUNLinSol_Band(self._y, self._A, self._ctx)
            if not (self._A and self._LS):
                raise RuntimeError("SUNDIALS could not create the band matrix or its solver")
            band = ctypes.cast(lib.SUNBandMatrix_Data(self._A), ctypes.c_void_p).value
            ldim = lib.SUNBandMatrix_LDim(self._A)
            smu = lib.SUNBandMatrix_StoredUpperBandwidth(self._A)
            i, j = ordered.rows, ordered.cols  # entry (i, j) of column j sits at j*ldim + i - j + smu
            keep["pos"] = np.ascontiguousarray(j * ldim + i - j + smu, dtype=np.int64)
            n_values = ldim * n
        else:
            band = self._sparse_matrix(lu, keep)
            n_values = len(lu["csc_indices"])
        u = np.zeros(U_SIZE, dtype=np.int64)
        u[U_N], u[U_DATA_OFF] = n, lib.data_offset
        for slot, key in (
            (U_PERM, "perm"),
            (U_YSYS, "ysys"),
            (U_FSYS, "fsys"),
            (U_FEXT, "f_ext"),
            (U_QSRC, "q_src"),
            (U_ZR, "zr"),
            (U_ZRD, "zrd"),
            (U_FP, "fp"),
            (U_IP, "ip"),
            (U_JDATA, "jdata"),
            (U_BAD, "bad"),
            (U_ROAD_I, "road_i"),
            (U_ROAD_F, "road_f"),
        ):
            u[slot] = _address(keep[key])
        u[U_N_FEXT], u[U_N_QSRC], u[U_N_ROAD] = len(keep["f_ext"]), len(keep["q_src"]), len(keep["zr"])
        u[U_N_FP], u[U_N_IP] = len(base._fp), len(base._ip)
        u[U_N_ROAD_I], u[U_N_ROAD_F] = (0, 0) if road is None else (len(road[0]), len(road[1]))
        u[U_BAND], u[U_N_BAND], u[U_POS] = band, n_values, _address(keep["pos"])
        if lu is not None:
            u[U_SP_IV], u[U_SP_IP], u[U_SP_NNZ] = self._sparse_index
            for slot, key in (
                (U_SP_IV0, "sp_iv0"),
                (U_SP_IP0, "sp_ip0"),
                (U_LU_I, "lu_i"),
                (U_LU_A, "lu_a"),
                (U_LU_L, "lu_l"),
                (U_LU_U, "lu_u"),
                (U_LU_DINV, "lu_dinv"),
                (U_LU_Z, "lu_z"),
            ):
                u[slot] = _address(keep[key])
            u[U_N_LU_A] = len(keep["lu_a"])
        u[U_NNZ] = base.jac_pattern.nnz
        u[U_Y0], u[U_F0] = _address(base._y0), _address(base._f0)
        keep["u"] = u
        if lu is not None:
            self._hand_over(cbs, u)
        mem = lib.CVodeCreate(CV_BDF, self._ctx)
        if not mem:
            raise RuntimeError("CVodeCreate failed")
        self._mem = ctypes.c_void_p(mem)
        checks = (
            ("CVodeInit", lib.CVodeInit(self._mem, rhs_cb.address, float(t0), self._y)),
            ("CVodeSVtolerances", lib.CVodeSVtolerances(self._mem, float(opts.rtol), tol)),
            ("CVodeSetUserData", lib.CVodeSetUserData(self._mem, _address(u))),
            ("CVodeSetLinearSolver", lib.CVodeSetLinearSolver(self._mem, self._LS, self._A)),
            ("CVodeSetJacFn", lib.CVodeSetJacFn(self._mem, jac_cb.address)),
            ("CVodeSetMaxOrd", lib.CVodeSetMaxOrd(self._mem, int(opts.max_order))),
            ("CVodeSetMaxNumSteps", lib.CVodeSetMaxNumSteps(self._mem, 1_000_000)),
            ("CVodeSetMaxStep", lib.CVodeSetMaxStep(self._mem, float(max_step) if np.isfinite(max_step) else 0.0)),
            ("CVodeSetStopTime", lib.CVodeSetStopTime(self._mem, float(t_bound))),
        )
        for name, flag in checks:
            if flag < 0:
                raise RuntimeError(f"{name} failed: {self._flag_name(flag)}")
        self._tret = ctypes.c_double()
        self._start(t0, y0, t_bound, grid)
        self._out_view = np.ctypeslib.as_array(lib.N_VGetArrayPointer(self._out), shape=(n,))
        # the states of the last step()'s output times (system order), which sample() hands out
        self._batch_t = np.empty(BATCH)
        self._batch_y = np.empty((BATCH, n))
        self._batch_n = 0
        self._pending = None  # what stopped the last batch early: a failed CVode's flag, or a non-finite state
        #: with ``opts.trace_steps``: each step's end time, size and the state (system index) whose
        #: weighted local error was the largest (:meth:`_traced`)
        self.trace = None
        if getattr(opts, "trace_steps", False):
            self.trace = ([], [], [])
            self._ele, self._ewt = self._vector(np.zeros(n)), self._vector(np.zeros(n))
            self._ele_view = np.ctypeslib.as_array(lib.N_VGetArrayPointer(self._ele), shape=(n,))
            self._ewt_view = np.ctypeslib.as_array(lib.N_VGetArrayPointer(self._ewt), shape=(n,))
            self._scratch = np.empty(n)

    def _sparse_matrix(self, lu, keep) -> int:
        """The SUNDIALS sparse matrix (CSC) that CVODE forms M = I - gamma*J in, on the structure
        of the sparse LU's plan ``lu`` (:func:`hisnet.run.sparselu.plan`), and the band solver
        whose operations the LU takes over (:meth:`_hand_over`); the address of its values."""
        lib, n = self._lib, len(self._perm)
        itype = np.dtype(self._lib.index)
        nnz = len(lu["csc_indices"])
        self._A = lib.SUNSparseMatrix(n, n, nnz, 0, self._ctx)  # 0: CSC_MAT
        self._A_band = lib.SUNBandMatrix(n, 0, 0, self._ctx)  # the band solver is made for one
        self._LS = lib.SUNLinSol_Band(self._y, self._A_band, self._ctx)
        if not (self._A and self._A_band and self._LS):
            raise RuntimeError("SUNDIALS could not create the sparse matrix or the linear solver")
        iv = lib.SUNSparseMatrix_IndexValues(self._A)
        ip = lib.SUNSparseMatrix_IndexPointers(self._A)
        keep["sp_iv0"] = lu["csc_indices"].astype(itype)
        keep["sp_ip0"] = lu["csc_indptr"].astype(itype)
        np.ctypeslib.as_array(iv, shape=(nnz,))[:] = keep["sp_iv0"]
        np.ctypeslib.as_array(ip, shape=(n + 1,))[:] = keep["sp_ip0"]
        keep["pos"] = lu["pos"]
        heads = [len(LU_ARRAYS) + 1]
        for name in LU_ARRAYS:
            heads.append(heads[-1] + len(lu[name]))
        keep["lu_i"] = np.concatenate([np.array(heads, dtype=np.int64)] + [lu[name] for name in LU_ARRAYS])
        keep["lu_a"] = np.zeros(int(lu["n_fill"][0]))  # the filled storage the factorisation works in
        keep["lu_l"] = np.zeros(len(lu["lfrom"]))  # L's values row by row, as the solve reads them
        keep["lu_u"] = np.zeros(len(lu["upos"]))  # U's
        keep["lu_dinv"] = np.zeros(n)  # the pivots' inverses
        keep["lu_z"] = np.zeros(n)
        self._sparse_index = (ctypes.cast(iv, ctypes.c_void_p).value, ctypes.cast(ip, ctypes.c_void_p).value, nnz)
        return ctypes.cast(lib.SUNSparseMatrix_Data(self._A), ctypes.c_void_p).value

    def _hand_over(self, cbs, u) -> None:
        """The band solver made by :meth:`_sparse_matrix` turned into the sparse LU: its content
        pointer set to the user data ``u`` and its initialize, setup, solve, last-flag, space and
        free operations to the LU's callbacks (the operations table found by the band solver's own
        functions' addresses, SUNDIALS' layout whatever its version); :meth:`close` restores both
        before freeing it."""
        content = ctypes.c_void_p.from_address(self._LS)  # the solver's first field
        table = _ops_table(self._LS)
        where = _op_slots(table)
        ours = dict(
            Initialize=cbs.lu_none_cb,
            Setup=cbs.lu_setup_cb,
            Solve=cbs.lu_solve_cb,
            LastFlag=cbs.lu_none_cb,
            Space=cbs.lu_space_cb,
            Free=cbs.lu_none_cb,
        )
        self._ls_restore = (content.value, table, {where[op]: table[where[op]] for op in LU_OPS})
        for op in LU_OPS:
            table[where[op]] = ours[op].address
        content.value = _address(u)

    def _vector(self, values: np.ndarray):
        v = self._lib.N_VNew_Serial(len(values), self._ctx)
        if not v:
            raise MemoryError("N_VNew_Serial failed")
        self._vectors.append(v)
        np.ctypeslib.as_array(self._lib.N_VGetArrayPointer(v), shape=(len(values),))[:] = values
        return v

    def _flag_name(self, flag: int) -> str:
        name = self._lib.CVodeGetReturnFlagName(flag)
        return name.decode() if name else str(flag)

    def _counter(self, get) -> int:
        c = ctypes.c_long()
        get(self._mem, ctypes.byref(c))
        return int(c.value)

    # CVODE's own counters, read when asked (the solver reads them once a segment ends)
    @property
    def steps(self) -> int:
        return self._counter(self._lib.CVodeGetNumSteps)

    @property
    def nfev(self) -> int:
        return self._counter(self._lib.CVodeGetNumRhsEvals)

    @property
    def njev(self) -> int:
        return self._counter(self._lib.CVodeGetNumJacEvals)

    @property
    def nlu(self) -> int:
        return self._counter(self._lib.CVodeGetNumLinSolvSetups)

    @property
    def nfev_outside(self) -> int:
        """Right-hand sides of the Jacobian's differences, which CVODE does not count."""
        return self.njev * self.calls_per_jacobian

    def step(self):
        """CVODE through the next output times (up to :data:`BATCH`, the segment's end the last),
        their states kept for :meth:`sample`; a message when CVODE fails. A failure, a
        non-finite state or an interrupt after the batch's first time ends the batch before it, so
        that the solver writes the samples already computed, and the next call reports it."""
        if self._pending is not None:
            return self._report(*self._pending)
        lib, mem, out, tret = self._lib, self._mem, self._out, self._tret
        targets, bt, by, iperm, view = self._targets, self._batch_t, self._batch_y, self._iperm, self._out_view
        j = 0
        try:
            while j < BATCH:
                target = targets[self._next]
                if self.trace is None:
                    flag = lib.CVode(mem, target, out, ctypes.byref(tret), CV_NORMAL)
                else:
                    flag = self._traced(target)
                if flag < 0:
                    if j == 0:
                        return self._report(flag)
                    self._pending = (flag,)
                    break
                bt[j] = t = tret.value
                view.take(iperm, out=by[j])
                j += 1
                if t >= target:
                    self._next += 1
                if t >= self.t_bound:
                    break
        except KeyboardInterrupt:  # Ctrl-C between two output times: those before it are kept
            if j == 0:
                raise
            self._pending = (KeyboardInterrupt,)
        finite = np.isfinite(by[:j]).all(axis=1)
        if not finite.all():  # the first non-finite state: the solver fails on it, after the ones before
            first = int(np.argmin(finite))
            if first > 0:
                self._pending = (None, float(bt[first]), by[first].copy())
            j = max(first, 1)
        self._batch_n = j
        self._set(float(bt[j - 1]), by[j - 1].copy())
        return None

    def _traced(self, target: float) -> int:
        """What ``CVode(..., target, CV_NORMAL)`` does, one step at a time, each step recorded in
        :attr:`trace`: CVODE steps (``CV_ONE_STEP``) until its time passes ``target`` and the state at
        ``target`` is interpolated (``CVodeGetDky``), as CVODE's normal mode does; the steps are
        CVODE's own, so the run is the untraced one, bit for bit. After each step the state whose
        estimated local error, weighted as CVODE's error test weighs it (``CVodeGetEstLocalErrors``
        times ``CVodeGetErrWeights``), is the largest is the one that limited the step."""
        lib, mem, out, tret = self._lib, self._mem, self._out, self._tret
        now, h = ctypes.c_double(), ctypes.c_double()
        times, sizes, who = self.trace
        z, perm = self._scratch, self._perm
        while True:
            lib.CVodeGetCurrentTime(mem, ctypes.byref(now))
            if now.value >= target:
                break
            flag = lib.CVode(mem, target, out, ctypes.byref(tret), CV_ONE_STEP)
            if flag < 0:
                return flag
            lib.CVodeGetEstLocalErrors(mem, self._ele)
            lib.CVodeGetErrWeights(mem, self._ewt)
            lib.CVodeGetLastStep(mem, ctypes.byref(h))
            np.multiply(self._ele_view, self._ewt_view, out=z)
            np.abs(z, out=z)
            times.append(tret.value)
            sizes.append(h.value)
            who.append(int(perm[int(np.argmax(z))]))
        flag = lib.CVodeGetDky(mem, target, 0, out)
        tret.value = target
        return flag if flag < 0 else CV_SUCCESS

    def _report(self, flag, t=None, y=None):
        """The end of a batch that :meth:`step` deferred: CVODE's failure (its message), the
        non-finite state ``y`` at ``t`` (the state the solver then fails on), or an interrupt."""
        self._pending = None
        self._batch_n = 0
        if flag is KeyboardInterrupt:
            raise KeyboardInterrupt
        if flag is None:
            self._set(t, y)
            return None
        self.status = "failed"
        b = self._bad
        if b[0] and self._bad_record is not None and not self._bad_record:
            y, k = b[2:].copy(), self._keep  # the road as the callbacks last read it
            dy = self._base.rhs(float(b[1]), y, k["f_ext"], k["q_src"], (k["zr"], k["zrd"]))
            self._bad_record.update(t=float(b[1]), y=y, dy=dy)
        return f"CVODE returned {self._flag_name(flag)}"

    def sample(self, ts):
        """As :meth:`SegmentOutputs.sample`, the output times of the last batch from its states."""
        ts = np.asarray(ts, dtype=float)
        n = self._batch_n
        if n == 0:
            return super().sample(ts)
        bt = self._batch_t[:n]
        k = np.minimum(np.searchsorted(bt, ts), n - 1)
        hit = bt[k] == ts
        out = np.empty((len(ts), len(self.y)))
        out[hit] = self._batch_y[k[hit]]
        out[~hit] = super().sample(ts[~hit])
        return out

    def _interpolate(self, tk: float) -> np.ndarray:
        flag = self._lib.CVodeGetDky(self._mem, tk, 0, self._out)
        if flag < 0:  # never a sample CVODE could not give
            raise RuntimeError(f"CVODE could not interpolate t = {tk:.9g} s: {self._flag_name(flag)}")
        return self._out_view[self._iperm]

    def close(self) -> None:
        """Free CVODE's memory (also done when the stepper is collected)."""
        lib = getattr(self, "_lib", None)
        if lib is None:
            return
        if self._mem:
            lib.CVodeFree(ctypes.byref(self._mem))
        if self._LS:
            if self._ls_restore is not None:  # the band solver's own content and operations back
                content, table, slots = self._ls_restore
                for k, addr in slots.items():
                    table[k] = addr
                ctypes.c_void_p.from_address(self._LS).value = content
                self._ls_restore = None
            lib.SUNLinSolFree(self._LS)
        for m in (self._A, self._A_band):
            if m:
                lib.SUNMatDestroy(m)
        for v in self._vectors:
            lib.N_VDestroy(v)
        self._vectors = []
        self._LS = self._A = self._A_band = None
        if self._ctx:
            lib.SUNContext_Free(ctypes.byref(self._ctx))
        self._lib = None

    def __del__(self):
        self.close()
