"""The compiled right-hand side: :meth:`hisnet.assembly.system.System.rhs` as one numba kernel.

``System.rhs`` evaluates one numpy expression per component family, which keeps it readable but
spends nearly all of its ~100-120 microseconds per call in numpy's per-operation dispatch (152 states
on the half car, 346 on the full car). ``compile_system(system)`` builds the same right-hand side as
a loop kernel compiled by numba: it copies every parameter the right-hand side reads out of the
system, its families, its fluid and its mechanics into one float array and one index array (the
index array starts with the offsets of every slot of both), with the kernel's scratch in further
slots of the float array, and returns a :class:`CompiledRHS`, whose ``rhs`` is one call of an
``@njit`` function over those arrays that allocates nothing: some 3 % of the numpy call's time.

The physics is not written here. Every equation the kernel evaluates is a law
(:mod:`hisnet.physics.laws`) in the file named for it, the same function ``System.rhs`` calls with
arrays: the fluid's ``fluid_properties`` (liquid, entrained gas, cavity), the accumulator's
``gas_volume``, the spool's ``spool_acceleration``, ``static_lift``, ``open_area`` and ``valve_flow``, the pipe
segment's ``segment_acceleration``, ``friction_drop``, ``unsteady_friction_rate`` and
``resistive_flow``, the ``tyre_force`` and the ``end_stop_force``. This module holds the loops over
the elements, the sums of the mass balance and the mechanics, and the packing. The kernel module
itself is generated (:func:`kernel_source`): these loops, one loop per registered two-port family
(:class:`~hisnet.physics.components.base.TwoPortFamily`: orifices, check valves, and any family
added that way, which the kernel runs with no line written here) and a copy of every law they call,
each global written out as a number, so that its text is the whole of what is compiled; it is
written to numba's cache folder under a hash of that text (:func:`kernel_file`).

Sums over the dense matrices of ``System.rhs`` (``B S``, the spool volumes, ``S``, ``B^T``) run over
their non-zeros in row order. ``tests/unit/test_compiled.py`` holds the two equal to a relative 1e-12
on every shipped circuit and on test circuits that use each of these features; where the last bits
differ it is because numpy's vectorised ``exp``, ``log`` and ``**`` (and BLAS's products) round
differently from the C library's. Whatever the kernel does not implement is refused with
:class:`NotCompilable` (the solver then keeps the numpy right-hand side), so that a family added
later falls back instead of being integrated wrongly: a family type other than the two-port ones and
those above (pipes, damper valves and the node families), a subclass of a known family (it may
change its law), a two-port family whose law is not a module-level law, a volume term other than
the accumulators', a fluid other than :class:`hisnet.physics.fluid.Fluid`, other mechanics, or a
system whose right-hand side methods are not those of :class:`~hisnet.assembly.system.System`.

The kernel is a snapshot: parameters changed on the system after ``compile_system`` are not seen.
A :class:`CompiledRHS` keeps its scratch arrays, so one instance must not be called from two threads
at once. numba is an optional dependency: it is imported on the first ``compile_system``, never by
``import hisnet``; its functions are compiled once per machine and set of laws (some 15-35 s) and then loaded from
numba's cache (``cache=True``, in the user's cache folder or ``NUMBA_CACHE_DIR``: see
:mod:`hisnet.assembly.jitcache`; some 0.3 s). numba types a read-only state (SUNDIALS passes read-only views)
apart from a writable one: the kernel is compiled for each once, and neither is copied.

``CompiledRHS.jacobian`` is the grouped forward-difference Jacobian over ``system.jac_sparsity()``:
the columns are coloured once (greedily, no two columns of a colour share a row), and one compiled
call perturbs each colour's columns together, evaluates the kernel once per colour and fills the
CSC data, with the step ``h_j = sqrt(eps)*max(|y_j|, typical_j)`` signed like ``y_j``. The body's
acceleration rows, which read every strut, are left out of the colouring and filled from the
differences of the strut forces (:func:`strut_resolved_rows`), whose rows join it instead.
"""

from __future__ import annotations

import copy
import math
import os
import sys
import threading
from pathlib import Path

import numpy as np
import scipy.sparse as sp

from hisnet.assembly import jitcache
from hisnet.assembly.system import (
    NEWTON_GROW,
    NEWTON_MAX_ITER,
    NEWTON_PTOL,
    NEWTON_RTOL,
    NEWTON_SAFETY,
    ROUNDOFF,
    System,
    colour_columns,
    guess_floor,
    liquid_pole,
    quadratic_floor,
    recovery_start,
)
from hisnet.physics.components import EDGE_TYPES as EDGE_CLASSES
from hisnet.physics.components import NODE_TYPES as NODE_CLASSES
from hisnet.physics.components.accumulators import gas_volume
from hisnet.physics.components.base import TwoPortFamily
from hisnet.physics.components.pipes import friction_drop, resistive_flow, segment_acceleration, unsteady_friction_rate
from hisnet.physics.components.valves import open_area, spool_acceleration, static_lift, valve_flow
from hisnet.physics.fluid import P_ATM, Fluid, fluid_enthalpy, fluid_properties
from hisnet.physics.vehicle import Mechanics, end_stop_force, tyre_force

FloatArray = np.ndarray

#: the edge and node family types the kernel implements (by their YAML ``type``) besides the
#: two-port families (:func:`two_port_families`), which it implements whatever they are
EDGE_TYPES = ("pipe", "damper_valve")
NODE_TYPES = ("chamber", "junction", "flow_source", "reservoir", "accumulator")
#: sqrt of the float64 machine epsilon: the relative step of the finite-difference Jacobian
SQRT_EPS = math.sqrt(np.finfo(float).eps)
_F8 = np.dtype(np.float64)

# -- slots of the packed arrays ------------------------------------------------------------------
# Float parameters (fp): the scalars, then one contiguous array per quantity.
(
    F_SCALAR,
    F_P_FIXED,
    F_V_RIGID,
    F_C_WALL,
    F_BS_VAL,
    F_BX_VAL,
    F_ACC_P0,
    F_ACC_V0,
    F_ACC_GAMMA,
    F_ACC_INV_GAMMA,
    F_ACC_EPS,
    F_VAL_BLEED,
    F_VAL_DPT,
    F_VAL_ROOT,
    F_SP_FACE_SIGMA,
    F_SP_PRELOAD,
    F_SP_K,
    F_SP_C,
    F_SP_WIDTH,
    F_SP_XMAX,
    F_SP_CD,
    F_SP_KF_WIDTH,
    F_SP_KC,
    F_SP_CC,
    F_SP_INV_M,
    F_RES_R,
    F_SEG_INERT,
    F_SEG_R,
    F_UF_RATE,
    F_UF_M,
    F_S_VAL,
    F_ST_VAL,
    F_BT_VAL,
    F_K_S,
    F_C_S,
    F_K_T,
    F_C_T,
    F_MASS,
    F_STOP_BUMP,
    F_STOP_REBOUND,
    F_STOP_K,
    F_STOP_C,
    F_STOP_BUMP_ON,
    F_STOP_REBOUND_ON,
    F_M_STATIC,
    F_CAP,
    F_BND_SIGN,
    F_BND_CAP,
    F_VG_STATIC,
    # scratch of the right-hand side
    W_P,
    W_H,
    W_FLOW,
    W_CDA,
    W_NET,
    W_VOL,
    W_DVOL,
    W_S,
    W_SD,
    W_FSTRUT,
    W_STOP,
    W_GEN,
    W_PGUESS,
    W_HGUESS,
    W_MLAST,
    W_VGLAST,
    W_VLAST,
    W_DVLAST,
    W_RECOVERY_KEPT,  # the slots W_PGUESS to W_DVLAST, kept at the Jacobian's state (_keep_recovery)
    # the Jacobian's state, its perturbation, their rates, the steps and the typical sizes
    J_Y0,
    J_YP,
    J_F0,
    J_FPERT,
    J_HSTEP,
    J_TYPICAL,
    F_T0,  # each tyre's static load where it is unilateral, -1 where bilateral (hisnet.physics.vehicle)
    F_FLUID,  # the fluid's constants (hisnet.physics.fluid.Fluid.constants)
    F_UNILATERAL,  # 1 where a tyre is unilateral, 0 where bilateral
    F_TP_PAR,  # the two-port families' parameter rows, element by element
    F_DV_STATIC,  # the fluid's dv/dp at static pressure, per node (the recovery's known slope)
    F_DVOL_STATIC,  # each node's dV/dp at static pressure
    F_D2V_STATIC,  # the fluid's d2v/dp2 at static pressure, per node (the recovery's start)
    F_D2VOL_STATIC,  # each node's d2V/dp2 at static pressure
    F_S_DENSE,  # the corners' deflections per DOF, S, row by row (the Jacobian's strut-resolved rows)
    W_FS0,  # the strut forces at the Jacobian's state
    _N_F,
) = range(85)

# Index parameters (ip).
(
    I_SCALAR,
    I_IN_PTR,
    I_IN_FLOW,
    I_OUT_PTR,
    I_OUT_FLOW,
    I_SRC_NODE,
    I_BS_PTR,
    I_BS_COL,
    I_BX_PTR,
    I_BX_COL,
    I_ACC_NODE,
    I_VAL_COL,
    I_VAL_A,
    I_VAL_Z,
    I_SP_VALVE,
    I_SP_X,
    I_SP_V,
    I_SP_A,
    I_SP_Z,
    I_RES_COL,
    I_RES_A,
    I_RES_Z,
    I_SEG_COL,
    I_SEG_STATE,
    I_SEG_A,
    I_SEG_Z,
    I_SEG_UF,
    I_SEG_UF_ROW,
    I_S_PTR,
    I_S_COL,
    I_ST_PTR,
    I_ST_COL,
    I_BT_PTR,
    I_BT_COL,
    I_WHEEL,
    I_STOP_CORNER,
    I_ACC_OF_NODE,
    I_BND_FLOW,
    I_GRP_PTR,
    I_GRP_COL,
    I_JAC_PTR,
    I_JAC_ROW,
    I_TP_COL,  # two-port elements (every TwoPortFamily, in registry order): flow column
    I_TP_A,
    I_TP_Z,
    I_TP_S0,  # the element's first own state
    I_TP_PTR,  # each registered two-port family's range of elements
    I_TP_POFF,  # each element's offset in F_TP_PAR (and the end)
    I_JAC_DOF,  # each Jacobian entry's DOF where its row is a strut-resolved acceleration, else -1
    I_STRUT_PTR,  # the corners whose strut force each state moves (CSC of System.strut_sparsity)
    I_STRUT_ROW,
    _N_I,
) = range(52)

# Float scalars, fp[F_SCALAR] block.
(
    C_RHO_REF,
    C_P_STATIC,
    C_POLE,
    C_GUESS_FLOOR,
    C_ROLL_GRAVITY,  # m_s g h', the rolled body's gravity moment per radian (hisnet.physics.vehicle)
    C_QUAD_FLOOR,  # hisnet.assembly.system.quadratic_floor
    C_WARM,  # 1.0: the right-hand side's pressure recovery starts warm (CompiledRHS.warm_start)
    _N_C,
) = range(8)

# Index scalars, ip[I_SCALAR] block.
(
    K_N_DOF,
    K_N_P,
    K_N_NODES,
    K_N_UF_TERMS,
    K_BND_START,  # index of the first boundary state
    K_N_BND_EDGE,  # boundary states of edges (those of the flow sources follow)
    _N_K,
) = range(7)


class NotCompilable(Exception):
    """The system holds something the compiled kernel does not implement (or numba is missing);
    the message says what, in one line."""


def available() -> bool:
    """Whether numba can be imported (the compiled kernel can be built)."""
    try:
        jitcache.configure()  # numba's cache in the user's cache folder, never in the package
        import numba  # noqa: F401
    except ImportError:
        return False
    return True


# -- the kernel (plain Python functions, compiled by numba on the first compile_system) -----------
def _is(ip, k):
    """Index slot ``k``, a view of ``ip``: the offsets of the index slots head ``ip``."""
    return ip[ip[k] : ip[k + 1]]


def _fs(fp, ip, k):
    """Float slot ``k``, a view of ``fp``: its offsets follow those of the index slots in ``ip``."""
    return fp[ip[_N_I + 1 + k] : ip[_N_I + 2 + k]]


def _node_volume(i, p, vg, fp, ip):
    """Volume and dV/dp of node ``i`` at pressure ``p`` given its geometric volume ``vg``:
    System._volume_at of one node (pipe walls, then the node's accumulator)."""
    c_wall = _fs(fp, ip, F_C_WALL)
    V = vg + c_wall[i] * (p - P_ATM)
    dV = c_wall[i]
    k = _is(ip, I_ACC_OF_NODE)[i]
    if k >= 0:
        vgas, dvgas = gas_volume(
            p,
            _fs(fp, ip, F_ACC_P0)[k],
            _fs(fp, ip, F_ACC_V0)[k],
            _fs(fp, ip, F_ACC_GAMMA)[k],
            _fs(fp, ip, F_ACC_INV_GAMMA)[k],
            _fs(fp, ip, F_ACC_EPS)[k],
        )
        V += -vgas
        dV += -dvgas
    return V, dV


def _pressures(y, p_all, h_all, fp, ip, warm):
    """Node pressures from the mass states of ``y`` into ``p_all[:n_p]`` and their enthalpies into
    ``h_all[:n_p]``: hisnet.assembly.system's recover_pressure of each node.

    Where Newton's method starts. Cold (``warm`` false, or a node the kernel has not solved since
    :meth:`CompiledRHS.forget`): from the node's linearised pressure, as ``System.pressures`` does,
    so that the pressure is a function of the state alone. Warm (the right-hand side's calls while
    :meth:`CompiledRHS.warm_start` is on, in CVODE's runs): the kernel keeps each node's last root
    with the fluid's ``v`` and ``dv/dp`` there (W_PGUESS to W_DVLAST) and starts from one Newton
    step from that root, which costs no logarithm or exponential, and returns the last root itself
    for a node whose mass and volume are unchanged to the bit. The next right-hand side is seldom
    far from the last (a corrector iteration, the next step), so the step from the last root lands
    within round-off or nearly and one evaluation of the fluid's laws confirms it, where the cold
    start often needs two. The two starts reach the same root, to the stopping rules' tolerance
    (tests/unit/test_compiled.py); what is left depends on the calls before, at round-off, which is
    why a run begins with ``forget`` and the checks on a run's output (``warm`` false) neither read
    nor change what is kept. The finite-difference Jacobian restores what is kept at its state
    before each colour (:func:`_keep_recovery`), so that a node no column of the colour moves keeps
    its pressure to the bit and its rows' differences are exact zeros.

    The enthalpy comes from the fluid's properties
    at Newton's last iterate ``p``: the final pressure is ``p + s``, one more step, and
    ``h(p + s) = h + v*s + dv*s**2/2`` within ``d2v/dp2*s**3/6``, which the stopping rules keep
    below the enthalpy's round-off (a quadratic stop bounds ``kappa*s**2`` by the pressure's
    round-off, a stop on the step bounds ``s`` by ``NEWTON_RTOL*|p| + NEWTON_PTOL``;
    tests/unit/test_compiled.py finds it within what 1e-14 of the pressure changes).
    fluid_enthalpy at the final pressure would take the logarithms and exponentials again."""
    fc = _fs(fp, ip, F_SCALAR)
    fl = _fs(fp, ip, F_FLUID)
    kc = _is(ip, I_SCALAR)
    n = kc[K_N_DOF]
    n_p = kc[K_N_P]
    pp = 2 * n
    p_s = fc[C_P_STATIC]
    m_static = _fs(fp, ip, F_M_STATIC)
    cap = _fs(fp, ip, F_CAP)
    guess = _fs(fp, ip, W_PGUESS)
    h_guess = _fs(fp, ip, W_HGUESS)
    m_last = _fs(fp, ip, W_MLAST)
    vg_static = _fs(fp, ip, F_VG_STATIC)
    rho_ref = fc[C_RHO_REF]
    vg_last = _fs(fp, ip, W_VGLAST)
    v_last = _fs(fp, ip, W_VLAST)
    dv_last = _fs(fp, ip, W_DVLAST)
    v_rigid = _fs(fp, ip, F_V_RIGID)
    bs_ptr = _is(ip, I_BS_PTR)
    bs_col = _is(ip, I_BS_COL)
    bs_val = _fs(fp, ip, F_BS_VAL)
    bx_ptr = _is(ip, I_BX_PTR)
    bx_col = _is(ip, I_BX_COL)
    bx_val = _fs(fp, ip, F_BX_VAL)
    dv_static = _fs(fp, ip, F_DV_STATIC)
    dvol_static = _fs(fp, ip, F_DVOL_STATIC)
    d2v_static = _fs(fp, ip, F_D2V_STATIC)
    d2vol_static = _fs(fp, ip, F_D2VOL_STATIC)
    eps8 = 8.0 * 2.220446049250313e-16
    pole = fc[C_POLE]
    smooth_above = fc[C_QUAD_FLOOR]
    for i in range(n_p):
        m = m_static[i] + cap[i] * (y[pp + i] - p_s)
        r = 0.0
        for k in range(bs_ptr[i], bs_ptr[i + 1]):
            r += bs_val[k] * y[bs_col[k]]
        vg = v_rigid[i] + r
        if bx_ptr[i + 1] > bx_ptr[i]:
            r = 0.0
            for k in range(bx_ptr[i], bx_ptr[i + 1]):
                r += bx_val[k] * y[bx_col[k]]
            vg += r
        if warm and m == m_last[i] and vg == vg_last[i]:  # as System.pressures: unchanged, bit for bit
            p_all[i] = guess[i]
            h_all[i] = h_guess[i]
            continue
        lo = -math.inf
        hi = math.inf
        ok = False
        if warm and v_last[i] == v_last[i]:  # one Newton step from the last root, of known v and v'
            p0 = guess[i]
            V0, dV0 = _node_volume(i, p0, vg, fp, ip)
            dg_prev = m * dv_last[i] - dV0
            p = p0 - (m * v_last[i] - V0) / dg_prev
            p = min(p, p0 + 3.0 * (abs(p0) + NEWTON_GROW))
            p = max(p, max(p0 - (abs(p0) + NEWTON_GROW), 0.5 * (p0 + pole)), fc[C_GUESS_FLOOR])
            p_prev = p0
        else:
            d = y[pp + i] - (vg - vg_static[i]) * rho_ref / cap[i] - p_s  # System.linear_pressures, from static
            slope_s = m_static[i] * dv_static[i] - dvol_static[i]
            d = recovery_start(d, m - m_static[i], m, slope_s, dv_static[i], d2v_static[i], d2vol_static[i])
            p = max(p_s + d, fc[C_GUESS_FLOOR])  # System.start_pressures
            # the secant's other end for the first step: static pressure, of known slope (System.pressures)
            p_prev = p_s if abs(p - p_s) <= 0.5 * abs(p_s) else math.nan
            dg_prev = m * dv_static[i] - dvol_static[i]
        dv = math.nan
        v = math.nan
        s = 0.0
        h = math.nan
        for _ in range(NEWTON_MAX_ITER):
            v, dv, h = fluid_properties(p, fl)
            V, dV = _node_volume(i, p, vg, fp, ip)
            g = m * v - V
            if abs(g) <= eps8 * abs(V):  # g at round-off: p is as good as it gets
                ok = True
                s = 0.0
                break
            dg = m * dv - dV
            if g > 0.0:
                lo = p
            elif g < 0.0:
                hi = p
            newton = p - g / dg
            pn = min(newton, p + 3.0 * (abs(p) + NEWTON_GROW))
            pn = max(pn, max(p - (abs(p) + NEWTON_GROW), 0.5 * (p + pole)))
            if not (pn > lo and pn < hi) and lo > -math.inf and hi < math.inf:
                pn = 0.5 * (lo + hi)
            step = abs(pn - p)
            tol = NEWTON_RTOL * abs(p) + NEWTON_PTOL
            # Newton's predicted error kappa*step**2, kappa from the secant of g' (recover_pressure)
            quadratic = pn == newton and p > smooth_above and p_prev > smooth_above and p != p_prev
            if quadratic:
                kappa = abs(dg - dg_prev) / (2.0 * abs(p - p_prev) * abs(dg))
                quadratic = NEWTON_SAFETY * kappa * step * step <= ROUNDOFF * abs(pn)
            p_prev = p
            dg_prev = dg
            s = pn - p
            p = pn
            if step <= tol or quadratic:
                h += s * (v + 0.5 * dv * s)
                ok = True
                break
        if not ok or not m > 0.0:
            p = math.nan
            h = math.nan
        elif warm:
            guess[i] = p
            h_guess[i] = h
            m_last[i] = m
            vg_last[i] = vg
            v_last[i] = v + dv * s
            dv_last[i] = dv
        p_all[i] = p
        h_all[i] = h


def _two_port_edges(y, p_all, h_all, flows, out, fp, ip):  # pragma: no cover - a name only
    """Stands for the loop over the two-port families' elements, which :func:`kernel_source`
    generates for the families registered (one call of each family's law per element)."""
    raise NotImplementedError("generated by kernel_source")


def _rhs_kernel(y, f_ext, q_src, zr, zrd, out, fp, ip):
    """dy/dt into ``out``: System.rhs over the packed arrays (see the module docstring)."""
    fc = _fs(fp, ip, F_SCALAR)
    fl = _fs(fp, ip, F_FLUID)
    kc = _is(ip, I_SCALAR)
    n = kc[K_N_DOF]
    n_p = kc[K_N_P]
    n_nodes = kc[K_N_NODES]
    pp = 2 * n
    rho_ref = fc[C_RHO_REF]
    p_all = _fs(fp, ip, W_P)
    h_all = _fs(fp, ip, W_H)
    flows = _fs(fp, ip, W_FLOW)

    # node pressures (recovered from the mass states, then the fixed ones) and the fluid's properties
    p_fixed = _fs(fp, ip, F_P_FIXED)
    _pressures(y, p_all, h_all, fp, ip, fc[C_WARM] != 0.0)
    for i in range(n_nodes - n_p):
        p_all[n_p + i] = p_fixed[i]
        h_all[n_p + i] = fluid_enthalpy(p_fixed[i], fl)

    # -- edge flows (and the own states' rates of the two-port families) ------------------------
    _two_port_edges(y, p_all, h_all, flows, out, fp, ip)

    col = _is(ip, I_RES_COL)
    a = _is(ip, I_RES_A)
    z = _is(ip, I_RES_Z)
    res = _fs(fp, ip, F_RES_R)
    for k in range(len(col)):
        flows[col[k]] = resistive_flow(h_all[a[k]] - h_all[z[k]], rho_ref, res[k])

    seg_col = _is(ip, I_SEG_COL)
    seg_state = _is(ip, I_SEG_STATE)
    for k in range(len(seg_col)):
        flows[seg_col[k]] = y[seg_state[k]]

    # damper valves: the bleed plus each spool's open area
    val_col = _is(ip, I_VAL_COL)
    a = _is(ip, I_VAL_A)
    z = _is(ip, I_VAL_Z)
    bleed = _fs(fp, ip, F_VAL_BLEED)
    dpt = _fs(fp, ip, F_VAL_DPT)
    root = _fs(fp, ip, F_VAL_ROOT)
    cda = _fs(fp, ip, W_CDA)
    sp_valve = _is(ip, I_SP_VALVE)
    sp_x = _is(ip, I_SP_X)
    sp_v = _is(ip, I_SP_V)
    sp_a = _is(ip, I_SP_A)
    sp_z = _is(ip, I_SP_Z)
    width = _fs(fp, ip, F_SP_WIDTH)
    cd = _fs(fp, ip, F_SP_CD)
    for j in range(len(val_col)):
        cda[j] = 0.0
    face_sigma = _fs(fp, ip, F_SP_FACE_SIGMA)
    preload = _fs(fp, ip, F_SP_PRELOAD)
    k_sp = _fs(fp, ip, F_SP_K)
    x_max = _fs(fp, ip, F_SP_XMAX)
    kf_width = _fs(fp, ip, F_SP_KF_WIDTH)
    k_c = _fs(fp, ip, F_SP_KC)
    for i in range(len(sp_valve)):
        if sp_x[i] >= 0:
            x = y[sp_x[i]]
        else:  # a quasi-static spool: no state, its lift is its drop's
            x = static_lift(
                p_all[sp_a[i]] - p_all[sp_z[i]], face_sigma[i], preload[i], k_sp[i], kf_width[i], k_c[i], x_max[i]
            )
        cda[sp_valve[i]] += cd[i] * open_area(x, width[i])
    for j in range(len(val_col)):
        flows[val_col[j]] = valve_flow(p_all[a[j]] - p_all[z[j]], root[j], dpt[j], bleed[j] + cda[j])

    # -- the edges' own states ------------------------------------------------------------------------
    c_sp = _fs(fp, ip, F_SP_C)
    c_c = _fs(fp, ip, F_SP_CC)
    inv_m = _fs(fp, ip, F_SP_INV_M)
    for i in range(len(sp_valve)):
        if sp_x[i] < 0:
            continue
        x = y[sp_x[i]]
        xv = y[sp_v[i]]
        dp = p_all[sp_a[i]] - p_all[sp_z[i]]
        out[sp_x[i]] = xv
        out[sp_v[i]] = spool_acceleration(
            dp, x, xv, face_sigma[i], preload[i], k_sp[i], c_sp[i], kf_width[i], k_c[i], c_c[i], x_max[i], inv_m[i]
        )

    a = _is(ip, I_SEG_A)
    z = _is(ip, I_SEG_Z)
    seg_uf = _is(ip, I_SEG_UF)
    seg_uf_row = _is(ip, I_SEG_UF_ROW)
    inert = _fs(fp, ip, F_SEG_INERT)
    res = _fs(fp, ip, F_SEG_R)
    uf_rate = _fs(fp, ip, F_UF_RATE)
    uf_m = _fs(fp, ip, F_UF_M)
    nt = kc[K_N_UF_TERMS]
    for k in range(len(seg_state)):
        q = y[seg_state[k]]
        u0 = seg_uf[k]  # first unsteady-friction state of the segment, -1 for steady friction
        total = 0.0
        if u0 >= 0:
            for t in range(nt):
                total += y[u0 + t]
        qdot = segment_acceleration(h_all[a[k]] - h_all[z[k]], friction_drop(q, total, res[k]), rho_ref, inert[k])
        out[seg_state[k]] = qdot
        if u0 >= 0:
            r0 = nt * seg_uf_row[k]
            for t in range(nt):
                out[u0 + t] = unsteady_friction_rate(y[u0 + t], qdot, uf_rate[r0 + t], uf_m[t])

    # -- pressure rates ---------------------------------------------------------------------------------
    net = _fs(fp, ip, W_NET)
    in_ptr = _is(ip, I_IN_PTR)
    in_flow = _is(ip, I_IN_FLOW)
    out_ptr = _is(ip, I_OUT_PTR)
    out_flow = _is(ip, I_OUT_FLOW)
    for i in range(n_p):
        gain_in = 0.0
        for m in range(in_ptr[i], in_ptr[i + 1]):
            gain_in += flows[in_flow[m]]
        loss = 0.0
        for m in range(out_ptr[i], out_ptr[i + 1]):
            loss += flows[out_flow[m]]
        net[i] = gain_in - loss
    src = _is(ip, I_SRC_NODE)
    for k in range(len(src)):
        net[src[k]] += q_src[k]

    cap = _fs(fp, ip, F_CAP)
    for i in range(n_p):
        out[pp + i] = rho_ref * net[i] / cap[i]
    b0 = kc[K_BND_START]
    nb = kc[K_N_BND_EDGE]
    bnd_flow = _is(ip, I_BND_FLOW)
    bnd_sign = _fs(fp, ip, F_BND_SIGN)
    bnd_cap = _fs(fp, ip, F_BND_CAP)
    for j in range(nb):
        out[b0 + j] = rho_ref * (bnd_sign[j] * flows[bnd_flow[j]]) / bnd_cap[j]
    for k in range(len(src)):
        out[b0 + nb + k] = rho_ref * -q_src[k] / bnd_cap[nb + k]

    # -- mechanics --------------------------------------------------------------------------------------
    s = _fs(fp, ip, W_S)
    sd = _fs(fp, ip, W_SD)
    f_strut = _fs(fp, ip, W_FSTRUT)
    s_ptr = _is(ip, I_S_PTR)
    s_col = _is(ip, I_S_COL)
    s_val = _fs(fp, ip, F_S_VAL)
    bt_ptr = _is(ip, I_BT_PTR)
    bt_col = _is(ip, I_BT_COL)
    bt_val = _fs(fp, ip, F_BT_VAL)
    k_s = _fs(fp, ip, F_K_S)
    c_s = _fs(fp, ip, F_C_S)
    p_static = fc[C_P_STATIC]
    n_c = len(k_s)
    for c in range(n_c):
        r = 0.0
        rd = 0.0
        for m in range(s_ptr[c], s_ptr[c + 1]):
            r += s_val[m] * y[s_col[m]]
            rd += s_val[m] * y[n + s_col[m]]
        s[c] = r
        sd[c] = rd
        hyd = 0.0
        for m in range(bt_ptr[c], bt_ptr[c + 1]):
            hyd += bt_val[m] * (p_all[bt_col[m]] - p_static)
        f_strut[c] = k_s[c] * r + c_s[c] * rd - hyd
    stop_corner = _is(ip, I_STOP_CORNER)
    bump_on = _fs(fp, ip, F_STOP_BUMP_ON)
    rebound_on = _fs(fp, ip, F_STOP_REBOUND_ON)
    contact = False
    for k in range(len(stop_corner)):
        sc = s[stop_corner[k]]
        if sc > bump_on[k] or sc < rebound_on[k]:
            contact = True
    if contact:  # as System.rhs: the end stops only while one of them may act
        stop = _fs(fp, ip, W_STOP)
        s_bump = _fs(fp, ip, F_STOP_BUMP)
        s_rebound = _fs(fp, ip, F_STOP_REBOUND)
        k_stop = _fs(fp, ip, F_STOP_K)
        c_stop = _fs(fp, ip, F_STOP_C)
        for c in range(n_c):
            stop[c] = 0.0
        for k in range(len(stop_corner)):
            c = stop_corner[k]
            stop[c] += end_stop_force(s[c], sd[c], s_bump[k], s_rebound[k], k_stop[k], c_stop[k])
        for c in range(n_c):
            f_strut[c] += stop[c]
    gen = _fs(fp, ip, W_GEN)
    st_ptr = _is(ip, I_ST_PTR)
    st_col = _is(ip, I_ST_COL)
    st_val = _fs(fp, ip, F_ST_VAL)
    for j in range(n):
        r = 0.0
        for m in range(st_ptr[j], st_ptr[j + 1]):
            r += st_val[m] * f_strut[st_col[m]]
        gen[j] = -r + f_ext[j]
    gen[1] += fc[C_ROLL_GRAVITY] * y[1]  # the rolled body's weight about its roll axis, as System.rhs
    wheel = _is(ip, I_WHEEL)
    k_t = _fs(fp, ip, F_K_T)
    c_t = _fs(fp, ip, F_C_T)
    t0 = _fs(fp, ip, F_T0)
    unilateral = _fs(fp, ip, F_UNILATERAL)
    for c in range(n_c):
        w = wheel[c]
        gen[w] += tyre_force(zr[c] - y[w], zrd[c] - y[n + w], k_t[c], c_t[c], t0[c], unilateral[c])
    mass = _fs(fp, ip, F_MASS)
    for j in range(n):
        out[j] = y[n + j]
        out[n + j] = gen[j] / mass[j]


def _keep_recovery(fp, ip, back):
    """Copy the pressure recovery's memory of the last call (the slots W_PGUESS to W_DVLAST, one
    after another in ``fp``) into W_RECOVERY_KEPT, or, with ``back``, from it."""
    lo = ip[_N_I + 1 + W_PGUESS]
    hi = ip[_N_I + 1 + W_RECOVERY_KEPT]
    kept = _fs(fp, ip, W_RECOVERY_KEPT)
    if back:
        fp[lo:hi] = kept
    else:
        kept[:] = fp[lo:hi]


def _jacobian_kernel(f_ext, q_src, zr, zrd, need_f0, data, fp, ip):
    """The CSC data of the grouped forward-difference Jacobian into ``data`` (see
    CompiledRHS.jacobian_data), at the state held in fp's J_Y0 slot and, unless ``need_f0``, with
    its rates in J_F0."""
    y0 = _fs(fp, ip, J_Y0)
    yp = _fs(fp, ip, J_YP)
    f0 = _fs(fp, ip, J_F0)
    fpert = _fs(fp, ip, J_FPERT)
    hstep = _fs(fp, ip, J_HSTEP)
    typical = _fs(fp, ip, J_TYPICAL)
    grp_ptr = _is(ip, I_GRP_PTR)
    grp_col = _is(ip, I_GRP_COL)
    col_ptr = _is(ip, I_JAC_PTR)
    rows = _is(ip, I_JAC_ROW)
    jac_dof = _is(ip, I_JAC_DOF)
    strut_ptr = _is(ip, I_STRUT_PTR)
    strut_row = _is(ip, I_STRUT_ROW)
    f_strut = _fs(fp, ip, W_FSTRUT)
    fs0 = _fs(fp, ip, W_FS0)
    s_dense = _fs(fp, ip, F_S_DENSE)
    mass = _fs(fp, ip, F_MASS)
    n_dof = _is(ip, I_SCALAR)[K_N_DOF]
    roll_gravity = _fs(fp, ip, F_SCALAR)[C_ROLL_GRAVITY]
    resolve = len(strut_row) > 0
    if need_f0:
        _rhs_kernel(y0, f_ext, q_src, zr, zrd, f0, fp, ip)
    elif resolve:
        _rhs_kernel(y0, f_ext, q_src, zr, zrd, fpert, fp, ip)  # for the strut forces at y0
    if resolve:
        for c in range(len(fs0)):
            fs0[c] = f_strut[c]
    for j in range(len(y0)):
        yp[j] = y0[j]
    _keep_recovery(fp, ip, False)
    for g in range(len(grp_ptr) - 1):
        for m in range(grp_ptr[g], grp_ptr[g + 1]):
            j = grp_col[m]
            yj = y0[j]
            h = SQRT_EPS * max(abs(yj), typical[j])
            if yj < 0.0:
                h = -h
            yp[j] = yj + h
            hstep[j] = yp[j] - yj  # the step the state really took
        _keep_recovery(fp, ip, True)  # each colour from the recovery at y0: its untouched nodes keep their pressure
        _rhs_kernel(yp, f_ext, q_src, zr, zrd, fpert, fp, ip)
        for m in range(grp_ptr[g], grp_ptr[g + 1]):
            j = grp_col[m]
            yp[j] = y0[j]
            for e in range(col_ptr[j], col_ptr[j + 1]):
                d = jac_dof[e]
                if d < 0:
                    r = rows[e]
                    data[e] = (fpert[r] - f0[r]) / hstep[j]
                    continue
                # a body acceleration, -S^T f_strut / mass (+ the roll's gravity): from the strut
                # forces that column j moves, which no other column of the group moves
                acc = 0.0
                for k in range(strut_ptr[j], strut_ptr[j + 1]):
                    c = strut_row[k]
                    acc += s_dense[c * n_dof + d] * (f_strut[c] - fs0[c])
                val = -acc / hstep[j]
                if d == 1 and j == 1:
                    val += roll_gravity
                data[e] = val / mass[d]
    _keep_recovery(fp, ip, True)  # the recovery as at y0, where the integrator goes on from


def _rhs_ordered(ycv, perm, ysys, fsys, f_ext, q_src, zr, zrd, out, fp, ip):
    """The kernel on states in another order (an integrator's): ``ysys[perm[k]] = ycv[k]`` in,
    ``out[k] = rates[perm[k]]`` out. Returns whether every rate is finite."""
    for k in range(len(perm)):
        ysys[perm[k]] = ycv[k]
    _rhs_kernel(ysys, f_ext, q_src, zr, zrd, fsys, fp, ip)
    finite = True
    for k in range(len(perm)):
        v = fsys[perm[k]]
        out[k] = v
        if not math.isfinite(v):
            finite = False
    return finite


def _jacobian_ordered(ycv, fcv, perm, f_ext, q_src, zr, zrd, data, rows, cols, out, fp, ip):
    """The grouped Jacobian (:func:`_jacobian_kernel`) at ``ycv``, rates ``fcv`` (both in the
    integrator's order), scattered into the 2-D matrix ``out`` at ``out[rows[e], cols[e]]``: the
    pattern's entries in that order."""
    y0 = _fs(fp, ip, J_Y0)
    f0 = _fs(fp, ip, J_F0)
    for k in range(len(perm)):
        y0[perm[k]] = ycv[k]
        f0[perm[k]] = fcv[k]
    _jacobian_kernel(f_ext, q_src, zr, zrd, False, data, fp, ip)
    for e in range(len(data)):
        out[rows[e], cols[e]] = data[e]


#: the kernel's functions, callees first (``_two_port_edges`` is generated between them, see
#: :func:`kernel_source`); the slot accessors are inlined into their callers (numba would otherwise
#: compile them once for every slot number, a literal)
_KERNELS = (
    "_is",
    "_fs",
    "_node_volume",
    "_pressures",
    "_rhs_kernel",
    "_keep_recovery",
    "_jacobian_kernel",
    "_rhs_ordered",
    "_jacobian_ordered",
)
_INLINED = ("_is", "_fs")
#: the kernels numba caches that a run calls first (their cache index tells whether a run compiles)
CACHED_KERNELS = ("_rhs_ordered", "_jacobian_ordered")
_compiled: dict = {}
_kernel_files: dict = {}  # (two-port families, number of laws, cache folder) -> the kernel's file
_JIT_LOCK = threading.Lock()


def two_port_families() -> list[type]:
    """The registered :class:`~hisnet.physics.components.base.TwoPortFamily` classes, in registry order:
    the kernel has a loop for each."""
    return [cls for cls in EDGE_CLASSES.values() if issubclass(cls, TwoPortFamily)]


def _two_port_source(families) -> str:
    """The source of ``_two_port_edges``: one loop per two-port family, each calling its law."""
    lines = [
        "def _two_port_edges(y, p_all, h_all, flows, out, fp, ip):",
        '    """The flows of the two-port families\' elements into ``flows`` and their own states\'',
        '    rates into ``out``: each family\'s law, element by element (generated)."""',
        "    col = _is(ip, I_TP_COL)",
        "    a = _is(ip, I_TP_A)",
        "    z = _is(ip, I_TP_Z)",
        "    s0 = _is(ip, I_TP_S0)",
        "    ptr = _is(ip, I_TP_PTR)",
        "    poff = _is(ip, I_TP_POFF)",
        "    par = _fs(fp, ip, F_TP_PAR)",
    ]
    for j, cls in enumerate(families):
        ns = len(cls.element_states)
        lines += [
            f"    # {cls.type_name}: {cls.__module__}.{cls.__qualname__}",
            f"    for k in range(ptr[{j}], ptr[{j + 1}]):",
            "        i, e, m = a[k], z[k], s0[k]",
            f"        s = y[m : m + {ns}]",
            f"        ds = out[m : m + {ns}]",
            f"        q = _law_{j}(p_all[i], p_all[e], h_all[i], h_all[e], s, ds, par[poff[k] : poff[k + 1]])",
            "        flows[col[k]] = q",
        ]
    return "\n".join(lines) + "\n"


def _is_number(value) -> bool:
    return isinstance(value, (bool, int, float, np.integer, np.floating)) and not isinstance(value, type)


def _literal(value) -> str:
    return repr(float(value)) if isinstance(value, (float, np.floating)) else str(int(value))


class _Copier:
    """Copies functions into the kernel's text: each law under a name made from its module's
    (``hisnet_fluid__fluid_properties``), the globals it reads renamed alike and written out as
    numbers, other copied laws, or ``math`` and ``np``. A law with a kernel form
    (``__hisnet_kernel_form__``, :func:`hisnet.physics.laws.anywhere`) is copied in that form."""

    def __init__(self):
        self.functions: dict[str, str] = {}  # name in the kernel -> its source, callees first
        self.numbers: dict[str, str] = {}
        self.modules: set[str] = set()

    def law_name(self, fn) -> str:
        return f"{fn.__module__.replace('.', '_')}__{fn.__name__}"

    def copy(self, fn, name: str | None = None, mangle: bool = True) -> str:
        """Copy ``fn`` (and what it calls) and return its name in the kernel. ``mangle``: rename its
        globals by its module (a law); else keep their names (this module's kernel functions)."""
        import ast
        import inspect
        import textwrap

        name = name or self.law_name(fn)
        if name in self.functions:
            return name
        self.functions[name] = ""  # reserved: a law calling itself, or called twice, is copied once
        source_fn = getattr(fn, "__hisnet_kernel_form__", fn)
        tree = ast.parse(textwrap.dedent(inspect.getsource(source_fn)))
        node = tree.body[0]
        node.decorator_list = []
        node.name = name
        code = source_fn.__code__
        local = set(code.co_varnames) | set(code.co_cellvars)
        renamed: dict[str, str] = {}
        for used in code.co_names:
            if used in local or used not in source_fn.__globals__:
                continue
            value = source_fn.__globals__[used]
            target = f"{source_fn.__module__.replace('.', '_')}__{used}" if mangle else used
            if _is_number(value):
                self.numbers[target] = _literal(value)
            elif getattr(value, "__hisnet_law__", False):
                target = self.copy(value)
            elif value is np or value is math:
                target = "np" if value is np else "math"
                self.modules.add(target)
            elif callable(value) and value.__module__ == __name__ and not mangle:
                continue  # a kernel function of this module: copied under its own name
            else:
                raise NotCompilable(
                    f"{fn.__module__}.{fn.__name__} reads the global {used!r}, which is neither a number, "
                    "a law, math nor np"
                )
            renamed[used] = target
        for sub in ast.walk(node):
            if isinstance(sub, ast.Name) and sub.id in renamed:
                sub.id = renamed[sub.id]
        text = ast.unparse(node)
        del self.functions[name]
        self.functions[name] = text  # after its callees, which were copied while walking it
        return name


def kernel_source() -> str:
    """The text of the kernel module numba compiles: this module's kernel functions, the loop of
    every registered two-port family and every law they call, copied from the file named for it
    (:mod:`hisnet.physics.laws`), each global written out as a number. The text is the whole of what is
    compiled: it keys numba's cache (:func:`kernel_file`)."""
    g = globals()
    families = two_port_families()
    copier = _Copier()
    for j, cls in enumerate(families):
        copier.copy(cls.law, name=f"_law_{j}")
    for name in _KERNELS[: _KERNELS.index("_rhs_kernel")]:
        copier.copy(g[name], name=name, mangle=False)
    scope = dict(g)
    exec(compile(_two_port_source(families), "<two-port loops>", "exec"), scope)
    # the generated loops read this module's slot numbers and the families' laws (_law_j)
    for used in scope["_two_port_edges"].__code__.co_names:
        if used in g and _is_number(g[used]):
            copier.numbers[used] = _literal(g[used])
    copier.functions["_two_port_edges"] = _two_port_source(families)
    for name in _KERNELS[_KERNELS.index("_rhs_kernel") :]:
        copier.copy(g[name], name=name, mangle=False)
    head = ['"""hisnet\'s compiled kernel, generated by hisnet.assembly.compiled.kernel_source: do not edit."""', ""]
    head += [f"import {m}" if m == "math" else "import numpy as np" for m in sorted(copier.modules)]
    head += [""] + [f"{k} = {v}" for k, v in sorted(copier.numbers.items())]
    return "\n".join(head) + "\n\n\n" + "\n\n\n".join(copier.functions.values()) + "\n"


def kernel_file() -> Path:
    """The kernel module's file in numba's cache folder (:mod:`hisnet.assembly.jitcache`), written when
    missing. Its name holds a hash of its text and of every law's module, so that a changed law,
    kernel or family set is a new file, compiled afresh, and never a stale cache."""
    import hashlib

    from hisnet.physics import laws

    known = (tuple(two_port_families()), len(laws.LAWS), jitcache.configure())
    path = _kernel_files.get(known)
    if path is not None and path.is_file():
        return path
    text = kernel_source()
    key = hashlib.sha256(text.encode()).hexdigest()[:20]
    folder = Path(jitcache.configure()) / "kernels"
    path = folder / f"hisnet_kernel_{key}.py"
    if not path.is_file() or path.read_text(encoding="utf-8") != text:
        folder.mkdir(parents=True, exist_ok=True)
        tmp = folder / f".{path.name}.{os.getpid()}.tmp"
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, path)  # atomic: another process may be reading it
    _kernel_files[known] = path
    return path


def _jit():
    """The numba dispatchers of the kernel's functions (by name), made on first use: the kernel
    module (:func:`kernel_file`) imported, each function of it replaced by its dispatcher, so that
    they call each other compiled."""
    with _JIT_LOCK:
        path = kernel_file()
        if path.stem not in _compiled:
            import importlib.util
            import inspect

            import numba

            spec = importlib.util.spec_from_file_location(path.stem, path)
            module = importlib.util.module_from_spec(spec)
            sys.modules[path.stem] = module
            spec.loader.exec_module(module)
            fns = {}
            for name, fn in list(vars(module).items()):
                if inspect.isfunction(fn) and fn.__module__ == module.__name__:
                    inline = "always" if name in _INLINED or _one_liner(fn) else "never"
                    jit = numba.njit(cache=True, fastmath=False, error_model="numpy", inline=inline)
                    fns[name] = jit(fn)
            vars(module).update(fns)
            _compiled[path.stem] = fns
        return _compiled[path.stem]


def _one_liner(fn) -> bool:
    """Whether ``fn``'s body is one ``return`` (after its docstring): numba inlines those into
    their callers, which compiles faster than a function of its own."""
    import ast
    import inspect

    body = ast.parse(inspect.getsource(fn)).body[0].body
    if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
        body = body[1:]
    return len(body) == 1 and isinstance(body[0], ast.Return)


def kernel_is_cached() -> bool:
    """Whether numba's cache holds the kernel compiled: if not, the next run compiles it (some
    10-15 s, once per machine, hisnet version and set of laws)."""
    return jitcache.is_cached(kernel_file(), CACHED_KERNELS)


# -- packing ----------------------------------------------------------------------------------------
class _Pack:
    """Named arrays concatenated into one array with an offset table (slot k is data[off[k]:off[k+1]])."""

    def __init__(self, n_slots: int, dtype):
        self.parts: list = [None] * n_slots
        self.dtype = dtype

    def __setitem__(self, slot: int, values) -> None:
        self.parts[slot] = np.ascontiguousarray(np.asarray(values, dtype=self.dtype).ravel())

    def finish(self) -> tuple[np.ndarray, np.ndarray]:
        """The concatenated data and the offsets (slots never set are empty)."""
        for k, v in enumerate(self.parts):
            if v is None:
                self[k] = []
        sizes = [len(v) for v in self.parts]
        off = np.zeros(len(sizes) + 1, dtype=np.int64)
        off[1:] = np.cumsum(sizes)
        data = np.concatenate(self.parts) if sizes else np.zeros(0, dtype=self.dtype)
        return np.ascontiguousarray(data, dtype=self.dtype), off


def _csr(dense: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Row pointers, column indices and values of the non-zeros of ``dense``, row by row."""
    rows, cols = np.nonzero(dense)
    ptr = np.zeros(dense.shape[0] + 1, dtype=np.int64)
    np.add.at(ptr, rows + 1, 1)
    return np.cumsum(ptr), cols, dense[rows, cols]


def _lists(nodes: np.ndarray, items: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """For each of ``n`` nodes, the ``items`` attached to it in their order: (pointers, items)."""
    order = np.argsort(nodes, kind="stable")
    ptr = np.zeros(n + 1, dtype=np.int64)
    np.add.at(ptr, np.asarray(nodes, dtype=int) + 1, 1)
    return np.cumsum(ptr), np.asarray(items)[order]


def _refuse(system) -> str | None:
    """Why the kernel cannot run ``system`` (None: it can): a family whose type the kernel does not
    implement, or whose class is not the one registered for its type (a subclass may change its
    law), a volume term other than the accumulators', another fluid model, mechanics or assembler."""
    for kind, families, known, classes in (
        ("edge", system.edge_families, EDGE_TYPES, EDGE_CLASSES),
        ("node", system.node_families, NODE_TYPES, NODE_CLASSES),
    ):
        for f in families:
            name = getattr(f, "type_name", type(f).__name__)
            if isinstance(f, TwoPortFamily) and name in classes:
                if type(f) is not classes[name]:
                    return f"{kind} family {name!r} is a {type(f).__name__}, not the registered class"
                law_fn = type(f).law
                if not getattr(law_fn, "__hisnet_law__", False) or law_fn.__qualname__ != law_fn.__name__:
                    return f"the law of edge family {name!r} is not a module-level hisnet.physics.laws.law"
                continue
            if name not in known:
                return f"{kind} family {name!r} is not implemented by the compiled kernel"
            if type(f) is not classes.get(name):
                return f"{kind} family {name!r} is a {type(f).__name__}, not the registered class"
    for f, _ in system.volume_terms:
        name = getattr(f, "type_name", type(f).__name__)
        if name != "accumulator" or type(f) is not NODE_CLASSES["accumulator"]:
            return f"volume term of family {name!r} is not implemented by the compiled kernel"
    if type(system.fluid) is not Fluid:
        return f"fluid model {type(system.fluid).__name__!r} is not hisnet.physics.fluid.Fluid"
    if type(system.mech) is not Mechanics:
        return f"mechanics {type(system.mech).__name__!r} are not hisnet.physics.vehicle.Mechanics"
    for method in ("rhs", "_eval", "pressures", "_volume_at", "_geometric_volume", "end_stop_force"):
        if getattr(type(system), method, None) is not getattr(System, method):
            return f"the system's {method} is not System.{method}"
    return None


def _pack(system) -> tuple[_Pack, _Pack]:
    """Every parameter the right-hand side reads and its scratch, as packed float and index arrays
    (the Jacobian's index slots are left to CompiledRHS)."""
    F = _Pack(_N_F, np.float64)
    I = _Pack(_N_I, np.int64)
    mech = system.mech
    n_p = system.n_p
    n_nodes = len(system.node_names)
    n_flow = len(system.flow_names)
    fc = np.zeros(_N_C)
    kc = np.zeros(_N_K, dtype=np.int64)
    fc[C_RHO_REF] = system.rho_ref
    fc[C_P_STATIC] = system.p_static
    fc[C_ROLL_GRAVITY] = mech.roll_gravity
    fc[C_POLE] = liquid_pole(system.fluid)
    fc[C_GUESS_FLOOR] = guess_floor(system.fluid)
    fc[C_QUAD_FLOOR] = quadratic_floor(system.fluid)
    F[F_FLUID] = system.fluid.constants
    F[F_T0] = mech.tyre_static
    F[F_UNILATERAL] = np.asarray(mech.unilateral, dtype=float)
    kc[K_N_DOF] = mech.n
    kc[K_N_P] = n_p
    kc[K_N_NODES] = n_nodes

    # nodes: volumes, incidence (flows in and out, in flow order as np.bincount sums them), sources
    F[F_P_FIXED] = system.p_fixed
    F[F_V_RIGID] = system.v_rigid
    F[F_C_WALL] = system.c_wall
    to_state = system.flow_to < n_p
    from_state = system.flow_from < n_p
    ptr, items = _lists(system.flow_to[to_state], np.nonzero(to_state)[0], n_p)
    I[I_IN_PTR], I[I_IN_FLOW] = ptr, items
    ptr, items = _lists(system.flow_from[from_state], np.nonzero(from_state)[0], n_p)
    I[I_OUT_PTR], I[I_OUT_FLOW] = ptr, items
    I[I_SRC_NODE] = system.source_nodes
    ptr, cols, vals = _csr(system.BS)
    I[I_BS_PTR], I[I_BS_COL], F[F_BS_VAL] = ptr, cols, vals  # columns: displacement DOFs
    if len(system.spool_states):
        ptr, cols, vals = _csr(system.Bx_spool)
        I[I_BX_PTR], I[I_BX_COL], F[F_BX_VAL] = ptr, system.spool_states[cols], vals
    else:
        I[I_BX_PTR] = np.zeros(n_p + 1)
    acc_node, acc = [], {k: [] for k in ("p0", "V0", "gamma", "eps")}
    for fam, idx in system.volume_terms:
        acc_node.extend(int(i) for i in idx)
        for k in acc:
            acc[k].extend(getattr(fam, k))
    I[I_ACC_NODE] = acc_node
    acc_of_node = np.full(n_p, -1)
    acc_of_node[np.asarray(acc_node, dtype=int)] = np.arange(len(acc_node))
    I[I_ACC_OF_NODE] = acc_of_node
    F[F_M_STATIC], F[F_CAP], F[F_VG_STATIC] = system.m_static, system.cap, system._vg_static
    F[F_DV_STATIC], F[F_DVOL_STATIC] = system._dv_static, system._dV_static
    F[F_D2V_STATIC], F[F_D2VOL_STATIC] = system._d2v_static, system._d2V_static
    I[I_BND_FLOW] = system.bnd_flow
    F[F_BND_SIGN], F[F_BND_CAP] = system.bnd_sign, system.bnd_cap
    kc[K_BND_START] = system.bnd.start
    kc[K_N_BND_EDGE] = len(system.bnd_flow)
    F[F_ACC_P0], F[F_ACC_V0], F[F_ACC_GAMMA], F[F_ACC_EPS] = acc["p0"], acc["V0"], acc["gamma"], acc["eps"]
    F[F_ACC_INV_GAMMA] = 1.0 / np.asarray(acc["gamma"], dtype=float)

    # edges
    tp = {k: [] for k in ("col", "a", "z", "s0", "par")}
    tp_ptr = [0]
    for cls in two_port_families():  # in registry order, as the generated loops take them
        for f in system.edge_families:
            if type(f) is cls:
                tp["col"] += list(range(f.cols.start, f.cols.stop))
                tp["a"] += list(f.a)
                tp["z"] += list(f.z)
                tp["s0"] += [f.states.start + k * f.n_element_states for k in range(len(f))]
                tp["par"] += list(f.par)
        tp_ptr.append(len(tp["col"]))
    I[I_TP_COL], I[I_TP_A], I[I_TP_Z], I[I_TP_S0] = tp["col"], tp["a"], tp["z"], tp["s0"]
    I[I_TP_PTR] = tp_ptr
    I[I_TP_POFF] = np.cumsum([0] + [len(r) for r in tp["par"]])
    F[F_TP_PAR] = np.concatenate(tp["par"]) if tp["par"] else []
    val = {k: [] for k in ("col", "a", "z", "bleed", "dp_t", "root")}
    spool_keys = ("face_sigma", "preload", "k", "c", "width", "x_max", "cd", "kf_width", "k_c", "c_c", "inv_m")
    spl = {k: [] for k in ("valve", "x", "v", "a", "z") + spool_keys}
    res = {k: [] for k in ("col", "a", "z", "r")}
    seg = {k: [] for k in ("col", "state", "a", "z", "inert", "r", "uf", "uf_row")}
    uf_rate, uf_m = [], None
    for f in system.edge_families:
        cols = np.arange(f.cols.start, f.cols.stop)
        if isinstance(f, TwoPortFamily):
            continue
        if f.type_name == "damper_valve":
            first = len(val["col"])
            val["col"] += list(cols)
            val["a"] += list(f.a)
            val["z"] += list(f.z)
            val["bleed"] += list(f.bleed_cda)
            val["dp_t"] += list(f.dp_t)
            val["root"] += [f.root] * len(f.a)
            if f.n_spools:
                spl["valve"] += list(first + f.valve)
                spl["x"] += list(range(f.x.start, f.x.stop))
                spl["v"] += list(range(f.v.start, f.v.stop))
                spl["a"] += list(f._spool_a)
                spl["z"] += list(f._spool_z)
                attrs = dict(face_sigma="_face_sigma", kf_width="_kf_width", inv_m="_inv_m")
                for k in spool_keys:
                    spl[k] += list(getattr(f, attrs.get(k, k)))
            if f.n_static:  # in the same arrays, with no states (x = v = -1) and no mass or damping
                n = f.n_static
                spl["valve"] += list(first + f.qs_valve)
                spl["x"] += [-1] * n
                spl["v"] += [-1] * n
                spl["a"] += list(f.a[f.qs_valve])
                spl["z"] += list(f.z[f.qs_valve])
                qs = dict(face_sigma=f.qs_face_sigma, preload=f.qs_preload, k=f.qs_k, width=f.qs_width)
                qs.update(x_max=f.qs_x_max, cd=f.qs_cd, kf_width=f.qs_kf_width, k_c=f.qs_k_c)
                for k in spool_keys:
                    spl[k] += list(qs.get(k, np.zeros(n)))
        else:  # pipe
            res["col"] += list(cols[f.res_cols])
            res["a"] += list(f.res_a)
            res["z"] += list(f.res_z)
            res["r"] += list(f.res_resistance)
            # each unsteady segment: its first friction state and its row of rates in the packed table
            rows_before = sum(len(r) for r in uf_rate)
            uf_of = {int(s): f.uf.start + r * f.uf_rate.shape[1] for r, s in enumerate(f.uf_seg)}
            row_of = {int(s): rows_before + r for r, s in enumerate(f.uf_seg)}
            seg["col"] += list(cols[f.dyn_cols])
            seg["state"] += list(range(f.states.start, f.states.stop))
            seg["a"] += list(f.a)
            seg["z"] += list(f.z)
            seg["inert"] += list(f.inertance)
            seg["r"] += list(f.resistance)
            seg["uf"] += [uf_of.get(k, -1) for k in range(len(f.a))]
            seg["uf_row"] += [row_of.get(k, -1) for k in range(len(f.a))]
            if f.n_uf:
                uf_rate.append(f.uf_rate)
                if uf_m is not None and not np.array_equal(uf_m, f.uf_m):
                    raise NotCompilable("two pipe families with different unsteady-friction weights")
                uf_m = np.asarray(f.uf_m, dtype=float)
    for slot, d, key in (
        (I_VAL_COL, val, "col"),
        (I_VAL_A, val, "a"),
        (I_VAL_Z, val, "z"),
        (I_SP_VALVE, spl, "valve"),
        (I_SP_X, spl, "x"),
        (I_SP_V, spl, "v"),
        (I_SP_A, spl, "a"),
        (I_SP_Z, spl, "z"),
        (I_RES_COL, res, "col"),
        (I_RES_A, res, "a"),
        (I_RES_Z, res, "z"),
        (I_SEG_COL, seg, "col"),
        (I_SEG_STATE, seg, "state"),
        (I_SEG_A, seg, "a"),
        (I_SEG_Z, seg, "z"),
        (I_SEG_UF, seg, "uf"),
        (I_SEG_UF_ROW, seg, "uf_row"),
    ):
        I[slot] = d[key]
    F[F_VAL_BLEED], F[F_VAL_DPT], F[F_VAL_ROOT] = val["bleed"], val["dp_t"], val["root"]
    for slot, key in zip(
        (F_SP_FACE_SIGMA, F_SP_PRELOAD, F_SP_K, F_SP_C, F_SP_WIDTH, F_SP_XMAX, F_SP_CD, F_SP_KF_WIDTH, F_SP_KC),
        spool_keys[:9],
    ):
        F[slot] = spl[key]
    F[F_SP_CC], F[F_SP_INV_M] = spl["c_c"], spl["inv_m"]
    F[F_RES_R] = res["r"]
    F[F_SEG_INERT], F[F_SEG_R] = seg["inert"], seg["r"]
    F[F_UF_RATE] = np.concatenate(uf_rate) if uf_rate else []
    F[F_UF_M] = uf_m if uf_m is not None else []
    kc[K_N_UF_TERMS] = len(uf_m) if uf_m is not None else 0

    # mechanics: s = S q, the hydraulic strut force B^T (p - p_s), gen = -S^T f, tyres, end stops
    ptr, cols, vals = _csr(mech.S)
    I[I_S_PTR], I[I_S_COL], F[F_S_VAL] = ptr, cols, vals
    ptr, cols, vals = _csr(mech.S.T)
    I[I_ST_PTR], I[I_ST_COL], F[F_ST_VAL] = ptr, cols, vals
    ptr, cols, vals = _csr(system.B.T)
    I[I_BT_PTR], I[I_BT_COL], F[F_BT_VAL] = ptr, cols, vals
    F[F_K_S], F[F_C_S], F[F_K_T], F[F_C_T], F[F_MASS] = mech.k_s, mech.c_s, mech.k_t, mech.c_t, mech.mass
    F[F_S_DENSE] = np.asarray(mech.S, dtype=float).ravel()
    I[I_WHEEL] = mech.wheel
    I[I_STOP_CORNER] = system.stop_corner
    F[F_STOP_BUMP], F[F_STOP_REBOUND] = system.s_bump, system.s_rebound
    F[F_STOP_K], F[F_STOP_C] = system.k_stop, system.c_stop
    F[F_STOP_BUMP_ON], F[F_STOP_REBOUND_ON] = system._bump_on, system._rebound_on

    n_c = len(mech.corner_names)
    n = system.n_states
    for slot, size in (
        (W_P, n_nodes),
        (W_H, n_nodes),
        (W_FLOW, n_flow),
        (W_CDA, len(val["col"])),
        (W_NET, n_p),
        (W_VOL, n_p),
        (W_DVOL, n_p),
        (W_S, n_c),
        (W_SD, n_c),
        (W_FSTRUT, n_c),
        (W_FS0, n_c),
        (W_STOP, n_c),
        (W_GEN, mech.n),
        (J_Y0, n),
        (J_YP, n),
        (J_F0, n),
        (J_FPERT, n),
        (J_HSTEP, n),
    ):
        F[slot] = np.zeros(size)
    F[J_TYPICAL] = system.layout.typical_array()
    F[W_PGUESS] = np.full(n_p, system.p_static)
    F[W_HGUESS] = np.full(n_p, np.nan)
    F[W_MLAST] = np.full(n_p, np.nan)
    F[W_VGLAST] = np.full(n_p, np.nan)
    F[W_VLAST] = np.full(n_p, np.nan)
    F[W_DVLAST] = np.full(n_p, np.nan)
    F[W_RECOVERY_KEPT] = np.full((W_RECOVERY_KEPT - W_PGUESS) * n_p, np.nan)
    F[F_SCALAR] = fc
    I[I_SCALAR] = kc
    return F, I


class CompiledRHS:
    """The compiled right-hand side and finite-difference Jacobian of one :class:`~hisnet.assembly.system.System`
    (see the module docstring). Build it with :func:`compile_system`."""

    def __init__(self, system):
        fns = _jit()
        self._rhs_fn = fns["_rhs_kernel"]
        self._jac_fn = fns["_jacobian_kernel"]
        self._pressures_fn = fns["_pressures"]
        F, I = _pack(system)
        self.n_states = system.n_states
        #: where the state of a name lives in the state vector (``System.index``)
        self.index_of = system.layout.index
        self._shape_y = (system.n_states,)
        self._shape_f = (system.mech.n,)
        self._shape_q = (len(system.source_names),)
        self._shape_road = (len(system.mech.corner_names),)

        # Jacobian: the pattern, its column colours and the CSC arrays the kernel reads
        pattern = sp.csc_matrix(system.jac_sparsity())
        pattern.sum_duplicates()
        pattern.sort_indices()
        pattern.data[:] = 1.0
        #: the structural non-zeros of d(rhs)/dy (csc, sorted indices): the order of jacobian_data
        self.jac_pattern = pattern
        strut = sp.csc_matrix(system.strut_sparsity())
        resolved = strut_resolved_rows(system, pattern, strut)
        colouring = pattern
        if resolved:  # the body's rows leave the colouring; the strut forces they read join it
            keep = np.ones(system.n_states)
            keep[list(resolved)] = 0.0
            sparse_rows = (sp.diags(keep) @ pattern).tocsc()
            sparse_rows.eliminate_zeros()
            colouring = sp.vstack([sparse_rows, strut]).tocsc()
        groups = colour_columns(colouring)
        #: how many column colours the Jacobian's differences perturb together
        self.n_groups = len(groups)
        #: rhs evaluations of a Jacobian given its state's rates: one per colour, and one at the
        #: state itself for its strut forces where the body's rows are resolved through them
        self.calls_per_jacobian = self.n_groups + int(bool(resolved))
        #: rhs evaluations made by the last jacobian call (one more without f0)
        self.jacobian_calls = self.calls_per_jacobian
        I[I_GRP_PTR] = np.cumsum([0] + [len(g) for g in groups])
        I[I_GRP_COL] = [j for g in groups for j in g]
        I[I_JAC_PTR] = pattern.indptr
        I[I_JAC_ROW] = pattern.indices
        I[I_JAC_DOF] = [resolved.get(int(r), -1) for r in pattern.indices]
        I[I_STRUT_PTR] = strut.indptr if resolved else np.zeros(system.n_states + 1)
        I[I_STRUT_ROW] = strut.indices if resolved else []

        fp, f_off = F.finish()
        idata, i_off = I.finish()
        head = len(i_off) + len(f_off)  # the offset tables head ip: index slots, then float slots
        self._fp = fp
        self._ip = np.ascontiguousarray(np.concatenate([i_off + head, f_off, idata]), dtype=np.int64)
        self._fp[f_off[W_P] + system.n_p : f_off[W_P + 1]] = system.p_fixed
        self._y0 = fp[f_off[J_Y0] : f_off[J_Y0 + 1]]
        self._f0 = fp[f_off[J_F0] : f_off[J_F0 + 1]]
        self._flat = np.zeros(self._shape_road)
        self._n_p = system.n_p
        self._n_flows = len(system.flow_names)
        self._n_pressures = f_off[W_P + 1] - f_off[W_P]  # the kernel's pressure array, fixed ones included
        self._p_scratch = np.empty(self._n_pressures)
        self._h_scratch = np.empty(self._n_pressures)

    def pressures(self, Y) -> np.ndarray:
        """Node pressures (Pa) of one state or of rows of states ``Y``: the kernel's recovery
        (System.pressures term by term), for the checks on a run's output."""
        Y = np.asarray(Y, dtype=float)
        rows = np.ascontiguousarray(np.atleast_2d(Y))
        fn = self._pressures_fn
        p_all = np.empty(self._n_pressures)
        h_all = np.empty(self._n_pressures)
        out = np.empty((len(rows), self._n_p))
        for k in range(len(rows)):
            fn(rows[k], p_all, h_all, self._fp, self._ip, False)
            out[k] = p_all[: self._n_p]
        return out if Y.ndim > 1 else out[0]

    def flows(self, Y) -> np.ndarray:
        """The edges' flows (m^3/s, ``System.flow_names``' order) of rows of states ``Y``:
        ``System._eval``'s within what the pressure recovery's tolerance moves, as the right-hand side
        computes them on its way (its recovery started cold), for a run's channels."""
        rows = np.ascontiguousarray(np.atleast_2d(np.asarray(Y, dtype=float)))
        f_off = self._ip[_N_I + 1 :]
        n_f = self._n_flows
        scratch = self._fp[f_off[W_FLOW] : f_off[W_FLOW] + n_f]
        f_ext, q_src, zr, zrd = self._inputs(np.zeros(self._shape_f), np.zeros(self._shape_q), None)
        if rows.shape[1:] != self._shape_y:
            raise ValueError(f"Y has rows of shape {rows.shape[1:]}, the system needs {self._shape_y}")
        rates = np.empty(self._shape_y)
        out = np.empty((len(rows), n_f))
        warm = self._fp[f_off[F_SCALAR] + C_WARM]
        self._fp[f_off[F_SCALAR] + C_WARM] = 0.0
        try:
            for k in range(len(rows)):
                self._rhs_fn(rows[k], f_ext, q_src, zr, zrd, rates, self._fp, self._ip)
                out[k] = scratch
        finally:
            self._fp[f_off[F_SCALAR] + C_WARM] = warm
        return out

    def pressures_exist(self, y) -> bool:
        """Whether every node's pressure of the state ``y`` (one, a contiguous float64 array) has a
        solution: :meth:`pressures` without its checks and copies, for a run's checks on its way."""
        p = self._p_scratch
        self._pressures_fn(y, p, self._h_scratch, self._fp, self._ip, False)
        return bool(np.isfinite(p[: self._n_p]).all())

    def forget(self) -> None:
        """Clear the pressure recovery's memory of the last call (see :func:`_pressures`), so that
        what follows is computed as from a new kernel: a run begins with it, and is then the same to
        the last bit whatever ran before it."""
        f_off = self._ip[_N_I + 1 :]
        self._fp[f_off[W_PGUESS] : f_off[W_RECOVERY_KEPT + 1]] = np.nan

    def warm_start(self, on: bool) -> None:
        """Whether the right-hand side's pressure recovery starts from what it kept of its last call
        (see :func:`_pressures`; off as compiled). Warm, a node's pressure depends on the calls
        before at the recovery's tolerance, and the same state evaluated twice may differ in the
        last bits: CVODE's Newton iteration, which stops on a small correction, does not see it;
        scipy's Radau, which fails an iteration whose corrections stop shrinking however small they
        are, stalls on it (tests/unit/test_compiled.py). Only CVODE's integrations switch it on."""
        self._fp[self._ip[_N_I + 1 + F_SCALAR] + C_WARM] = 1.0 if on else 0.0

    def with_roll_gravity(self, value: float) -> CompiledRHS:
        """A copy whose right-hand side applies the rolled body's weight moment ``value * phi``
        (N*m/rad, :attr:`hisnet.physics.vehicle.Mechanics.roll_gravity`; a handling run), with its own
        parameter and scratch array; the compiled functions are shared."""
        out = copy.copy(self)
        out._fp = self._fp.copy()
        f_off = self._ip[_N_I + 1 :]  # the float slots' offsets, as _fs reads them
        out._y0 = out._fp[f_off[J_Y0] : f_off[J_Y0 + 1]]
        out._f0 = out._fp[f_off[J_F0] : f_off[J_F0 + 1]]
        _fs(out._fp, out._ip, F_SCALAR)[C_ROLL_GRAVITY] = value
        return out

    def _checked(self, a, shape, what):
        """``a`` as a contiguous float64 array of ``shape`` (no copy when it is one already, so
        that the kernel is compiled for C-contiguous float64 arrays only, writable or read-only)."""
        if type(a) is np.ndarray and a.dtype is _F8 and a.shape == shape and a.flags.c_contiguous:
            return a
        a = np.ascontiguousarray(a, dtype=np.float64)
        if a.shape != shape:
            raise ValueError(f"{what} has shape {a.shape}, the system needs {shape}")
        return a

    def _inputs(self, f_ext, q_src, road):
        """The loads, source flows and road input (z_r, z_r'; zeros for a flat road) as the kernel
        takes them, checked."""
        f_ext = self._checked(f_ext, self._shape_f, "f_ext")
        q_src = self._checked(q_src, self._shape_q, "q_src")
        if road is None:
            return f_ext, q_src, self._flat, self._flat
        return (
            f_ext,
            q_src,
            self._checked(road[0], self._shape_road, "road[0]"),
            self._checked(road[1], self._shape_road, "road[1]"),
        )

    def rhs(self, t: float, y: FloatArray, f_ext: FloatArray, q_src: FloatArray, road=None, out=None) -> FloatArray:
        """dy/dt at time ``t`` (s) and state ``y``, for generalised loads ``f_ext`` (N, N*m per DOF),
        source flows ``q_src`` (m^3/s per flow source) and road input ``road`` = (z_r, z_r') per corner
        (m, m/s; None: flat road): :meth:`System.rhs <hisnet.assembly.system.System.rhs>`, written into
        ``out`` (a float64 array of n_states) when given and returned. ``y`` may be read-only."""
        shape = self._shape_y
        y = self._checked(y, shape, "y")
        f_ext, q_src, zr, zrd = self._inputs(f_ext, q_src, road)
        if out is None:
            out = np.empty(shape)
        elif type(out) is not np.ndarray or out.dtype is not _F8 or out.shape != shape or not out.flags.c_contiguous:
            raise ValueError(f"out must be a contiguous float64 array of shape {shape}")
        self._rhs_fn(y, f_ext, q_src, zr, zrd, out, self._fp, self._ip)
        return out

    def jacobian_data(self, t, y, f_ext, q_src, road, f0, out_data) -> FloatArray:
        """Fill ``out_data`` (float64, ``jac_pattern.nnz`` entries, in the order of ``jac_pattern``'s
        CSC data) with the grouped forward-difference d(rhs)/dy at ``y`` for the inputs of :meth:`rhs`,
        and return it; ``f0`` is rhs at ``y`` (None: computed here). One compiled call."""
        np.copyto(self._y0, self._checked(y, self._shape_y, "y"))  # a copy: y may be read-only
        need_f0 = f0 is None
        if not need_f0:
            np.copyto(self._f0, self._checked(f0, self._shape_y, "f0"))
        f_ext, q_src, zr, zrd = self._inputs(f_ext, q_src, road)
        nnz = self.jac_pattern.nnz
        if type(out_data) is not np.ndarray or out_data.dtype is not _F8 or out_data.shape != (nnz,):
            raise ValueError(f"out_data must be a float64 array of {nnz} entries")
        if not out_data.flags.c_contiguous:
            raise ValueError("out_data must be contiguous")
        self._jac_fn(f_ext, q_src, zr, zrd, need_f0, out_data, self._fp, self._ip)
        self.jacobian_calls = self.n_groups + 1 if need_f0 else self.calls_per_jacobian  # y0's call has the struts
        return out_data

    def ordered(self, perm) -> OrderedRHS:
        """The right-hand side and Jacobian on states in the order ``perm`` (an integrator's
        order: its state ``k`` is the system's ``perm[k]``), see :class:`OrderedRHS`."""
        return OrderedRHS(self, perm)

    def jacobian(self, t, y, f_ext, q_src, road=None, f0=None) -> sp.csc_matrix:
        """The grouped forward-difference d(rhs)/dy at ``y`` (:meth:`jacobian_data`) as a new
        csc_matrix with the pattern of ``jac_pattern``."""
        p = self.jac_pattern
        data = self.jacobian_data(t, y, f_ext, q_src, road, f0, np.empty(p.nnz))
        return sp.csc_matrix((data, p.indices.copy(), p.indptr.copy()), shape=p.shape)


class OrderedRHS:
    """A :class:`CompiledRHS` seen in another state order, for an integrator that reorders the
    states (CVODE's band solver, :func:`hisnet.run.solve.band_order`): no reordering in Python, each
    call is one compiled call. ``perm[k]`` is the system's index of the integrator's state ``k``."""

    def __init__(self, base: CompiledRHS, perm):
        fns = _jit()
        self._rhs_fn = fns["_rhs_ordered"]
        self._jac_fn = fns["_jacobian_ordered"]
        self.base = base
        n = base.n_states
        self.perm = np.ascontiguousarray(perm, dtype=np.int64)
        if sorted(self.perm.tolist()) != list(range(n)):
            raise ValueError(f"perm must be a permutation of 0..{n - 1}")
        iperm = np.argsort(self.perm)
        coo = base.jac_pattern.tocoo()  # in the order of the CSC data
        #: where each Jacobian entry goes in the integrator's order
        self.rows = np.ascontiguousarray(iperm[coo.row], dtype=np.int64)
        self.cols = np.ascontiguousarray(iperm[coo.col], dtype=np.int64)
        self._ysys = np.empty(n)
        self._fsys = np.empty(n)
        self._data = np.empty(base.jac_pattern.nnz)

    def rhs_into(self, t, ycv, out, f_ext, q_src, road=None) -> bool:
        """Rates at time ``t`` and the integrator's state ``ycv`` (read-only is fine) into ``out``,
        both in its order, for the inputs of :meth:`CompiledRHS.rhs`; returns whether every rate
        is finite."""
        f_ext, q_src, zr, zrd = self.base._inputs(f_ext, q_src, road)
        return self._rhs_fn(
            ycv, self.perm, self._ysys, self._fsys, f_ext, q_src, zr, zrd, out, self.base._fp, self.base._ip
        )

    def jacobian_into(self, t, ycv, fcv, out, f_ext, q_src, road=None) -> None:
        """The grouped finite-difference Jacobian at ``ycv`` with rates ``fcv`` into the 2-D array
        ``out`` (only the pattern's entries are written), in the integrator's order."""
        b = self.base
        f_ext, q_src, zr, zrd = b._inputs(f_ext, q_src, road)
        self._jac_fn(ycv, fcv, self.perm, f_ext, q_src, zr, zrd, self._data, self.rows, self.cols, out, b._fp, b._ip)
        b.jacobian_calls = b.calls_per_jacobian


def strut_resolved_rows(system, pattern, strut=None) -> dict[int, int]:
    """The acceleration rows of the body's DOFs (row: DOF) whose Jacobian the compiled kernel takes
    from the strut forces' differences: ``-S^T f_strut / m`` (and the roll's gravity on the roll),
    each of those rows reading every strut and so every chamber. Out of the colouring, they no
    longer set the number of colours to their own width (the half car's 20 states, the full car's
    38). A row whose pattern holds a state the struts do not read stays differenced directly
    (``strut``: :meth:`hisnet.assembly.system.System.strut_sparsity`, when the caller has it)."""
    mech = system.mech
    strut = sp.csr_matrix(system.strut_sparsity() if strut is None else strut)
    rows = sp.csr_matrix(pattern)
    S = np.asarray(mech.S)
    out = {}
    for d in sorted(set(range(mech.n)) - {int(w) for w in mech.wheel}):
        cover = set()
        for c in np.nonzero(S[:, d])[0]:
            cover.update(strut.indices[strut.indptr[c] : strut.indptr[c + 1]].tolist())
        if d == 1:
            cover.add(system.mq.start + 1)  # the rolled body's weight moment (gen[1] in the kernel)
        r = system.mv.start + d
        if set(rows.indices[rows.indptr[r] : rows.indptr[r + 1]].tolist()) <= cover:
            out[r] = d
    return out


def compile_system(system) -> CompiledRHS:
    """The compiled right-hand side of ``system`` (a :class:`hisnet.assembly.system.System`). Raises
    :class:`NotCompilable` when numba is missing or the system holds a family or a feature the
    kernel does not implement."""
    if not available():
        raise NotCompilable("numba is not installed (pip install numba)")
    reason = _refuse(system)
    if reason is not None:
        raise NotCompilable(reason)
    return CompiledRHS(system)


__all__ = ["CompiledRHS", "NotCompilable", "OrderedRHS", "available", "compile_system"]
