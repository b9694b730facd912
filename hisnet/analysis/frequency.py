"""Frequency response of an assembled system, from any input to any output: linear at rest, and
amplitude-dependent by harmonic balance.

Takes a :class:`~hisnet.assembly.system.System`; gives :class:`FrequencyResponse` objects (complex
responses per unit input, peaks with their frequency and damping, CSV/JSON with units, Bode plots).

Inputs (:func:`inputs`, one definition that the ride and handling work reuse). Each input is a unit
pattern of the three ways the right-hand side ``System.rhs(t, y, f_ext, q_src, road)`` is driven:
generalised loads ``f_ext``, source flows ``q_src`` and the tyre-contact heights ``road``:

* ``bounce_force`` (N, up), ``roll_moment`` (N*m, right side down), ``pitch_moment`` (N*m, nose
  down) at the centre of gravity, as the scenario load kinds of the same names;
* ``road.<corner>.z`` (m): the tyre contact of one corner;
* modal road patterns: ``road.bounce`` (m, every contact), ``road.roll`` (rad: contact ``j``
  moves ``y_j*phi``, the body's roll convention), ``road.pitch`` (rad: ``-x_j*theta``) and
  ``road.warp`` (m: the diagonal pattern ``s_j*w`` of :meth:`~hisnet.physics.vehicle.Mechanics.warp_pattern`);
* ``source.<node>.q`` (m^3/s) for every flow source.

A road input of height ``z_r`` also moves the contact at ``z_r' = j*omega*z_r`` (tyre damping), so
its input matrix is ``B(omega) = B_z + j*omega*B_zdot``. A road at a speed (the ride work) is the
same pattern with the complex weights ``exp(-j*omega*x_j/V)`` per corner: :meth:`Input.weights`
takes any complex weights.

Outputs (:func:`output_names`): every channel of :func:`hisnet.results.derive_channels` that depends
on the state alone (body and wheel displacements and rates, strut compressions, node pressures,
edge flows, valve lifts, gas volumes), plus, from one table of linear maps of the state ``y``, its
rate ``dy = rhs`` and the road (:class:`_Extra`): the accelerations ``<dof>.ddot`` (rows of the
right-hand side), ``road.<corner>.z``, ``tyre.<corner>.deflection`` (m, compressed positive),
``tyre.<corner>.force`` (N, the dynamic tyre load ``k_t*(z_r - z_w) + c_t*(z_r' - z_w')``) and
``strut.<corner>.force`` (N, pushing body up and wheel down: the tyre force less the wheel's mass
times its acceleration). The formulation of the fluid states does not matter: everything is a
finite difference of the System's own right-hand side and output functions.

Linear response. At the static equilibrium ``y0`` (:func:`hisnet.assembly.operating.static_equilibrium`),
``A = d(rhs)/dx`` by central differences over the structural sparsity (columns of one colour are
perturbed together), ``B`` and ``C``, ``D`` likewise, in the coordinates ``x`` of
:class:`hisnet.assembly.operating.PressureCoordinates` (each node's pressure in place of its mass state: the
quotients of the mass states carry the pressure recovery's round-off, which with a near-rigid oil
swamps them); ``H(j*omega) = C (j*omega*I - A)^-1 B + D``.
The states are scaled by their typical sizes first (``T^-1 A T``: the raw matrix mixes metres,
radians and pascals, and its shifted form has a condition number of 1e23 on the full car, 1e6
scaled). The sweep (:func:`linear_response`) diagonalises the scaled ``A`` once and evaluates every
frequency as one diagonal scaling and one matrix product (the modal form of ``(j*omega*I - A)^-1``),
checked at three frequencies against one sparse LU per frequency (``scipy.sparse.linalg.splu``),
which it falls back to when they differ by more than ``MODAL_CHECK``. At zero
frequency ``A`` is singular wherever a closed circuit conserves its fluid mass; there the static
gain solves the bordered system ``[A, G^T; G, 0]`` with ``G`` the gradient of the closed circuits'
fluid masses (the perturbation keeps each circuit's mass), which is the static stiffness.

Peaks (:func:`find_peaks`) are the local maxima of ``|H|``, refined by a parabola in log-log
co-ordinates, with the half-power damping ratio ``(f2 - f1)/(2*f_peak)`` (Ewins, *Modal Testing*,
2000, sec. 4.3; approximate above zeta ~ 0.1) and, for the linear response, the pole of ``A``
whose modal term dominates that response at the peak (its undamped frequency ``|lambda|/2*pi``
and ``zeta = -Re(lambda)/|lambda|``): the figures of ``hisnet modes``.

Amplitude-dependent response: harmonic balance. Turbulent orifices and valves have almost no
resistance at zero flow and the gas springs stiffen with their volume change, so the response at
1 kN*m and at 20 kN*m differ, and neither is the linearisation at rest. :func:`frequency_response`
with ``amplitude`` solves, at each frequency, for the periodic state
``y(t) = y0 + Y_0 + Re(sum_h Y_h exp(j*h*omega*t))`` (``h = 1..harmonics``) driven by
``u(t) = U cos(omega*t)``: the harmonic-balance residuals ``j*h*omega*Y_h - F_h`` (``F_h`` the
h-th Fourier coefficient of ``rhs(y(t), u(t))``) and the mean ``F_0`` vanish. The coefficients are
computed by the alternating frequency/time scheme (Cameron & Griffin, J. Appl. Mech. 56, 1989:
sample ``y`` at ``M`` phases, evaluate the System's own right-hand side, FFT back), so every
nonlinearity of the model (regularised orifice roots, spool seats and stops, the gas laws, the
fluid's bulk modulus) enters exactly as the time integration sees it, with no per-component
describing function to keep equal to the component. Newton's method is exact: with
``y = y0 + sum_h c_h exp(j*h*theta)`` the derivatives of the harmonic residuals are
``j*h*omega*delta_hl - J_(h-l)``, ``J_m`` the m-th Fourier coefficient of ``J(y(theta))`` (the phase-
averaged Jacobian ``J_0`` is the describing-function derivative, Gelb & Vander Velde,
*Multiple-Input Describing Functions*, 1968; ``J_2`` couples a harmonic with its conjugate, which a
turbulent orifice makes large), all harmonics solved together in one sparse LU with the mean's rows
bordered by the fluid-mass constraint; it converges quadratically near the answer. Far from it
(large amplitude: valves cracking, chambers drawn towards vacuum) the step is globalised: it is
halved until the squared residual norm (in scaled states, the norm the Newton step descends) falls
by the Armijo fraction, and where the Newton matrix is singular or its direction finds no decrease
a Levenberg-Marquardt step of the same linearisation is taken instead. Each frequency starts from
the previous one's solution (continuation along the grid); a frequency that fails is solved by
continuation in the amplitude from rest, in steps of first 1/32 of it, each predicted by the secant
through the last two solutions, halved on failure and lengthened by half after a quick success.
Frequencies where it still fails are flagged in ``FrequencyResponse.converged``, with no response
(a response that cavitates or reaches the end stops may have no periodic answer of few harmonics;
the Newton iterations spent are in ``FrequencyResponse.iterations``).

Truncation check. A converged solution of the truncated problem can still be the wrong answer: the
truncation error grows with the amplitude (on the test rig at 2 Hz, against the sine-driven
integration, three harmonics are 3 % off at 5 kN*m and 15 % at 7 kN*m). So every point that
converges with ``H`` harmonics is solved again with ``H +`` :data:`TRUNCATION_STEP` (the samples
raised in proportion, warm-started from the ``H`` answer padded with zero harmonics, with the
amplitude continuation as the fallback) and the fundamental (complex) of every requested output is
compared: a relative change above :data:`TRUNCATION_TOL` (2 %; an output the input barely drives
is measured against the motion's size, :data:`TRUNCATION_NEGLIGIBLE`) raises the order again, up
to :data:`TRUNCATION_MAX_HARMONICS` (3, 5, 7, 9). The answer reported is that of the lower of the
first two successive orders that agree, with that order in ``FrequencyResponse.harmonics`` and
the relative change in ``FrequencyResponse.truncation_error`` (the estimate of its truncation
error); a point where no two orders agree, or where a higher order does not converge, has no
response (NaN, not converged, ``FrequencyResponse.failure`` "truncation" or "newton"). The cost:
at least one more solve per frequency, from a warm start (on the rig some 8 Newton iterations
with five harmonics after 29 with three at 3 kN*m), each iteration of order ``H`` a sparse LU of
``(2H+1)`` blocks and ``8H`` samples of the Jacobian, so at small amplitude the check costs about
as much as the solve it checks (fewer iterations, each dearer), and where the truncation matters
the escalation costs several times the solve (7 kN*m: three harmonics 119 iterations, then 18,
373 and 23 at five, seven and nine, which still differ by 3.6 %: not converged; 10 kN*m: 138,
then 459, 22 and 512, 2.2 % between seven and nine: not converged). The equivalent linear response reported is
``(output's fundamental)/U``.
``tests/unit/test_frequency.py`` checks it against the steady state of sine-driven integrations
(:func:`sine_response`).

Where the balance has no answer: the periodic steady state by integration. On the shipped half
car at 20 kN*m and 2 Hz the balance fails at three harmonics (266 Newton iterations, the
continuation stalling near 11.5 kN*m), and again warm-started from the true periodic state (306
iterations; nine harmonics had not converged after 20 minutes): the spools slam on their seats
every cycle, which few harmonics cannot hold. So ``method="auto"`` (the default) answers such a
frequency by :func:`periodic_response`: hisnet's own run under the sine, one period at a time
after a settling time until the free motion left in the fundamental is below
:data:`PERIODIC_TOL`, projected on ``exp(j*omega*t)``. It is exact to the integration's tolerance
and the settling, at the cost of the settling time (the seats hold the step short, issue 21).
``FrequencyResponse.method`` says per frequency which method answered.
"""

from __future__ import annotations

import fnmatch
import json
import math
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from hisnet.assembly.operating import GroupedJacobian, PressureCoordinates, static_equilibrium

FloatArray = np.ndarray


# -- inputs ----------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Input:
    """A unit input: generalised loads ``f_ext`` (per mechanical DOF), source flows ``q_src`` and
    tyre-contact heights ``road`` (per corner) per unit of the input, in SI."""

    name: str
    unit: str
    description: str
    f_ext: FloatArray
    q_src: FloatArray
    road: FloatArray

    def weights(self, road: FloatArray) -> Input:
        """The same input with other (complex) road weights, e.g. ``exp(-j*omega*x_j/V)``."""
        return Input(self.name, self.unit, self.description, self.f_ext, self.q_src, np.asarray(road))


def inputs(system) -> dict[str, Input]:
    """Every input of ``system`` by name (see the module docstring)."""
    mech = system.mech
    n, nc, ns = mech.n, len(mech.corner_names), len(system.source_names)
    out: dict[str, Input] = {}

    def add(name, unit, desc, f=None, q=None, r=None):
        out[name] = Input(
            name,
            unit,
            desc,
            np.zeros(n) if f is None else f,
            np.zeros(ns) if q is None else q,
            np.zeros(nc) if r is None else r,
        )

    def unit_vec(k, size):
        v = np.zeros(size)
        v[k] = 1.0
        return v

    add("bounce_force", "N", "vertical force at the centre of gravity, up", f=unit_vec(0, n))
    add("roll_moment", "N*m", "roll moment at the centre of gravity, right side down", f=unit_vec(1, n))
    if mech.has_pitch:
        add("pitch_moment", "N*m", "pitch moment at the centre of gravity, nose down", f=unit_vec(mech.pitch_index, n))
    for j, c in enumerate(mech.corner_names):
        add(f"road.{c}.z", "m", f"tyre-contact height under {c}, up", r=unit_vec(j, nc))
    add("road.bounce", "m", "every tyre contact up together", r=np.ones(nc))
    if np.ptp(mech.y) > 0:
        add("road.roll", "rad", "the contacts in a rolled plane (contact j moves y_j*phi)", r=mech.y.copy())
    if mech.has_pitch and np.ptp(mech.x) > 0:
        add("road.pitch", "rad", "the contacts in a pitched plane (contact j moves -x_j*theta)", r=-mech.x.copy())
    s = mech.warp_pattern()
    if s is not None:
        add("road.warp", "m", "the diagonal warp pattern s_j*w of the contacts", r=s.astype(float))
    for k, name in enumerate(system.source_names):
        add(f"source.{name}.q", "m^3/s", f"flow into the flow source {name}", q=unit_vec(k, ns))
    return out


# -- outputs ---------------------------------------------------------------------------------------
class _Extra:
    """Outputs that are linear maps of the state ``y``, its rate ``dy`` and the road ``(z_r, z_r')``:
    ``out = Ey y + Edy dy + Ez z_r + Ezd z_r'`` (the one place these channels are defined)."""

    def __init__(self, system):
        mech = system.mech
        n, nc = system.n_states, len(mech.corner_names)
        names, units = [], []
        rows: list[tuple[dict, dict, dict, dict]] = []
        mv = system.mv.start
        mq = system.mq.start
        for i, dof in enumerate(mech.dof_names):
            base = "m" if not dof.startswith(("body.roll", "body.pitch")) else "rad"
            names.append(f"{dof}.ddot")
            units.append(f"{base}/s^2")
            rows.append(({}, {mv + i: 1.0}, {}, {}))
        for j, c in enumerate(mech.corner_names):
            w = int(mech.wheel[j])
            kt, ct, mw = float(mech.k_t[j]), float(mech.c_t[j]), float(mech.mass[w])
            names += [f"road.{c}.z", f"tyre.{c}.deflection", f"tyre.{c}.force", f"strut.{c}.force"]
            units += ["m", "m", "N", "N"]
            rows.append(({}, {}, {j: 1.0}, {}))
            rows.append(({mq + w: -1.0}, {}, {j: 1.0}, {}))
            tyre = ({mq + w: -kt, mv + w: -ct}, {}, {j: kt}, {j: ct})
            rows.append(tyre)
            rows.append((tyre[0], {mv + w: -mw}, tyre[2], tyre[3]))
        self.names, self.units = names, units

        def mat(which, ncols):
            m = sp.lil_matrix((len(rows), ncols))
            for r, row in enumerate(rows):
                for k, v in row[which].items():
                    m[r, k] = v
            return m.tocsr()

        self.Ey, self.Edy, self.Ez, self.Ezd = mat(0, n), mat(1, n), mat(2, nc), mat(3, nc)

    def values(self, Y, DY, ZR, ZRD) -> FloatArray:
        """Rows of outputs for rows of states, rates and road inputs."""
        return (self.Ey @ Y.T + self.Edy @ DY.T + self.Ez @ ZR.T + self.Ezd @ ZRD.T).T


def _state_channels(system, Y, P=None) -> tuple[list[str], FloatArray]:
    """The state-only channels of :func:`hisnet.results.derive_channels` (the tyre channels, which
    need the road, come from :class:`_Extra`) for rows of states ``Y`` (their node pressures ``P``
    when the caller holds them)."""
    from hisnet.results import derive_channels

    ch = derive_channels(system, np.atleast_2d(Y), P=P)
    names = [k for k in ch if not k.startswith(("tyre.", "road."))]
    return names, np.column_stack([ch[k] for k in names])


def output_names(system) -> dict[str, str]:
    """Every output channel of ``system`` with its SI unit."""
    from hisnet.results import unit_of

    names, _ = _state_channels(system, system.initial_state())
    out = {k: unit_of(k) for k in names}
    ex = _Extra(system)
    out.update(zip(ex.names, ex.units))
    return out


def select_outputs(system, patterns) -> list[str]:
    """Output names matching any of the shell-style ``patterns`` (exact names first); raises
    KeyError naming close matches for a pattern that matches nothing."""
    import difflib

    allnames = list(output_names(system))
    out: list[str] = []
    for pat in patterns:
        hits = [pat] if pat in allnames else [n for n in allnames if fnmatch.fnmatchcase(n, pat)]
        if not hits:
            close = difflib.get_close_matches(pat, allnames, n=3)
            raise KeyError(f"no output {pat!r}" + (f"; did you mean {', '.join(close)}?" if close else ""))
        out.extend(h for h in hits if h not in out)
    return out


def _fast_rhs(system):
    """The compiled kernel's rhs when it covers the circuit (the same law as ``System.rhs``,
    :mod:`hisnet.assembly.compiled`), else ``System.rhs``."""
    try:
        from hisnet.run.solve import rhs_backend

        kernel = rhs_backend(system, "auto")
    except Exception:  # numba missing or the kernel refusing: the numpy rhs is the same law
        kernel = None
    return system.rhs if kernel is None else kernel.rhs


# -- linearisation ---------------------------------------------------------------------------------
@dataclass
class Linearisation:
    """``dx/dt = A dx + B_f f + B_q q + B_z z_r + B_zd z_r'``, ``out = C dx + D_* (inputs)`` at the
    state ``y0``, in the coordinates ``x`` of ``coordinates`` (a
    :class:`~hisnet.assembly.operating.PressureCoordinates`: the node pressures in place of their mass states)
    or, when it is None, of the state itself."""

    system: object
    y0: FloatArray
    A: sp.csc_matrix
    B: dict  # "f", "q", "z", "zd" -> dense (n, k)
    C: sp.csr_matrix
    D: dict  # same keys -> dense (n_out, k)
    outputs: list[str]
    units: list[str]
    mass_gradient: FloatArray  # (closed circuits, n)
    typical: FloatArray  # typical size of each state (the scaling of the solves)
    coordinates: object = None
    _poles: FloatArray | None = None
    _modal: tuple | None = None
    _scaled: tuple | None = None

    def input_vectors(self, inp: Input, omega: float) -> tuple[FloatArray, FloatArray]:
        """The input column ``b(omega)`` (n,) and feed-through ``d(omega)`` (n_out,) of ``inp``."""
        B, D = self.B, self.D
        jw = 1j * omega
        b = B["f"] @ inp.f_ext + B["q"] @ inp.q_src + (B["z"] + jw * B["zd"]) @ inp.road
        d = D["f"] @ inp.f_ext + D["q"] @ inp.q_src + (D["z"] + jw * D["zd"]) @ inp.road
        return b, d

    def poles(self) -> FloatArray:
        """Eigenvalues of ``A`` (1/s), computed once."""
        if self._poles is None:
            T = self.typical
            self._poles = np.linalg.eigvals(self.A.toarray() * (T[None, :] / T[:, None]))
        return self._poles


def linearise(system, y0=None, pressure_coordinates: bool = True) -> Linearisation:
    """The linearisation of ``system`` at ``y0`` (default: the static equilibrium under no load),
    in :class:`~hisnet.assembly.operating.PressureCoordinates` (the default: clean difference quotients at any
    stiffness of the oil) or, with ``pressure_coordinates=False``, in the state's own (the
    harmonic balance's)."""
    if y0 is None:
        y0, _ = static_equilibrium(system)
    y0 = np.asarray(y0, dtype=float)
    mech = system.mech
    n, nd, nc, ns = system.n_states, mech.n, len(mech.corner_names), len(system.source_names)
    f0, q0, z0 = np.zeros(nd), np.zeros(ns), np.zeros(nc)
    road0 = (z0, z0)
    pc = PressureCoordinates(system) if pressure_coordinates and system.n_p else None
    if pc is None:
        x0, fun, pattern = y0, system.rhs, None
    else:
        x0, fun, pattern = pc.coordinates(y0), pc.rhs, pc.sparsity()
    jac = GroupedJacobian(system, fun, pattern)
    A = jac(x0, f0, q0, road0)

    def rhs_of(f=f0, q=q0, z=z0, zd=z0):
        return fun(0.0, x0, f, q, (z, zd)).copy()

    B = {}
    for key, size, step in (("f", nd, 1.0), ("q", ns, 1e-6), ("z", nc, 1e-6), ("zd", nc, 1e-5)):
        cols = np.zeros((n, size))
        for k in range(size):
            e = np.zeros(size)
            e[k] = step
            plus = rhs_of(**{key: e})
            minus = rhs_of(**{key: -e})
            cols[:, k] = (plus - minus) / (2 * step)
        B[key] = cols
    # state-only channels by central differences, every state
    h = jac.h
    Xp = x0 + np.diag(h)
    Xm = x0 - np.diag(h)

    def channels(X):
        return _state_channels(system, X) if pc is None else _state_channels(system, pc.state(X), X[:, system.pp])

    names, Vp = channels(Xp)
    _, Vm = channels(Xm)
    Cs = ((Vp - Vm) / (2 * h)[:, None]).T
    Cs[np.abs(Cs) < 1e-300] = 0.0
    ex = _Extra(system)
    C = sp.vstack([sp.csr_matrix(Cs), ex.Ey + ex.Edy @ A]).tocsr()
    C.eliminate_zeros()
    D = {}
    for key in B:
        top = np.zeros((len(names), B[key].shape[1]))
        extra = ex.Edy @ B[key]
        if key == "z":
            extra = extra + ex.Ez.toarray()
        elif key == "zd":
            extra = extra + ex.Ezd.toarray()
        D[key] = np.vstack([top, extra])
    from hisnet.results import unit_of

    units = [unit_of(k) for k in names] + ex.units
    G = _mass_gradient(system, x0, h, None if pc is None else pc.state)
    typical = system.layout.typical_array()
    return Linearisation(system, y0, A, B, C, D, names + ex.names, units, G, typical, pc)


def _mass_gradient(system, x0, h, state=None) -> FloatArray:
    """Gradient of the fluid mass of each closed circuit (kg per unit coordinate), central
    differences; ``state`` maps coordinates to the state (default: they are the state)."""
    _, closed, _ = system.fluid_circuits()
    G = np.zeros((len(closed), len(x0)))
    if not len(closed):
        return G
    state = state or (lambda x: x)
    for j in range(len(x0)):
        xp, xm = x0.copy(), x0.copy()
        xp[j] += h[j]
        xm[j] -= h[j]
        G[:, j] = (system.fluid_mass(state(xp))[closed] - system.fluid_mass(state(xm))[closed]) / (2 * h[j])
    return G


def _shifted_solve(J: sp.spmatrix, shift: complex, rhs, typical) -> FloatArray:
    """``x`` with ``(shift*I - J) x = rhs``, solved in states scaled by their typical sizes (the raw
    matrix mixes metres, radians and pascals: its condition number reaches 1e23 on the full car,
    1e6 once scaled)."""
    n = J.shape[0]
    Ts = sp.diags(typical)
    Ti = sp.diags(1.0 / typical)
    Js = (Ti @ J @ Ts).tocsc()
    xs = spla.splu((shift * sp.identity(n, format="csc") - Js).tocsc()).solve(
        (np.asarray(rhs).T / typical).T.astype(complex if np.iscomplexobj(rhs) or shift != 0 else float)
    )
    return (xs.T * typical).T


def linear_response(lin: Linearisation, inps: list[Input], frequencies_hz, method: str = "auto") -> np.ndarray:
    """``H`` (n_freq, n_out, n_in), complex, per unit input, at ``frequencies_hz`` (Hz, >= 0).

    ``method="lu"``: one sparse LU of ``j*omega*I - A`` per frequency (``scipy.sparse.linalg.splu``),
    all inputs at once. ``"modal"``: ``A = V diag(lambda) V^-1`` once, then every frequency is one
    diagonal scaling and one matrix product, some ten times faster; ``"auto"`` uses it when the
    modal answer agrees with the LU one to ``MODAL_CHECK`` at the lowest, middle and highest
    frequency (an ill-conditioned eigenvector basis fails the check and falls back to LU)."""
    freqs = np.asarray(frequencies_hz, dtype=float)
    if method not in ("auto", "lu", "modal"):
        raise ValueError(f"unknown method {method!r}: choose auto, lu or modal")
    zero = freqs == 0.0
    H = np.empty((len(freqs), lin.C.shape[0], len(inps)), dtype=complex)
    if zero.any():
        Bw = np.column_stack([lin.input_vectors(u, 0.0)[0].real for u in inps])
        Dw = np.column_stack([lin.input_vectors(u, 0.0)[1].real for u in inps])
        H[zero] = lin.C @ _static_solve(lin, Bw) + Dw
    fz = freqs[~zero]
    if not len(fz):
        return H
    if method == "lu":
        H[~zero] = _lu_response(lin, inps, fz)
        return H
    Hm = _modal_response(lin, inps, fz)
    if method == "auto":
        probe = np.unique([0, len(fz) // 2, len(fz) - 1])
        ref = _lu_response(lin, inps, fz[probe])
        err = np.max(np.abs(Hm[probe] - ref)) / max(float(np.max(np.abs(ref))), 1e-300)
        if not err <= MODAL_CHECK:
            Hm = _lu_response(lin, inps, fz)
    H[~zero] = Hm
    return H


#: largest relative difference between the modal and the LU response at the probe frequencies
MODAL_CHECK = 1e-6


def _scaled(lin):
    """``A``, ``C`` and the input columns in states scaled by their typical sizes ``T``:
    ``A_s = T^-1 A T``, ``C_s = C T``, ``B_s = T^-1 B`` (the same responses, a well-conditioned system)."""
    if lin._scaled is None:
        T = lin.typical
        As = (sp.diags(1.0 / T) @ lin.A @ sp.diags(T)).tocsc()
        Cs = (lin.C @ sp.diags(T)).tocsr()
        lin._scaled = (As, Cs)
    return lin._scaled


def _input_columns(lin, inps):
    """``b0, b1, d0, d1`` with ``b(omega) = b0 + j*omega*b1`` (scaled states), ``d`` likewise."""
    b0 = np.column_stack([lin.input_vectors(u, 0.0)[0] for u in inps])
    b1 = np.column_stack([lin.input_vectors(u, 1.0)[0] for u in inps]) - b0
    d0 = np.column_stack([lin.input_vectors(u, 0.0)[1] for u in inps])
    d1 = np.column_stack([lin.input_vectors(u, 1.0)[1] for u in inps]) - d0
    T = lin.typical[:, None]
    return b0 / T, (b1 / 1j) / T, d0, d1 / 1j


def _lu_response(lin, inps, freqs):
    As, Cs = _scaled(lin)
    eye = sp.identity(As.shape[0], format="csc", dtype=complex)
    b0, b1, d0, d1 = _input_columns(lin, inps)
    H = np.empty((len(freqs), Cs.shape[0], len(inps)), dtype=complex)
    for i, fhz in enumerate(freqs):
        jw = 2j * np.pi * fhz
        X = spla.splu(jw * eye - As, permc_spec="COLAMD").solve((b0 + jw * b1).astype(complex))
        H[i] = Cs @ X + d0 + jw * d1
    return H


def _modal_response(lin, inps, freqs):
    As, Cs = _scaled(lin)
    if lin._modal is None:
        lam, V = np.linalg.eig(As.toarray())
        lin._modal = (lam, V, Cs @ V)
        lin._poles = lam
    lam, V, CV = lin._modal
    jw = 2j * np.pi * np.asarray(freqs)
    b0, b1, d0, d1 = _input_columns(lin, inps)
    k = len(inps)
    W = np.linalg.solve(V, np.hstack([b0, b1]).astype(complex))
    W0, W1 = W[:, :k], W[:, k:]
    G = (W0[None] + jw[:, None, None] * W1[None]) / (jw[:, None, None] - lam[None, :, None])  # (nf, n, k)
    n = len(lam)
    out = CV @ G.transpose(1, 0, 2).reshape(n, -1)  # (n_out, nf*k)
    H = out.reshape(CV.shape[0], len(freqs), k).transpose(1, 0, 2)
    return H + d0[None] + jw[:, None, None] * d1[None]


def _static_solve(lin: Linearisation, Bw: FloatArray) -> FloatArray:
    """``x`` with ``A x = -B`` and the closed circuits' fluid masses unchanged (``G x = 0``), in
    scaled states."""
    T = lin.typical
    As, _ = _scaled(lin)
    G = lin.mass_gradient * T[None, :]
    k = G.shape[0]
    rhs = -Bw / T[:, None]
    if k == 0:
        return spla.splu(As).solve(rhs) * T[:, None]
    scale = np.max(np.abs(As.data)) / max(np.max(np.abs(G)), 1e-300)
    Gs = sp.csr_matrix(G * scale)
    K = sp.bmat([[As, Gs.T], [Gs, None]], format="csc")
    x = spla.splu(K).solve(np.vstack([rhs, np.zeros((k, Bw.shape[1]))]))[: As.shape[0]]
    return x * T[:, None]


# -- peaks -----------------------------------------------------------------------------------------
@dataclass
class Peak:
    """A resonance of one response: its frequency (Hz), height (per unit input) and damping."""

    frequency_hz: float
    magnitude: float
    half_power_damping_ratio: float | None  # (f2 - f1)/(2 f), None when a half-power point is off the sweep
    pole_frequency_hz: float | None = None  # the nearest pole of the linearisation, |lambda|/(2 pi)
    pole_damping_ratio: float | None = None

    def as_dict(self) -> dict:
        return dict(self.__dict__)


def find_peaks(freqs, H, lin: Linearisation | None = None, rel_height: float = 1e-3) -> list[Peak]:
    """Local maxima of ``|H|`` over ``freqs`` (Hz) at least ``rel_height`` of the largest, highest first."""
    f = np.asarray(freqs, dtype=float)
    mag = np.abs(np.asarray(H))
    out = []
    if len(f) < 3:
        return out
    if not np.isfinite(mag).any():
        return out
    top = float(np.nanmax(mag))
    for i in range(1, len(f) - 1):
        if not (mag[i] > mag[i - 1] and mag[i] >= mag[i + 1]) or mag[i] < rel_height * top or f[i - 1] <= 0:
            continue
        # parabola through the three points in log-log co-ordinates
        x = np.log(f[i - 1 : i + 2])
        yv = np.log(mag[i - 1 : i + 2])
        a, b, c = np.polyfit(x, yv, 2)
        if a < 0:
            xp = -b / (2 * a)
            fp, mp = float(np.exp(xp)), float(np.exp(c - b * b / (4 * a)))
        else:
            fp, mp = float(f[i]), float(mag[i])
        half = mp / math.sqrt(2.0)
        lo = _crossing(f[: i + 1][::-1], mag[: i + 1][::-1], half)
        hi = _crossing(f[i:], mag[i:], half)
        zeta = (hi - lo) / (2 * fp) if lo is not None and hi is not None else None
        pk = Peak(fp, mp, zeta)
        if lin is not None:
            lam = lin.poles()
            lam = lam[lam.imag > 0]
            if len(lam):
                j = int(np.argmin(np.abs(lam - 2j * np.pi * fp)))
                pk.pole_frequency_hz = float(abs(lam[j]) / (2 * np.pi))
                pk.pole_damping_ratio = float(-lam[j].real / abs(lam[j]))
        out.append(pk)
    return sorted(out, key=lambda p: -p.magnitude)


def _crossing(f, mag, level) -> float | None:
    """The first frequency along ``f`` where ``mag`` falls to ``level`` (linear interpolation)."""
    bad = np.nonzero(~np.isfinite(mag))[0]
    below = np.nonzero(mag <= level)[0]
    if len(bad):
        below = below[below < bad[0]]  # a gap in the response ends the search
    if not len(below):
        return None
    k = int(below[0])
    if k == 0:
        return float(f[0])
    m0, m1 = mag[k - 1], mag[k]
    return float(f[k - 1] + (level - m0) * (f[k] - f[k - 1]) / (m1 - m0))


# -- harmonic balance ------------------------------------------------------------------------------
#: Newton steps are halved at most this many times looking for a lower residual (then Levenberg-Marquardt)
LINE_SEARCH_CUTS = 8
#: Levenberg-Marquardt dampings tried (each ten times the last) before a step counts as failed
LM_TRIES = 6
#: Newton iterations allowed to each step of the amplitude continuation
CONTINUATION_ITERATIONS = 12
#: the shortest amplitude step of the continuation, as a fraction of the amplitude sought
CONTINUATION_MIN_STEP = 1e-3
#: the truncation check: the largest relative change of an output's fundamental (complex) between
#: two successive orders of the harmonic balance that accepts the lower one
TRUNCATION_TOL = 0.02
#: harmonics added at each order of the truncation check (3, 5, 7, 9: odd orders, the ones a
#: symmetric nonlinearity drives)
TRUNCATION_STEP = 2
#: the highest order the truncation check escalates to (at least one order above the one asked for)
TRUNCATION_MAX_HARMONICS = 9
#: an output's fundamental below this fraction of the motion's size (the largest state's fundamental
#: in typical sizes, mapped through the output's row) has its change measured against that size:
#: an output the input barely drives (bounce under a roll moment) has no relative change to measure
TRUNCATION_NEGLIGIBLE = 1e-3


@dataclass
class TruncationCheck:
    """What the truncation check of one frequency did: the orders solved (``orders[0]`` the one
    asked for), the Newton iterations of each, the relative change of the outputs' fundamental
    between each order and the one before (``changes[k]`` between ``orders[k]`` and
    ``orders[k+1]``), and the outcome: ``accepted`` the order whose answer is reported (the lower
    of the two that agree) or None, with ``failure`` "newton" (an order's Newton iterations and
    amplitude continuation failed) or "truncation" (no two successive orders agree up to
    :data:`TRUNCATION_MAX_HARMONICS`)."""

    orders: list[int] = field(default_factory=list)
    iterations: list[int] = field(default_factory=list)
    changes: list[float] = field(default_factory=list)
    fundamentals: list = field(default_factory=list)  # the outputs' fundamentals of each order solved
    accepted: int | None = None
    failure: str = ""

    @property
    def error(self) -> float:
        """The estimated truncation error of the answer: the last change measured (NaN if none)."""
        return self.changes[-1] if self.changes else math.nan


@dataclass
class _HBState:
    mean: FloatArray  # Y_0 (n,)
    harm: FloatArray  # Y_h (harmonics, n) complex


class HarmonicBalance:
    """The periodic response of ``system`` to ``U cos(omega t)`` of one input (module docstring)."""

    def __init__(self, lin: Linearisation, inp: Input, harmonics: int = 1, samples: int | None = None):
        if lin.coordinates is not None:  # the harmonics are of the state itself
            lin = linearise(lin.system, lin.y0, pressure_coordinates=False)
        self.lin = lin
        self.system = system = lin.system
        self.inp = inp
        self.H = int(harmonics)
        self.M = samples or max(16, 8 * self.H)
        self._samples_given = samples is not None
        self.theta = 2 * np.pi * np.arange(self.M) / self.M
        self.rhs = _fast_rhs(system)
        self.jac = GroupedJacobian(system, self.rhs)
        self.scale = system.layout.typical_array()
        _, self.closed, _ = system.fluid_circuits()
        self.m0 = system.fluid_mass(lin.y0)[self.closed]
        self.extra = _Extra(system)
        self._orders: dict[int, HarmonicBalance] = {self.H: self}

    def order(self, harmonics: int) -> HarmonicBalance:
        """The same problem with ``harmonics`` harmonics (the samples raised in proportion), made once."""
        hb = self._orders.get(harmonics)
        if hb is None:
            samples = -(-self.M * harmonics // self.H) if self._samples_given else None
            hb = HarmonicBalance(self.lin, self.inp, harmonics, samples)
            hb._orders = self._orders
            self._orders[harmonics] = hb
        return hb

    def padded(self, st: _HBState) -> _HBState:
        """``st`` (any order) as a state of this order: harmonics above the old order zero, those
        above this one dropped."""
        harm = np.zeros((self.H, st.harm.shape[1]), dtype=complex)
        k = min(self.H, st.harm.shape[0])
        harm[:k] = st.harm[:k]
        return _HBState(st.mean.copy(), harm)

    def _output_floor(self, st: _HBState, U, w, names) -> FloatArray:
        """Per output (per unit input), the size below which its fundamental is negligible: the
        motion's largest state fundamental in typical sizes, mapped through the output's row of
        ``C`` in absolute values, plus its feed-through, times :data:`TRUNCATION_NEGLIGIBLE`."""
        T = self.scale
        a = float(np.max(np.abs(st.harm[0]) / T)) / U
        idx = [self.lin.outputs.index(nm) for nm in names]
        C = abs(self.lin.C[idx])
        d = np.abs(self.lin.input_vectors(self.inp, w)[1][idx])
        return TRUNCATION_NEGLIGIBLE * (np.asarray(C @ T).ravel() * a + d)

    def solve_checked(self, U, w, names, start: _HBState | None = None):
        """:meth:`solve_continued` at this order, then the truncation check (module docstring):
        the same point solved with :data:`TRUNCATION_STEP` more harmonics, warm-started from the
        answer padded with zero harmonics, and the fundamentals of ``names`` compared; while they
        differ by more than :data:`TRUNCATION_TOL` the order is raised again, up to
        :data:`TRUNCATION_MAX_HARMONICS`. Returns ``(state at this order, outputs, check)``:
        ``outputs`` the fundamentals (per unit input) of the accepted order, NaN when there is none
        (``check.failure`` says why), and ``state`` this order's own answer (the next frequency's
        first guess) or its last iterate."""
        chk = TruncationCheck()
        st, ok, it = self.solve_continued(U, w, start)
        chk.orders.append(self.H)
        chk.iterations.append(it)
        nan = np.full(len(names), np.nan, dtype=complex)
        if not ok:
            chk.failure = "newton"
            return st, nan, chk
        top = max(TRUNCATION_MAX_HARMONICS, self.H + TRUNCATION_STEP)
        hb, cur = self, st
        out = self.outputs(st, U, w, names)
        chk.fundamentals.append(out)
        floor = self._output_floor(st, U, w, names)
        while True:
            h_next = hb.H + TRUNCATION_STEP
            if h_next > top:
                chk.failure = "truncation"
                return st, nan, chk
            nxt = self.order(h_next)
            # warm start: this order's answer with zero harmonics above it (amplitude continuation
            # at the new order from there when Newton alone does not converge)
            cur2, ok2, it2 = nxt.solve_continued(U, w, nxt.padded(cur))
            chk.orders.append(h_next)
            chk.iterations.append(it2)
            if not ok2:
                chk.failure = "newton"
                return st, nan, chk
            out2 = nxt.outputs(cur2, U, w, names)
            chk.fundamentals.append(out2)
            ref = np.maximum(np.maximum(np.abs(out2), np.abs(out)), floor)
            change = float(np.max(np.abs(out2 - out) / ref))
            chk.changes.append(change)
            if change <= TRUNCATION_TOL:
                chk.accepted = hb.H
                return st, out, chk
            hb, cur, out = nxt, cur2, out2

    def _samples(self, st: _HBState, U, w):
        E = np.exp(1j * np.outer(np.arange(1, self.H + 1), self.theta))  # (H, M)
        Y = self.lin.y0 + st.mean + np.real(E.T @ st.harm)  # (M, n)
        c = np.cos(self.theta) * U
        inp = self.inp
        road = np.asarray(inp.road)
        ZR = np.real(np.outer(np.exp(1j * self.theta), road)) * U
        ZRD = np.real(np.outer(1j * w * np.exp(1j * self.theta), road)) * U
        F = np.outer(c, inp.f_ext)
        Q = np.outer(c, inp.q_src)
        return Y, F, Q, ZR, ZRD

    def residual(self, st: _HBState, U, w):
        Y, F, Q, ZR, ZRD = self._samples(st, U, w)
        DY = np.array([self.rhs(0.0, Y[k], F[k], Q[k], (ZR[k], ZRD[k])) for k in range(self.M)])
        coef = np.fft.fft(DY, axis=0) / self.M  # coef[h] = (1/M) sum DY_k e^{-j h theta_k}
        R0 = coef[0].real
        Rh = np.array([1j * h * w * st.harm[h - 1] - 2 * coef[h] for h in range(1, self.H + 1)])
        mass = np.mean([self.system.fluid_mass(Y[k])[self.closed] for k in range(self.M)], axis=0) - self.m0
        return R0, Rh, mass, (Y, F, Q, ZR, ZRD, DY)

    def _norm(self, R0, Rh, w):
        ref = max(w, 1.0)
        return float(max(np.max(np.abs(R0) / self.scale), np.max(np.abs(Rh) / self.scale))) / ref

    def _merit(self, R0, Rh, mres) -> float:
        """``||r||^2`` of the residual in the scaled form the Newton step solves (the mean's rows,
        every harmonic and its conjugate, the fluid masses relative to their initial values): the
        Newton step is a descent direction of it, which the line search needs."""
        T = self.scale
        m = mres / np.maximum(np.abs(self.m0), 1e-300) if len(mres) else mres
        return float(np.sum((R0 / T) ** 2) + 0.5 * np.sum(np.abs(Rh / T) ** 2) + np.sum(m**2) * 1e12)

    def solve(self, U, w, start: _HBState | None = None, tol=1e-5, max_iter=40) -> tuple[_HBState, bool, int]:
        """Newton iterations from ``start`` (default the linear response); returns (state, converged,
        iterations). Converged: a full Newton step, in states scaled by their typical sizes, below
        ``tol`` times the fundamental (the residual itself is dominated by the stiff spool rows,
        where a tiny error in the lift gives a large acceleration, so the step is the measure).

        Globalised: each step is cut back (halved) until the squared residual norm of
        :meth:`_merit` falls by the Armijo fraction; where the Newton matrix is singular, or the
        Newton direction finds no decrease, a Levenberg-Marquardt step (:meth:`_lm_step`, the
        regularised least-squares step of the same linearisation) takes its place. No decrease by
        either is a failure (the caller shortens its continuation step)."""
        n = self.system.n_states
        T = self.scale
        if start is None:
            start = self.linear_start(U, w)
        st = _HBState(start.mean.copy(), start.harm.copy())
        R0, Rh, mres, smp = self.residual(st, U, w)
        phi = self._merit(R0, Rh, mres)
        self.trace = [phi]  # the merit after each iteration (diagnostics)
        if not np.isfinite(phi):
            return st, False, 0
        mu = None
        for it in range(max_iter):
            size = max(float(np.max(np.abs(st.harm[0]) / T)), 1e-300)
            K, r = self._newton_matrix(smp, R0, Rh, mres, w)
            accepted = None
            try:
                d0, dh = self._unpack(spla.splu(K).solve(-r), n)
            except RuntimeError:  # SuperLU: a singular Newton matrix; the least-squares step below
                d0 = None
            if d0 is not None and np.all(np.isfinite(d0)) and np.all(np.isfinite(dh)):
                step = 1.0
                for _ in range(LINE_SEARCH_CUTS):
                    trial = _HBState(st.mean + step * d0, st.harm + step * dh)
                    R0t, Rht, mt, smpt = self.residual(trial, U, w)
                    pt = self._merit(R0t, Rht, mt)
                    if np.isfinite(pt) and pt <= (1.0 - 1e-4 * step) * phi:
                        accepted = (trial, R0t, Rht, mt, smpt, pt, step, d0, dh)
                        break
                    step *= 0.5
            if accepted is None:  # Levenberg-Marquardt: raise the damping until the residual falls
                mu = 1e-3 if mu is None else mu
                for _ in range(LM_TRIES):
                    try:
                        d0, dh = self._unpack(self._lm_step(K, r, mu), n)
                    except RuntimeError:
                        mu *= 10.0
                        continue
                    trial = _HBState(st.mean + d0, st.harm + dh)
                    R0t, Rht, mt, smpt = self.residual(trial, U, w)
                    pt = self._merit(R0t, Rht, mt)
                    if np.isfinite(pt) and pt < phi:
                        accepted = (trial, R0t, Rht, mt, smpt, pt, 0.0, d0, dh)
                        mu = max(mu / 10.0, 1e-6)
                        break
                    mu *= 10.0
            if accepted is None:
                return st, False, it + 1
            st, R0, Rh, mres, smp, phi, step, d0, dh = accepted
            self.trace.append(phi)
            change = max(float(np.max(np.abs(dh) / T)), float(np.max(np.abs(d0) / T)))
            if step == 1.0 and change <= tol * size:
                return st, True, it + 1
        return st, False, max_iter

    def linear_start(self, U, w) -> _HBState:
        """The linear response at rest scaled to ``U``: the first guess of the harmonic balance."""
        n = self.system.n_states
        b, _ = self.lin.input_vectors(self.inp, w)
        harm = np.zeros((self.H, n), dtype=complex)
        harm[0] = _shifted_solve(self.lin.A, 1j * w, b * U, self.scale)
        return _HBState(np.zeros(n), harm)

    def solve_continued(self, U, w, start: _HBState | None = None, steps: int = 5, start_amplitude=None):
        """:meth:`solve` from ``start`` (a solution at ``start_amplitude``, default ``U``: e.g. the
        previous frequency's), and when that fails, continuation in the amplitude: from the
        starting solution, or from rest (the linear response is the answer as the amplitude goes
        to zero), in steps first ``U/2**steps`` long, each predicted from the last two solutions
        (secant in the amplitude) and solved by :meth:`solve` with few iterations; a step that
        fails is halved, one that converges quickly is lengthened by half. Returns (state,
        converged, Newton iterations over every attempt)."""
        total = 0
        if start is not None:
            Us = U if start_amplitude is None else start_amplitude
            guess = start if Us == U else _HBState(start.mean * (U / Us) ** 2, start.harm * (U / Us))
            st, ok, it = self.solve(U, w, guess)
            total += it
            if ok:
                return st, ok, total
        else:  # straight from the linear response: enough at small amplitude, and given few iterations
            st, ok, it = self.solve(U, w, None, max_iter=CONTINUATION_ITERATIONS)
            total += it
            if ok:
                return st, ok, total
        # continuation from rest: (amplitude, solution) of the last two points on the path
        path: list[tuple[float, _HBState]] = [(0.0, _HBState(np.zeros_like(st.mean), np.zeros_like(st.harm)))]
        dU = U / 2**steps
        while path[-1][0] < U:
            Ua, sa = path[-1]
            Ub = min(U, Ua + dU)
            if Ub - Ua < U * CONTINUATION_MIN_STEP:
                return sa, False, total
            if len(path) == 1:
                guess = self.linear_start(Ub, w)
            else:
                Up, sp_ = path[-2]
                c = (Ub - Ua) / (Ua - Up)  # secant predictor
                guess = _HBState(sa.mean + c * (sa.mean - sp_.mean), sa.harm + c * (sa.harm - sp_.harm))
            st, ok, it = self.solve(Ub, w, guess, max_iter=CONTINUATION_ITERATIONS)
            total += it
            if ok:
                path = [path[-1], (Ub, st)]
                if it <= CONTINUATION_ITERATIONS // 2:
                    dU *= 1.5
            else:
                dU *= 0.5
        return path[-1][1], True, total

    def _newton_matrix(self, smp, R0, Rh, mres, w):
        """The Newton matrix of every harmonic at once and the residual it solves, in scaled
        states. With ``y = y0 + sum_h c_h exp(j h theta)`` (``c_0`` the mean, ``c_h = Y_h/2``,
        ``c_-h`` its conjugate) the residuals ``r_h = j h omega c_h - F_h`` have the derivatives
        ``dr_h/dc_l = j h omega delta_hl - J_(h-l)`` with ``J_m = (1/M) sum_k J(y_k) exp(-j m
        theta_k)``: the phase-averaged Jacobian and its harmonics, which couple the harmonics (and a
        harmonic to its conjugate). The mean's rows are bordered by the closed circuits' fluid-mass
        constraint (the mean of a closed circuit's mass is its initial mass: without the border its
        direction is an exact zero eigenvalue)."""
        Y, F, Q, ZR, ZRD, _ = smp
        H, M, T = self.H, self.M, self.scale
        p = self.jac.pattern
        data = np.array([self.jac.data(Y[m], F[m], Q[m], (ZR[m], ZRD[m]), central=False) for m in range(M)])
        rows = p.indices
        cols = np.repeat(np.arange(p.shape[1]), np.diff(p.indptr))
        data = data * (T[cols] / T[rows])[None, :]
        phase = np.exp(-1j * np.outer(np.arange(-2 * H, 2 * H + 1), self.theta))  # (4H+1, M)
        Jm = phase @ data / M  # row m + 2H: J_m, in the pattern's data order
        n = len(T)
        eye = sp.identity(n, format="csc")
        blocks = [[None] * (2 * H + 1) for _ in range(2 * H + 1)]
        for i, h in enumerate(range(-H, H + 1)):
            for k, l in enumerate(range(-H, H + 1)):
                J = sp.csc_matrix((-Jm[h - l + 2 * H], p.indices, p.indptr), shape=p.shape)
                blocks[i][k] = J + (1j * h * w) * eye if h == l else J
        r = {0: -R0 / T}
        for h in range(1, H + 1):
            r[h] = Rh[h - 1] / 2 / T
            r[-h] = np.conj(r[h])
        res = np.concatenate([r[h] for h in range(-H, H + 1)])
        G = self.lin.mass_gradient * T[None, :]
        k = G.shape[0]
        K = sp.bmat(blocks, format="csc")
        if k:
            scale = float(np.max(np.abs(K.data))) / max(float(np.max(np.abs(G))), 1e-300)
            Gb = sp.lil_matrix((k, (2 * H + 1) * n))
            Gb[:, H * n : (H + 1) * n] = G * scale
            Gb = Gb.tocsr()
            K = sp.bmat([[K, Gb.T], [Gb, None]], format="csc")
            res = np.concatenate([res, mres * scale])
        return K.astype(complex).tocsc(), res.astype(complex)

    def _unpack(self, dc, n):
        H, T = self.H, self.scale
        dc = dc[: (2 * H + 1) * n].reshape(2 * H + 1, n)
        d0 = dc[H].real * T
        dh = np.array([2 * dc[H + h] * T for h in range(1, H + 1)])
        return d0, dh

    def _lm_step(self, K, r, mu):
        """The Levenberg-Marquardt step ``(K^H K + mu*diag(K^H K)) d = -K^H r``: a regularised
        least-squares step that exists where ``K`` is singular and shortens towards steepest
        descent as ``mu`` grows."""
        KH = K.conj().T.tocsc()
        N = (KH @ K).tocsc()
        dg = np.abs(N.diagonal())
        dg = np.where(dg > 0, dg, max(float(dg.max()), 1.0))
        return spla.splu((N + sp.diags(mu * dg)).tocsc()).solve(-(KH @ r))

    def _newton_step(self, smp, R0, Rh, mres, w):
        """The (undamped) Newton step ``(d_mean, d_harmonics)`` of :meth:`_newton_matrix`."""
        K, r = self._newton_matrix(smp, R0, Rh, mres, w)
        return self._unpack(spla.splu(K).solve(-r), self.system.n_states)

    def outputs(self, st: _HBState, U, w, names: list[str]) -> FloatArray:
        """The fundamental of each output (complex) over ``U``."""
        Y, F, Q, ZR, ZRD = self._samples(st, U, w)
        DY = np.array([self.rhs(0.0, Y[k], F[k], Q[k], (ZR[k], ZRD[k])) for k in range(self.M)])
        V = output_samples(self.system, Y, DY, ZR, ZRD, self.extra)
        allnames = self.lin.outputs
        idx = [allnames.index(nm) for nm in names]
        coef = np.fft.fft(V[:, idx], axis=0) / self.M
        return 2 * coef[1] / U


def output_samples(system, Y, DY, ZR, ZRD, extra: _Extra | None = None) -> FloatArray:
    """Every output (the order of :attr:`Linearisation.outputs`) at rows of states ``Y``, their
    rates ``DY`` and road inputs ``ZR`` (m), ``ZRD`` (m/s)."""
    ex = extra or _Extra(system)
    _, V = _state_channels(system, Y)
    return np.hstack([V, ex.values(Y, DY, ZR, ZRD)])


# -- the response object ---------------------------------------------------------------------------
@dataclass
class FrequencyResponse:
    """Responses of ``outputs`` to one input over ``frequencies_hz``, per unit input (SI)."""

    circuit: str
    input: str
    input_unit: str
    outputs: list[str]
    units: list[str]
    frequencies_hz: FloatArray
    H: FloatArray  # (n_freq, n_out) complex
    amplitude: float | None = None  # None: the linearisation at rest
    converged: FloatArray | None = None  # per frequency, harmonic balance only (H is NaN where False)
    iterations: FloatArray | None = None  # per frequency, harmonic balance only: Newton iterations, every attempt
    harmonics: FloatArray | None = None  # per frequency, harmonic balance only: the order accepted (0: none)
    truncation_error: FloatArray | None = None  # per frequency: the change to the next order (NaN: none)
    failure: list | None = None  # per frequency, harmonic balance only: "", "newton" or "truncation"
    #: per frequency, with an amplitude: which method answered ("harmonic_balance", "time_domain", "": none)
    method: list | None = None
    periods: FloatArray | None = None  # per frequency: periods integrated by the time-domain method (0: none)
    periodic_change: FloatArray | None = None  # per frequency: its last period-to-period change (NaN: none)
    peaks: dict = field(default_factory=dict)

    @property
    def basis(self) -> str:
        if self.amplitude is None:
            return "linearisation at static equilibrium (small amplitude)"
        used = sorted({m for m in (self.method or ["harmonic_balance"]) if m})
        how = " and ".join(m.replace("_", " ") for m in used) or "harmonic balance"
        return f"{how} at an input amplitude of {self.amplitude:g} {self.input_unit}"

    def response(self, output: str) -> FloatArray:
        return self.H[:, self.outputs.index(output)]

    def magnitude(self, output: str) -> FloatArray:
        return np.abs(self.response(output))

    def phase_deg(self, output: str) -> FloatArray:
        """Phase in degrees, unwrapped over each run of frequencies with an answer."""
        ph = np.angle(self.response(output))
        ok = np.isfinite(ph)
        out = np.full(len(ph), np.nan)
        if ok.any():
            out[ok] = np.degrees(np.unwrap(ph[ok]))
        return out

    def unit_of(self, output: str) -> str:
        return f"{self.units[self.outputs.index(output)]}/({self.input_unit})"

    def as_dict(self) -> dict:
        return {
            "circuit": self.circuit,
            "input": self.input,
            "input_unit": self.input_unit,
            "amplitude": self.amplitude,
            "basis": self.basis,
            "frequencies_hz": [float(f) for f in self.frequencies_hz],
            "converged": None if self.converged is None else [bool(c) for c in self.converged],
            "newton_iterations": None if self.iterations is None else [int(k) for k in self.iterations],
            "harmonics": None if self.harmonics is None else [int(k) for k in self.harmonics],
            "truncation_error": None if self.truncation_error is None else [_num(v) for v in self.truncation_error],
            "failure": None if self.failure is None else [str(r) for r in self.failure],
            "method": None if self.method is None else [str(m) for m in self.method],
            "periods": None if self.periods is None else [int(k) for k in self.periods],
            "periodic_change": None if self.periodic_change is None else [_num(v) for v in self.periodic_change],
            "outputs": {
                name: {
                    "unit": self.unit_of(name),
                    "magnitude": [_num(v) for v in self.magnitude(name)],
                    "phase_deg": [_num(v) for v in np.degrees(np.angle(self.response(name)))],
                    "peaks": [p.as_dict() for p in self.peaks.get(name, [])],
                }
                for name in self.outputs
            },
        }

    def to_json(self, path=None) -> str:
        text = json.dumps(self.as_dict(), indent=2)
        if path is not None:
            with open(path, "w") as fh:
                fh.write(text)
        return text

    def to_csv(self, path) -> None:
        """``frequency [Hz]``, then ``|name| [unit]`` and ``phase(name) [deg]`` per output (and, for
        the harmonic balance, ``harmonics``, ``truncation error [-]`` and ``failure`` per
        frequency); written whole or not at all (:func:`hisnet.results.replaced`)."""
        import csv

        from hisnet.results import replaced

        with replaced(path) as tmp, open(tmp, "w", newline="") as fh:
            w = csv.writer(fh)
            head = ["frequency [Hz]"]
            for name in self.outputs:
                head += [f"|{name}| [{self.unit_of(name)}]", f"phase({name}) [deg]"]
            hb = self.harmonics is not None
            if hb:
                head += ["harmonics", "truncation error [-]", "failure", "method", "periods"]
            w.writerow(head)
            cols = [self.frequencies_hz]
            for name in self.outputs:
                cols += [self.magnitude(name), self.phase_deg(name)]
            for i, row in enumerate(np.column_stack(cols)):
                cells = [f"{v:.9g}" for v in row]
                if hb:
                    cells += [str(int(self.harmonics[i])), f"{self.truncation_error[i]:.3g}", self.failure[i]]
                    cells += [self.method[i] if self.method else "", str(int(self.periods[i])) if self.method else "0"]
                w.writerow(cells)


def _num(v) -> float | None:
    """A float for JSON, None for a frequency without an answer."""
    return float(v) if np.isfinite(v) else None


#: the most frequencies of one response, and the highest frequency (Hz): far above any mode of a
#: vehicle, and a grid that is computed in seconds, not one that exhausts the memory
MAX_FREQUENCIES = 100_000
MAX_FREQUENCY_HZ = 1e6
#: the most harmonics of the harmonic balance (its Newton system grows with their square)
MAX_HARMONICS = 50
#: the ways to the amplitude-dependent response (:func:`frequency_response`)
AMPLITUDE_METHODS = ("auto", "harmonic_balance", "time_domain")


def frequency_grid(start: float = 0.1, stop: float = 30.0, n: int = 400) -> FloatArray:
    """``n`` log-spaced frequencies from ``start`` to ``stop`` (Hz): finite, ``0 < start < stop <=``
    :data:`MAX_FREQUENCY_HZ` and ``2 <= n <=`` :data:`MAX_FREQUENCIES`, or a ValueError saying which."""
    if not (math.isfinite(start) and math.isfinite(stop) and 0 < start < stop):
        raise ValueError(f"frequencies need finite 0 < START < STOP, got {start:g} and {stop:g} Hz")
    if stop > MAX_FREQUENCY_HZ:
        raise ValueError(f"frequencies up to {MAX_FREQUENCY_HZ:g} Hz, got STOP {stop:g} Hz")
    if not 2 <= n <= MAX_FREQUENCIES:
        raise ValueError(f"N must be 2 to {MAX_FREQUENCIES} frequencies, got {n}")
    return np.geomspace(start, stop, int(n))


def frequency_response(
    system,
    input: str = "roll_moment",
    outputs=None,
    frequencies=None,
    amplitude: float | None = None,
    harmonics: int = 3,
    lin: Linearisation | None = None,
    method: str = "auto",
) -> FrequencyResponse:
    """Response of ``outputs`` (names or patterns; default the body's displacements) to ``input``
    (a name of :func:`inputs`) at ``frequencies`` (Hz; default 400 from 0.1 to 30 Hz).

    ``amplitude`` None: the linear response at static equilibrium. A number (SI units of the input,
    e.g. 20e3 for 20 kN*m): the harmonic-balance response at that input amplitude, with
    ``harmonics`` harmonics or more (the truncation check, :meth:`HarmonicBalance.solve_checked`),
    per unit input (the fundamental over the amplitude).

    ``method`` (with ``amplitude``): ``harmonic_balance``; ``time_domain``, the periodic steady
    state by integration (:func:`periodic_response`) at every frequency; ``auto`` (the default),
    the harmonic balance, and the integration at each frequency where the balance has no answer.
    ``FrequencyResponse.method`` says per frequency which one answered.
    """
    inps = inputs(system)
    if input not in inps:
        import difflib

        close = difflib.get_close_matches(input, list(inps), n=3)
        raise KeyError(
            f"no input {input!r}; " + (f"did you mean {', '.join(close)}?" if close else f"inputs: {', '.join(inps)}")
        )
    inp = inps[input]
    if outputs is None:
        outputs = [n for n in ("body.bounce", "body.roll", "body.pitch") if n in system.mech.dof_names]
    names = select_outputs(system, [outputs] if isinstance(outputs, str) else outputs)
    freqs = frequency_grid() if frequencies is None else np.asarray(frequencies, dtype=float)
    lin = lin or linearise(system, pressure_coordinates=amplitude is None)
    idx = [lin.outputs.index(nm) for nm in names]
    units = [lin.units[i] for i in idx]
    converged = None
    if amplitude is None:
        H = linear_response(lin, [inp], freqs)[:, idx, 0]
        iterations = None
    else:
        if not (amplitude > 0 and math.isfinite(amplitude)):
            raise ValueError(f"the amplitude must be positive and finite, got {amplitude}")
        most = MAX_HARMONICS - TRUNCATION_STEP  # the truncation check solves each point with more
        if not 1 <= harmonics <= most:
            raise ValueError(
                f"the harmonic balance takes 1 to {most} harmonics ({MAX_HARMONICS} less the "
                f"{TRUNCATION_STEP} more its truncation check adds), got {harmonics}"
            )
        if method not in AMPLITUDE_METHODS:
            raise ValueError(f"unknown method {method!r}; choose one of {', '.join(AMPLITUDE_METHODS)}")
        hb = HarmonicBalance(lin, inp, harmonics)
        H = np.full((len(freqs), len(names)), np.nan, dtype=complex)
        answered_by = [""] * len(freqs)
        periods = np.zeros(len(freqs), dtype=int)
        periodic_change = np.full(len(freqs), np.nan)
        converged = np.zeros(len(freqs), dtype=bool)
        iterations = np.zeros(len(freqs), dtype=int)
        orders = np.zeros(len(freqs), dtype=int)
        trunc = np.full(len(freqs), np.nan)
        failure = [""] * len(freqs)
        st, st_ok = None, False
        for i, fhz in enumerate(freqs):
            w = 2 * np.pi * fhz
            if w <= 0:
                raise ValueError("the harmonic balance needs frequencies above zero")
            # continuation along the grid: the previous frequency's answer (at the order asked for)
            # is the first guess
            if method != "time_domain":
                guess = st if st_ok else None
                st, H[i], chk = hb.solve_checked(amplitude, w, names, guess)
                st_ok = not (chk.failure == "newton" and len(chk.orders) == 1)  # the order asked for converged
                # a frequency without a periodic answer, or whose answer changes with the
                # truncation, has no harmonic-balance response (H is NaN there)
                converged[i] = chk.accepted is not None
                iterations[i] = sum(chk.iterations)
                orders[i] = chk.accepted or 0
                trunc[i] = chk.error
                failure[i] = chk.failure
                if converged[i]:
                    answered_by[i] = "harmonic_balance"
            if not converged[i] and method != "harmonic_balance":
                ans = periodic_response(system, inp, amplitude, fhz, names)
                periods[i], periodic_change[i] = ans.periods, ans.change
                if ans.periodic:
                    H[i], converged[i], answered_by[i] = ans.H, True, "time_domain"
                else:
                    failure[i] = (failure[i] + "; " if failure[i] else "") + ans.failure
    fr = FrequencyResponse(system.circuit.name, input, inp.unit, names, units, freqs, H, amplitude, converged)
    fr.iterations = iterations
    if amplitude is not None:
        fr.harmonics, fr.truncation_error, fr.failure = orders, trunc, failure
        fr.method, fr.periods, fr.periodic_change = answered_by, periods, periodic_change
    for k, nm in enumerate(names):
        fr.peaks[nm] = find_peaks(freqs, H[:, k], lin if amplitude is None else None)
        if amplitude is None:
            for pk in fr.peaks[nm]:
                _dominant_pole(lin, inp, idx[k], pk)
    return fr


def _dominant_pole(lin: Linearisation, inp: Input, row: int, pk: Peak) -> None:
    """Set the peak's pole to the one whose modal term ``(C v_i)(w_i b)/(j*omega - lambda_i)``,
    with its conjugate, is the largest in this response at the peak's frequency (the nearest
    pole in the complex plane can belong to another mode that this output barely sees)."""
    if lin._modal is None:
        _modal_response(lin, [inp], [pk.frequency_hz])
    lam, V, CV = lin._modal
    b0, b1, _, _ = _input_columns(lin, [inp])
    jw = 2j * np.pi * pk.frequency_hz
    w = np.linalg.solve(V, (b0 + jw * b1)[:, 0].astype(complex))
    term = np.abs(CV[row] * w / (jw - lam))
    upper = lam.imag > 0
    if not upper.any():
        return
    # a pole's share: its own term and its conjugate's (the term of the pole mirrored below the axis)
    share = np.zeros(len(lam))
    for i in np.nonzero(upper)[0]:
        j = int(np.argmin(np.abs(lam - np.conj(lam[i]))))
        share[i] = term[i] + term[j]
    i = int(np.argmax(share))
    pk.pole_frequency_hz = float(abs(lam[i]) / (2 * np.pi))
    pk.pole_damping_ratio = float(-lam[i].real / abs(lam[i]))


# -- periodic steady state by integration -----------------------------------------------------------
#: samples per period of the periodic steady state found by integration (enough for the
#: fundamental of a response whose harmonics decay: the projection is exact to aliasing of order 63)
PERIODIC_SAMPLES = 64
#: the integrated response counts as periodic when the free motion left by the start, estimated
#: from the last two period-to-period changes of the outputs' fundamental (see
#: :func:`periodic_response`), is below this fraction of the fundamental
PERIODIC_TOL = 1e-3
#: periods integrated before the first periodicity test, and the longest run (periods; and seconds)
PERIODIC_SETTLE = 6
PERIODIC_MAX_PERIODS = 200
PERIODIC_MAX_TIME = 30.0


class _DrivenScenario:
    """The run of one input driven by ``Re(U*exp(j*omega*t))`` (real unit patterns; a complex road
    weight delays a contact's drive), switched on along a raised cosine over the first period
    when ``ramp``: the interface of :class:`hisnet.input.scenarios.Scenario` that the integrator
    and its invariant checks read (loads, source flows and road read at every time)."""

    start = "rest"
    lateral: list = []

    def __init__(self, system, inp: Input, U: float, omega: float, periods: int, ramp: bool):
        self.name = f"{inp.name} at {U:g} {inp.unit}, {omega / (2 * np.pi):g} Hz"
        self.inp, self.U, self.w, self.ramp = inp, U, omega, ramp
        self.T = 2 * np.pi / omega
        self.end_time = periods * self.T
        self.output_interval = self.T / PERIODIC_SAMPLES
        self.road_w = np.asarray(inp.road)
        self.road = {"driven": True} if np.any(self.road_w != 0) else {}
        self.flows = {n: None for n, q in zip(system.source_names, inp.q_src) if q != 0}
        self.corners = list(system.mech.corner_names)

    def drive(self, t: float) -> tuple[complex, complex]:
        """``u_c(t)`` (complex; the drive is its real part) and its rate."""
        e = np.exp(1j * self.w * t) * self.U
        if not self.ramp or t >= self.T:
            return e, 1j * self.w * e
        env = 0.5 * (1 - math.cos(math.pi * t / self.T))
        denv = 0.5 * math.pi / self.T * math.sin(math.pi * t / self.T)
        return env * e, (denv + 1j * self.w * env) * e

    def breakpoints(self) -> list[float]:
        return [self.T] if self.ramp and self.T < self.end_time else []

    def loads_vary(self) -> bool:
        return True

    def load_input(self, t, n_dof=None, piece=None):
        return self.inp.f_ext * self.drive(t)[0].real

    generalised_loads = load_input

    def source_flows(self, t, names=None, piece=None):
        return self.inp.q_src * self.drive(t)[0].real

    def road_input(self, t, corners=None, piece=None):
        if not self.road:
            return None
        u, ud = self.drive(t)
        return (self.road_w * u).real, (self.road_w * ud).real


def _transient_left(previous: float, change: float) -> float:
    """The free motion still in a fundamental whose change over the last period was ``change``
    and over the one before ``previous`` (relative sizes): a decaying free motion shrinks by the
    ratio ``r = change/previous`` a period, so what is left is ``change*r/(1 - r)`` (the tail of the
    geometric series; infinite while the changes do not shrink). A change at round-off (1e-9) is
    no motion at all. The change alone would pass a slow decay early: 0.2 % a period at
    ``r = 0.9`` leaves 1.8 %."""
    if change <= 1e-9:
        return change
    if not (math.isfinite(previous) and previous > 0):
        return math.inf
    r = change / previous
    return math.inf if r >= 1.0 else change * r / (1.0 - r)


@dataclass
class PeriodicAnswer:
    """The integrated periodic steady state at one frequency: the outputs' fundamentals per unit
    input (NaN when not found), whether the run became periodic, the periods integrated, the last
    period-to-period change of the fundamentals, the solver steps and a failure message."""

    H: FloatArray
    periodic: bool
    periods: int
    change: float
    steps: int
    failure: str = ""


def periodic_response(system, inp: Input, U: float, frequency_hz: float, names: list[str], rtol: float = 1e-6):
    """The periodic steady state under ``u = U cos(omega t)`` of ``inp`` found by integration:
    hisnet's own run (:func:`hisnet.run.solve.integrate_scenario`, CVODE on the compiled
    right-hand side, with its invariant checks) from the static equilibrium, the input switched on
    along a raised cosine over the first period, for :data:`PERIODIC_SETTLE` periods (fewer, at
    least two, where they would last more than :data:`PERIODIC_MAX_TIME`) and then one period at
    a time until the free motion left in the fundamentals of ``names`` (estimated from their last
    two period-to-period changes, ``_transient_left``) is below :data:`PERIODIC_TOL` of the largest
    of them (so an output the input barely drives does not hold it up), at most
    :data:`PERIODIC_MAX_PERIODS` periods and :data:`PERIODIC_MAX_TIME` s. Each fundamental is the
    projection of :data:`PERIODIC_SAMPLES` samples of one period on ``exp(j*omega*t)``, over ``U``.

    This is the amplitude-dependent response where a truncated harmonic balance has no answer
    (spools slamming on their seats, lines cavitating): exact to the integration's tolerance, at
    the cost of the settling time. A response that does not become periodic (a subharmonic or
    chaotic one) is reported so, with the fundamental of the last period."""
    from hisnet.run.solve import SolverOptions, integrate_scenario

    w = 2 * np.pi * frequency_hz
    rhs = _fast_rhs(system)
    extra = _Extra(system)
    y0, _ = static_equilibrium(system)
    all_names = list(_state_channels(system, y0)[0]) + extra.names
    idx = [all_names.index(nm) for nm in names]
    opts = SolverOptions(rtol=rtol)
    n = PERIODIC_SAMPLES
    y, done, steps, prev, first = y0, 0, 0, None, True
    change, fund, left = math.inf, np.full(len(names), np.nan, dtype=complex), math.inf
    while True:
        # the settling chunk: PERIODIC_SETTLE periods, fewer (at least two) where that would
        # exceed PERIODIC_MAX_TIME at a low frequency
        chunk = max(2, min(PERIODIC_SETTLE, int(PERIODIC_MAX_TIME * frequency_hz))) if first else 1
        sc = _DrivenScenario(system, inp, U, w, chunk, ramp=first)
        t, Y, st = integrate_scenario(system, sc, opts, y0=y)
        steps += st.steps
        if not st.success:
            return PeriodicAnswer(fund, False, done, change, steps, f"the integration failed: {st.message}")
        done += chunk
        first = False
        y = Y[-1]
        for k in range(chunk):  # each period of this chunk in turn
            rows = slice(k * n, (k + 1) * n)
            tk, Yk = t[rows], Y[rows]
            U_c = np.array([sc.drive(tt) for tt in tk])
            ZR = np.real(np.outer(U_c[:, 0], sc.road_w))
            ZRD = np.real(np.outer(U_c[:, 1], sc.road_w))
            F = np.outer(U_c[:, 0].real, inp.f_ext)
            Q = np.outer(U_c[:, 0].real, inp.q_src)
            DY = np.array([rhs(0.0, Yk[m], F[m], Q[m], (ZR[m], ZRD[m])) for m in range(n)])
            V = output_samples(system, Yk, DY, ZR, ZRD, extra)[:, idx]
            fund = 2 * (V * np.exp(-1j * w * tk)[:, None]).mean(axis=0) / U
            if prev is not None:
                ref = max(float(np.max(np.abs(fund))), 1e-300)
                last, change = change, float(np.max(np.abs(fund - prev))) / ref
                left = _transient_left(last, change)
            prev = fund
        if left <= PERIODIC_TOL:
            return PeriodicAnswer(fund, True, done, change, steps)
        if done >= PERIODIC_MAX_PERIODS or done / frequency_hz >= PERIODIC_MAX_TIME:
            msg = f"not periodic after {done} periods: the fundamental still changes {change:.2%} a period"
            return PeriodicAnswer(np.full(len(names), np.nan, dtype=complex), False, done, change, steps, msg)


# -- time-domain check -----------------------------------------------------------------------------
def sine_response(
    system,
    input: str,
    amplitude: float,
    frequency_hz: float,
    outputs: list[str],
    settle_time: float | None = None,
    periods: int = 2,
    rtol: float = 1e-8,
) -> FloatArray:
    """Steady-state fundamental (complex, per unit input) of ``outputs`` under
    ``u = amplitude*cos(omega t)`` of ``input``: the time-domain frequency response.

    The System's own right-hand side is integrated from the static equilibrium by SUNDIALS CVODE
    (BDF, difference-quotient Jacobian over the structural pattern, at most 50 steps a period) for
    ``settle_time`` (default: 3 s or 6 periods, whichever is longer) and the last ``periods``
    periods are projected on ``exp(j omega t)``. The load is switched on along a raised cosine over
    the first period so that the start excites little free motion."""
    from sksundae.cvode import CVODE

    inp = inputs(system)[input]
    y0, _ = static_equilibrium(system)
    w = 2 * np.pi * frequency_hz
    T = 1.0 / frequency_hz
    t_set = max(3.0, 6 * T) if settle_time is None else settle_time
    rhs = _fast_rhs(system)
    road_w = np.asarray(inp.road, dtype=float)

    def drive(t):
        env = 0.5 * (1 - math.cos(math.pi * t / T)) if t < T else 1.0
        denv = 0.5 * math.pi / T * math.sin(math.pi * t / T) if t < T else 0.0
        u = amplitude * env * math.cos(w * t)
        ud = amplitude * (denv * math.cos(w * t) - env * w * math.sin(w * t))
        return u, ud

    def fun(t, y):
        u, ud = drive(t)
        return rhs(t, y, inp.f_ext * u, inp.q_src * u, (road_w * u, road_w * ud))

    def rhsfn(t, y, yp):
        yp[:] = fun(t, np.asarray(y))

    n_s = 64 * periods
    t_eval = t_set + np.arange(n_s) * (periods * T / n_s)
    pattern = (sp.csc_matrix(system.jac_sparsity()) + sp.identity(system.n_states, format="csc")).tocsc()
    solver = CVODE(
        rhsfn,
        method="BDF",
        rtol=rtol,
        atol=1e-9 * system.layout.typical_array(),
        linsolver="dense",
        sparsity=pattern,
        max_step=T / 50,
        max_num_steps=10_000_000,
    )
    sol = solver.solve(np.concatenate([[0.0], t_eval]), y0)
    if not sol.success:
        raise RuntimeError(f"the sine-driven integration failed: {sol.message}")
    ts, Y = np.asarray(sol.t)[1:], np.asarray(sol.y)[1:]
    U = np.array([drive(t)[0] for t in ts])
    UD = np.array([drive(t)[1] for t in ts])
    DY = np.array([fun(t, y) for t, y in zip(ts, Y)])
    V = output_samples(system, Y, DY, np.outer(U, road_w), np.outer(UD, road_w))
    names = list(_state_channels(system, y0)[0]) + _Extra(system).names
    idx = [names.index(nm) for nm in outputs]
    ph = np.exp(-1j * w * ts)
    return 2 * (V[:, idx] * ph[:, None]).mean(axis=0) / amplitude


# -- plots -----------------------------------------------------------------------------------------
def bode_figure(responses: list[FrequencyResponse], output: str | None = None, labels=None, title=None):
    """A matplotlib Figure: magnitude (log-log, per unit input) and phase (deg) of ``output`` for
    each response (several designs or amplitudes overlaid)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax_m, ax_p) = plt.subplots(2, 1, sharex=True, figsize=(7, 6))
    for k, fr in enumerate(responses):
        name = output or fr.outputs[0]
        lab = labels[k] if labels else (fr.circuit if fr.amplitude is None else f"{fr.circuit} at {fr.amplitude:g}")
        ax_m.loglog(fr.frequencies_hz, fr.magnitude(name), label=lab)
        ax_p.semilogx(fr.frequencies_hz, fr.phase_deg(name), label=lab)
        ax_m.set_ylabel(f"|{name}| [{fr.unit_of(name)}]")
        ax_m.set_title(title or f"{name} per unit {fr.input}")
    ax_p.set_ylabel("phase [deg]")
    ax_p.set_xlabel("frequency [Hz]")
    for ax in (ax_m, ax_p):
        ax.grid(True, which="both", alpha=0.3)
    ax_m.legend(fontsize=8)
    fig.tight_layout()
    return fig


__all__ = [
    "FrequencyResponse",
    "HarmonicBalance",
    "Input",
    "Linearisation",
    "Peak",
    "bode_figure",
    "find_peaks",
    "frequency_grid",
    "frequency_response",
    "inputs",
    "linear_response",
    "linearise",
    "output_names",
    "output_samples",
    "select_outputs",
    "sine_response",
]
