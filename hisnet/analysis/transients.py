"""Analysis of an assembled system: its Jacobian and linear modes at a state.

``linear_modes(system)`` linearises the right-hand side at static equilibrium (central
differences in :class:`~hisnet.assembly.operating.PressureCoordinates`, each coordinate stepped by a millionth of its
typical size, so the quotients stay clean however stiff the oil) and returns its eigenvalues as
modes: undamped natural frequency ``|lambda|/(2*pi)``, damping ratio ``-Re(lambda)/|lambda|``
and a label naming the motion that holds most of the mode's energy.

Labelling. For an eigenvector, the mechanical energy is estimated as
``(1/2)*(sum M_i |v_i|^2 + q^H K q)`` (masses, springs and tyres) and the hydraulic energy as
``(1/2)*(sum C_i |p_i|^2 + sum L_k |Q_k|^2)`` (node compliance ``C = dV_eff/dp`` and segment
inertance ``L = rho*l/A``). A mode whose hydraulic energy is larger is ``hydraulic``. Otherwise
the mechanical degree of freedom with the largest share of the kinetic energy names it:
``bounce``, ``roll`` or ``pitch`` for the body; for the wheels, ``warp`` where the wheel motion
is mostly the diagonal pattern of a four-corner car, else ``wheel hop``. Eigenvalues at zero
(the fluid mass of each closed circuit is conserved) carry no mode and are left out.

The operating points and Jacobians it linearises about (static equilibrium, steady state, the
start of a run, pressure coordinates) live one stage earlier, in :mod:`hisnet.assembly.operating`, and are
re-exported here under the same names.

Checked: the mechanics-only half car gives exactly the modes of the paper's eq. (5) M and K, and
the half car's labels are bounce, roll, wheel hop. On the full car the wheel-mode labels (warp
against wheel hop) are a heuristic not yet validated.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hisnet.assembly.operating import (  # noqa: F401 - the operating points are hisnet.analysis's too
    CONTINUATION_SHARES,
    STATIC_JACOBIAN_STEP,
    STEADY_MAX_ITER,
    STEADY_TOL,
    PressureCoordinates,
    SteadyStateError,
    jacobian,
    pressure_jacobian,
    start_state,
    static_equilibrium,
    steady_state,
)
from hisnet.errors import AnalysisError


@dataclass
class Mode:
    """One linear mode: an eigenvalue (1/s), or a complex-conjugate pair given once."""

    eigenvalue: complex
    frequency_hz: float  # undamped natural frequency |lambda|/(2 pi)
    damped_frequency_hz: float  # Im(lambda)/(2 pi)
    damping_ratio: float  # -Re(lambda)/|lambda|
    label: str
    mechanical_fraction: float  # share of the mode's energy held by the mechanics
    shape: np.ndarray  # eigenvector over the full state
    #: every hydraulic mode is far faster: the fluid follows this mode as if rigid (see linear_modes)
    quasi_static: bool = False

    def as_dict(self) -> dict:
        return {
            "label": self.label,
            "frequency_hz": self.frequency_hz,
            "damping_ratio": self.damping_ratio,
            "damped_frequency_hz": self.damped_frequency_hz,
            "mechanical_fraction": self.mechanical_fraction,
            "quasi_static": self.quasi_static,
        }


def _energy_weights(system, y0):
    """Per-state weights w with (1/2) sum w |phi|^2 an energy-like measure (mechanics separately)."""
    w = np.zeros(system.n_states)
    mech = system.mech
    w[system.mv] = mech.mass
    # the mass states are pressure-equivalent (u = p in the linear range): their weight is the
    # volume compliance dV_eff/dp = C/rho_ref at static
    w[system.pp] = system.cap / system.rho_ref
    for f in system.edge_families:
        if f.type_name == "pipe":
            w[f.states] = f.inertance
    return w


def _label(system, phi, p, K, weights) -> tuple[str, float]:
    """The label of mode shape ``phi`` (over the state) whose node pressures are ``p``, and the
    share of its energy held by the mechanics."""
    mech = system.mech
    q, v = phi[system.mq], phi[system.mv]
    kinetic = weights[system.mv] * np.abs(v) ** 2
    mech_energy = 0.5 * (kinetic.sum() + float(np.real(np.conj(q) @ K @ q)))
    hyd = np.ones(system.n_states, dtype=bool)
    hyd[: system.mv.stop] = False
    # the node states are masses: the compression energy is in the pressure change
    phi = phi.copy()
    phi[system.pp] = p
    hyd[system.bnd] = False  # what crossed a boundary stores nothing
    hyd_energy = 0.5 * float(np.sum(weights[hyd] * np.abs(phi[hyd]) ** 2))
    total = mech_energy + hyd_energy
    fraction = mech_energy / total if total > 0 else 0.0
    if hyd_energy > mech_energy:
        return "hydraulic", fraction
    dominant = mech.dof_names[int(np.argmax(kinetic))]
    if dominant.startswith("body."):
        return dominant.split(".", 1)[1], fraction
    if len(mech.corner_names) == 4:
        wheels = np.abs(v[mech.wheel]) * np.sign(np.real(v[mech.wheel] * np.conj(v[mech.wheel][0])))
        x, yy = mech.x, mech.y
        warp = np.sign(x) * np.sign(yy)
        patterns = {"warp": warp, "bounce": np.ones(4), "roll": np.sign(yy), "pitch": np.sign(x)}
        proj = {k: abs(float(wheels @ pat)) / 2.0 for k, pat in patterns.items()}
        if max(proj, key=proj.get) == "warp":
            return "warp", fraction
    return "wheel hop", fraction


def linear_modes(system, y=None, zero_tol: float = 1e-6) -> list[Mode]:
    """Linear modes at ``y`` (default: static equilibrium), slowest first.

    Which modes are kept is decided by what moves, not by the eigenvalue's size: a mode whose
    energy is mostly mechanical (``mechanical_fraction >= 0.5``) belongs to the vehicle and is kept
    however far below the hydraulic eigenvalues it lies (with a near-rigid fluid they are 1e6 and
    more times faster), unless it is a numerical zero of the mechanics' own scale (``zero_tol``
    times the fastest undamped mechanical frequency, rad/s). A hydraulic mode is dropped below
    ``zero_tol`` of the largest eigenvalue: the zeros of the conserved masses. A vehicle mode is
    ``quasi_static`` when every hydraulic mode is at least ``QUASI_STATIC_RATIO`` times faster: the
    fluid follows it as if rigid (the rigid-fluid limit)."""
    y0 = system.initial_state() if y is None else np.asarray(y, dtype=float)
    pc = PressureCoordinates(system)
    z0 = pc.coordinates(y0)
    lam, zvecs = np.linalg.eig(pressure_jacobian(system, y0))
    # the shapes over the state (its mass states), and the pressures they carry
    vecs = np.stack([pc.tangent(z0, zvecs[:, i]) for i in range(len(lam))], axis=1)
    pressures = zvecs[system.pp]
    K = system.mech.stiffness_matrix()
    weights = _energy_weights(system, y0)
    scale = max(1.0, float(np.max(np.abs(lam))))
    mech = system.mech
    mech_scale = float(np.sqrt(np.max(np.abs(np.linalg.eigvals(np.linalg.solve(mech.mass_matrix(), K))))))
    found = []
    for i in np.argsort(np.abs(lam)):
        e = lam[i]
        if e.imag < 0:
            continue
        label, fraction = _label(system, vecs[:, i], pressures[:, i], K, weights)
        vehicle = fraction >= 0.5
        if abs(e) < zero_tol * (mech_scale if vehicle else scale):
            continue
        found.append((e, label, fraction, vecs[:, i], vehicle))
    hydraulic = [abs(e) for e, *_, vehicle in found if not vehicle]
    fastest_fluid = min(hydraulic) if hydraulic else np.inf
    modes = []
    for e, label, fraction, phi, vehicle in found:
        w = abs(e)
        m = Mode(complex(e), w / (2 * np.pi), abs(e.imag) / (2 * np.pi), float(-e.real / w), label, fraction, phi)
        m.quasi_static = bool(vehicle and fastest_fluid >= QUASI_STATIC_RATIO * w)
        modes.append(m)
    return modes


def frequency_response(system, *args, **kwargs):
    """:func:`hisnet.analysis.frequency.frequency_response` (linear at rest, or at an input amplitude)."""
    from hisnet.analysis.frequency import frequency_response as _frequency_response

    return _frequency_response(system, *args, **kwargs)


#: how much faster than a vehicle mode every hydraulic mode must be for it to be quasi-static
QUASI_STATIC_RATIO = 1e3


# -- mode coordinates ----------------------------------------------------------------------------
MODES = ("bounce", "roll", "pitch", "warp")
MODE_UNITS = {  # (unit of the coordinate, unit of the stiffness)
    "bounce": ("m", "N/m"),
    "roll": ("rad", "N*m/rad"),
    "pitch": ("rad", "N*m/rad"),
    "warp": ("m", "N/m"),
}


def mode_inertia(mech, mode: str) -> float:
    """Inertia of a mode coordinate (:meth:`hisnet.physics.vehicle.Mechanics.mode_inertias`)."""
    if mode not in MODES:
        raise AnalysisError(f"unknown mode {mode!r}; expected one of {', '.join(MODES)}")
    inertias = mech.mode_inertias()
    if mode not in inertias:
        raise AnalysisError(f"{mode}: this model has no {mode} motion (pitch and warp need a four-corner full car)")
    return inertias[mode]


def axle_motion(result) -> dict[str, np.ndarray]:
    """Bounce, roll and (four corners) pitch of the wheel plane: the least-squares plane through
    the wheel centres, in the body's sign conventions, so ``body.roll - axle roll`` is the roll of
    the body relative to its wheels."""
    corners = result.meta.get("corner_positions")
    if not corners:
        raise AnalysisError("the result does not record its corner positions (made by an older hisnet?)")
    names = list(corners)
    x = np.array([corners[c][0] for c in names])
    y = np.array([corners[c][1] for c in names])
    Z = np.column_stack([result[f"wheel.{c}.z"] for c in names])
    # wheel centre above corner j of a plane (z, phi, theta): z + y_j*phi - x_j*theta
    cols = [np.ones_like(x), y] + ([-x] if "body.pitch" in result and len(names) >= 3 else [])
    A = np.column_stack(cols)
    coef = np.linalg.lstsq(A, Z.T, rcond=None)[0]
    out = {"bounce": coef[0], "roll": coef[1]}
    if len(cols) == 3:
        out["pitch"] = coef[2]
    return out


def mode_coordinate(result, mode: str, relative_to_axle: bool = False) -> np.ndarray:
    """The time history of a mode coordinate of a run: ``body.bounce``, ``body.roll``,
    ``body.pitch``, or the warp of the wheels; with ``relative_to_axle``, the body's motion minus
    that of its wheel plane (:func:`axle_motion`)."""
    if mode == "warp":
        corners = result.meta.get("corner_positions") or {}
        names = list(corners)
        if len(names) != 4:
            raise AnalysisError("warp needs a four-corner car (a full car)")
        s = np.array([np.sign(corners[c][0]) * np.sign(corners[c][1]) for c in names])
        return sum(s[j] * result[f"wheel.{c}.z"] for j, c in enumerate(names)) / 4.0
    if mode not in MODES:
        raise AnalysisError(f"unknown mode {mode!r}; expected one of {', '.join(MODES)}")
    name = f"body.{mode}"
    if name not in result:
        raise AnalysisError(f"{mode}: this run has no channel {name} (a roll-plane car has no pitch)")
    x = np.asarray(result[name], dtype=float)
    if relative_to_axle:
        x = x - axle_motion(result)[mode]
    return x


# -- damped oscillation fit ----------------------------------------------------------------------
@dataclass
class DampedFit:
    """A damped sinusoid ``offset + exp(-sigma*tau)*(a*cos(w_d*tau) + b*sin(w_d*tau))``,
    ``tau = t - t0``, fitted by least squares, with the logarithmic decrement as a cross-check."""

    natural_frequency_hz: float
    damped_frequency_hz: float
    damping_ratio: float
    offset: float
    amplitude: float  # sqrt(a^2 + b^2) at t0
    cos_amplitude: float  # a
    sin_amplitude: float  # b
    fit_r2: float
    t0: float
    n_extrema: int  # half-waves about the offset in the window
    log_decrement_damping_ratio: float | None  # from successive extrema; None with fewer than 2
    log_decrement_frequency_hz: float | None
    #: overdamped: the two decay time constants (s), slow first, and the amplitudes of their
    #: exponentials in cos_amplitude / sin_amplitude; None for an oscillation
    time_constants: tuple[float, float] | None = None

    @property
    def overdamped(self) -> bool:
        return self.time_constants is not None

    def evaluate(self, t) -> np.ndarray:
        tau = np.asarray(t, dtype=float) - self.t0
        if self.time_constants is not None:
            t1, t2 = self.time_constants
            return self.offset + self.cos_amplitude * np.exp(-tau / t1) + self.sin_amplitude * np.exp(-tau / t2)
        wn = 2 * np.pi * self.natural_frequency_hz
        sigma = self.damping_ratio * wn
        wd = 2 * np.pi * self.damped_frequency_hz
        e = np.exp(-sigma * tau)
        return self.offset + e * (self.cos_amplitude * np.cos(wd * tau) + self.sin_amplitude * np.sin(wd * tau))


def _linear_part(tau, x, sigma, wd):
    e = np.exp(-sigma * tau)
    A = np.column_stack([np.ones_like(tau), e * np.cos(wd * tau), e * np.sin(wd * tau)])
    coef, *_ = np.linalg.lstsq(A, x, rcond=None)
    return coef, A @ coef - x


def _half_waves(t, r, band):
    """Crossings of ``r`` through zero with hysteresis ``band`` (noise does not count), and the
    largest |r| of each half-wave between two crossings (the first and last, cut by the window, are
    left out)."""
    state = 0
    crossings = []
    for k, v in enumerate(r):
        s = 1 if v > band else (-1 if v < -band else 0)
        if s and s != state:
            if state:
                # the crossing: the last sample before k with the old sign, then interpolate
                j = k
                while j > 0 and np.sign(r[j - 1]) != state:
                    j -= 1
                j = max(j, 1)
                t0, t1, r0, r1 = t[j - 1], t[j], r[j - 1], r[j]
                crossings.append(float(t0 - r0 * (t1 - t0) / (r1 - r0)) if r1 != r0 else float(t0))
            state = s
    crossings = np.asarray(crossings)
    amps = [float(np.max(np.abs(r[(t >= a) & (t <= b)]))) for a, b in zip(crossings[:-1], crossings[1:])]
    return crossings, np.asarray(amps)


def fit_damped_oscillation(t, x, min_amplitude: float = 0.0) -> DampedFit:
    """Fit a damped sinusoid to samples ``x(t)``.

    Variable projection: for each trial decay rate and damped frequency the offset and the two
    amplitudes follow by linear least squares, and ``scipy.optimize.least_squares`` adjusts the
    two, started from the best point of a coarse grid around the damped frequency that the signal's
    crossings of its final value give (or, failing those, its spectral peak). The
    logarithmic decrement of the half-waves about the fitted offset (crossings counted with a
    hysteresis above the fit's residual noise) is the cross-check.

    Refuses (:class:`AnalysisError`) a window whose swing is zero or below ``min_amplitude``. A
    window holding a single half-wave about its offset (no overshoot past its final value: two
    half-waves are the least that fix an oscillation's frequency) is characterised as an
    overdamped decay instead (:func:`_fit_overdamped`: two time constants, a damping ratio of 1 or
    more), or refused where it cannot be told from a window too short or too late."""
    from scipy.optimize import least_squares

    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    if len(t) < 10:
        raise AnalysisError(f"the window holds {len(t)} samples; a fit needs at least 10")
    if not np.all(np.isfinite(x)):
        raise AnalysisError("the window holds non-finite values")
    swing = float(np.ptp(x))
    if swing == 0.0 or swing <= min_amplitude:
        raise AnalysisError(
            f"the window holds too little signal to fit: its swing is {swing:.3g}"
            + (f", below the floor of {min_amplitude:.3g}" if min_amplitude else "")
        )
    t0 = float(t[0])
    tau = t - t0
    span = float(tau[-1])
    dt = float(np.median(np.diff(t)))
    # start: the half-period between crossings of the signal about its tail, else the spectral peak
    tail = x - float(np.mean(x[-max(len(x) // 5, 1) :]))
    cr0, _ = _half_waves(t, tail, 0.05 * float(np.max(np.abs(tail))))
    if len(cr0) >= 2:
        wd0 = np.pi / float(np.mean(np.diff(cr0)))
    else:
        tu = np.arange(0.0, span, dt)
        xu = np.interp(tu, tau, x) - np.mean(x)
        n_fft = 8 * len(tu)
        spec = np.abs(np.fft.rfft(xu, n_fft))
        freqs = np.fft.rfftfreq(n_fft, dt)
        ok = freqs > 0.5 / span
        wd0 = 2 * np.pi * float(freqs[ok][np.argmax(spec[ok])]) if ok.any() else np.pi / span
    best = None
    for wd in wd0 * np.geomspace(0.5, 2.0, 13):
        for zeta in (0.005, 0.02, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8):
            sigma = zeta * wd / np.sqrt(1 - zeta**2)
            cost = float(np.sum(_linear_part(tau, x, sigma, wd)[1] ** 2))
            if best is None or cost < best[0]:
                best = (cost, sigma, wd)
    lo, hi = [0.0, 0.2 * wd0], [20.0 * wd0, 5.0 * wd0]
    start = [min(best[1], 0.99 * hi[0]), min(max(best[2], lo[1] * 1.01), hi[1] * 0.99)]
    sol = least_squares(
        lambda p: _linear_part(tau, x, p[0], p[1])[1], start, bounds=(lo, hi), x_scale=[wd0, wd0], xtol=1e-12
    )
    sigma, wd = (float(v) for v in sol.x)
    coef, r = _linear_part(tau, x, sigma, wd)
    ss_tot = float(np.sum((x - x.mean()) ** 2))
    r2 = 1.0 - float(np.sum(r**2)) / ss_tot if ss_tot > 0 else 0.0
    wn = float(np.hypot(sigma, wd))
    dev = x - coef[0]
    band = max(3.0 * float(np.std(r)), 0.02 * float(np.max(np.abs(dev))))
    crossings, amps = _half_waves(t, dev, band)
    n_half = len(crossings) + 1 if len(crossings) else 0
    if n_half < 2:
        return _fit_overdamped(t, x, t0)
    ld_zeta = ld_f = None
    if len(amps) >= 3:
        same = amps[2:] / amps[:-2]
        delta = float(np.mean(-np.log(same[same > 0]))) if np.any(same > 0) else float("nan")
        if np.isfinite(delta):
            ld_zeta = delta / float(np.hypot(2 * np.pi, delta))
            half_period = float(np.mean(np.diff(crossings)))
            ld_f = 1.0 / (2.0 * half_period) / np.sqrt(max(1.0 - ld_zeta**2, 1e-12))
    return DampedFit(
        natural_frequency_hz=wn / (2 * np.pi),
        damped_frequency_hz=wd / (2 * np.pi),
        damping_ratio=sigma / wn,
        offset=float(coef[0]),
        amplitude=float(np.hypot(coef[1], coef[2])),
        cos_amplitude=float(coef[1]),
        sin_amplitude=float(coef[2]),
        fit_r2=r2,
        t0=t0,
        n_extrema=n_half,
        log_decrement_damping_ratio=ld_zeta,
        log_decrement_frequency_hz=ld_f,
    )


def _two_exponentials(tau, x, r1, r2):
    A = np.column_stack([np.ones_like(tau), np.exp(-r1 * tau), np.exp(-r2 * tau)])
    coef, *_ = np.linalg.lstsq(A, x, rcond=None)
    return coef, A @ coef - x


class FirstOrderDecay(AnalysisError):
    """A window that decays along one exponential: overdamped (a damping ratio of 1 or more)
    with one time constant, ``time_constant`` (s), and no second pole in the data to give a natural
    frequency (the other is too fast to resolve, or absent). ``fit_r2``: the exponential's R^2."""

    def __init__(self, time_constant: float, fit_r2: float, context: str = ""):
        self.time_constant, self.fit_r2, self.context = time_constant, fit_r2, context
        super().__init__(
            f"{context}a first-order decay (time constant {time_constant:.4g} s, R^2 {fit_r2:.4f}): overdamped, "
            "with no second pole in the data to give a natural frequency and damping ratio"
        )


def _fit_overdamped(t, x, t0) -> DampedFit:
    """A window without a swing past its final value: ``offset + a*exp(-r1*tau) + b*exp(-r2*tau)``,
    the free decay of a second-order system with two real poles ``-r1``, ``-r2`` (``r1 < r2``), whose
    undamped frequency is ``sqrt(r1*r2)`` and damping ratio ``(r1 + r2)/(2*sqrt(r1*r2)) >= 1``
    (variable projection over the two rates). Refused (:class:`AnalysisError`) when the window is
    shorter than three slow time constants (the decay has not settled: it may be a fraction of a slow
    oscillation), when neither one nor two exponentials describe it (R^2 below 0.95: several modes),
    and, as :class:`FirstOrderDecay` with its time constant, when the fast pole is not resolved."""
    from scipy.optimize import least_squares

    tau = t - t0
    span = float(tau[-1])
    dt = float(np.median(np.diff(t)))
    from scipy.optimize import minimize_scalar

    lo, hi = np.log(0.1 / span), np.log(1.0 / dt)

    def one(q, tt, xx):
        A = np.column_stack([np.ones_like(tt), np.exp(-np.exp(q) * tt)])
        return float(np.sum((A @ np.linalg.lstsq(A, xx, rcond=None)[0] - xx) ** 2))

    # the slow rate from the window's last two thirds, where a fast term has died out; then the
    # fast rate on a grid with the slow one held; then both together
    tail = tau >= span / 3
    r1 = float(np.exp(minimize_scalar(one, bounds=(lo, hi), args=(tau[tail], x[tail]), method="bounded").x))
    fast = np.geomspace(2.0 * r1, 0.5 / dt, 40)
    r2 = float(fast[np.argmin([np.sum(_two_exponentials(tau, x, r1, r)[1] ** 2) for r in fast])])
    start = np.clip(np.log([r1, r2]), lo + 1e-9, hi - 1e-9)
    sol = least_squares(lambda q: _two_exponentials(tau, x, *np.exp(q))[1], start, bounds=(lo, hi), xtol=1e-12)
    r1, r2 = sorted(float(v) for v in np.exp(sol.x))
    coef, res = _two_exponentials(tau, x, r1, r2)
    if r1 == r2:  # the two columns coincide
        coef = np.array([coef[0], coef[1] + coef[2], 0.0])
    ss_tot = float(np.sum((x - x.mean()) ** 2))
    r2_fit = 1.0 - float(np.sum(res**2)) / ss_tot if ss_tot > 0 else 0.0
    swing = float(np.max(np.abs(x - coef[0])))
    # one exponential (with the offset) as good as two: the second pole is not in the data
    single = minimize_scalar(one, bounds=(lo, hi), args=(tau, x), method="bounded", options={"xatol": 1e-10})
    sse2 = float(np.sum(res**2))
    fast_amp = float(np.max(np.abs(coef[2] * np.exp(-r2 * tau))))
    r2_single = 1.0 - float(single.fun) / ss_tot if ss_tot > 0 else 0.0
    if r2_fit < 0.95 and r2_single < 0.95:
        raise AnalysisError(
            "neither an oscillation about its final value nor a sum of two decays describes the window "
            f"(R^2 {max(r2_fit, r2_single):.3f} at best): it holds more than one mode; a later window "
            "(--window START:) leaves the faster ones out"
        )
    if r2 >= 0.99 / dt or single.fun <= 2.0 * sse2 + 1e-10 * ss_tot or fast_amp < 1e-3 * swing or r2_fit < 0.95:
        raise FirstOrderDecay(float(np.exp(-single.x)), r2_single)
    if span < 3.0 / r1:
        raise AnalysisError(
            "the window holds no swing past its final value (one half-wave) and is shorter than three of the decay's "
            f"slow time constants ({1 / r1:.3g} s): a window too short or too late, or a slow oscillation"
        )
    wn = float(np.sqrt(r1 * r2))
    return DampedFit(
        natural_frequency_hz=wn / (2 * np.pi),
        damped_frequency_hz=0.0,
        damping_ratio=(r1 + r2) / (2 * wn),
        offset=float(coef[0]),
        amplitude=float(abs(coef[1] + coef[2])),
        cos_amplitude=float(coef[1]),
        sin_amplitude=float(coef[2]),
        fit_r2=r2_fit,
        t0=float(t0),
        n_extrema=1,
        log_decrement_damping_ratio=None,
        log_decrement_frequency_hz=None,
        time_constants=(1.0 / r1, 1.0 / r2),
    )


@dataclass
class TransientFit:
    """Effective stiffness and damping of one mode, from a transient (:func:`fit_transient`)."""

    mode: str
    relative_to_axle: bool
    window: tuple[float, float]
    inertia: float
    fit: DampedFit
    effective_stiffness: float  # inertia * omega_n^2, SI
    effective_damping: float  # 2 * zeta * omega_n * inertia, SI
    unit: str
    damping_unit: str

    @property
    def natural_frequency_hz(self) -> float:
        return self.fit.natural_frequency_hz

    @property
    def damping_ratio(self) -> float:
        return self.fit.damping_ratio

    @property
    def fit_r2(self) -> float:
        return self.fit.fit_r2

    def as_dict(self) -> dict:
        f = self.fit
        return {
            "mode": self.mode,
            "relative_to_axle": self.relative_to_axle,
            "natural_frequency_hz": f.natural_frequency_hz,
            "damped_frequency_hz": f.damped_frequency_hz,
            "damping_ratio": f.damping_ratio,
            "effective_stiffness": self.effective_stiffness,
            "unit": self.unit,
            "effective_damping": self.effective_damping,
            "damping_unit": self.damping_unit,
            "inertia": self.inertia,
            "fit_r2": f.fit_r2,
            "window": list(self.window),
            "n_extrema": f.n_extrema,
            "log_decrement_damping_ratio": f.log_decrement_damping_ratio,
            "overdamped": f.overdamped,
            "time_constants_s": None if f.time_constants is None else list(f.time_constants),
            "basis": "fitted to this run's transient: holds at its amplitude",
        }


def auto_window(result, mode: str, relative_to_axle: bool = False, inputs_end: float = 0.0) -> tuple[float, None]:
    """The default fit window: from the first peak of the mode coordinate after the inputs end
    (the first local maximum of its departure from its value at ``inputs_end``, s, that reaches
    half the largest departure) to the end of the run. The
    forced response and the fast modes the pulse excites are left out; what follows the first peak
    is the free decay of the slowest mode of that coordinate."""
    x = mode_coordinate(result, mode, relative_to_axle)
    t = np.asarray(result.time, dtype=float)
    after = t >= inputs_end
    if not after.any():
        raise AnalysisError(f"the inputs end at {inputs_end:g} s, after the run's end ({t[-1]:g} s)")
    xa = x[after]
    dev = np.abs(xa - xa[0])
    # the first local maximum of the departure that reaches half the largest one
    big = dev >= 0.5 * float(np.nanmax(dev))
    interior = np.zeros_like(big)
    interior[1:-1] = (dev[1:-1] >= dev[:-2]) & (dev[1:-1] >= dev[2:])
    hits = np.nonzero(big & interior)[0]
    k = int(hits[0]) if len(hits) else int(np.nanargmax(dev))
    return float(t[after][k]), None


def fit_transient(
    result,
    mode: str = "roll",
    window: tuple[float, float | None] | None = None,
    relative_to_axle: bool = False,
    inertia: float | None = None,
    min_relative_amplitude: float = 1e-4,
    inputs_end: float = 0.0,
) -> TransientFit:
    """Effective natural frequency, damping ratio and stiffness of ``mode`` from a run, at the
    amplitude of that run (a nonlinear circuit's figures depend on it; the linearisation at rest
    is :func:`linear_modes`, the response at a given amplitude :mod:`hisnet.analysis.frequency`).

    The mode coordinate (:func:`mode_coordinate`) over ``window`` = (start, end) s (None: the end
    of the run; the window None: :func:`auto_window`, from the first peak after ``inputs_end``; the
    paper uses the response after t = 1.0 s) is fitted with a damped sinusoid, or two decaying
    exponentials for an overdamped decay (:func:`fit_damped_oscillation`); the effective stiffness is
    ``I*omega_n^2`` and the effective damping ``2*zeta*omega_n*I`` with the mode's inertia ``I``
    (:func:`mode_inertia`, recorded in the result). A window whose swing is below
    ``min_relative_amplitude`` of the run's peak is refused with :class:`AnalysisError`.
    """
    if window is None:
        window = auto_window(result, mode, relative_to_axle, inputs_end)
    x = mode_coordinate(result, mode, relative_to_axle)
    t = np.asarray(result.time, dtype=float)
    start, end = window if window is not None else (float(t[0]), None)
    start = float(t[0]) if start is None else float(start)
    end = float(t[-1]) if end is None else float(end)
    if not end > start:
        raise AnalysisError(f"window {start:g}:{end:g} s is empty: its end must come after its start")
    if start >= t[-1] or end <= t[0]:
        raise AnalysisError(f"window {start:g}:{end:g} s lies outside the run ({t[0]:g} to {t[-1]:g} s)")
    mask = (t >= start) & (t <= end)
    peak = float(np.nanmax(np.abs(x))) if len(x) else 0.0
    try:
        fit = fit_damped_oscillation(t[mask], x[mask], min_amplitude=min_relative_amplitude * peak)
    except FirstOrderDecay as exc:
        raise FirstOrderDecay(exc.time_constant, exc.fit_r2, f"{mode} in window {start:g}:{end:g} s: ") from None
    except AnalysisError as exc:
        raise AnalysisError(f"{mode} in window {start:g}:{end:g} s: {exc}") from None
    if inertia is None:
        inertia = (result.meta.get("mode_inertia") or {}).get(mode)
        if inertia is None:
            raise AnalysisError(f"{mode}: the result does not record the mode's inertia; pass inertia=")
    wn = 2 * np.pi * fit.natural_frequency_hz
    stiffness_unit = MODE_UNITS[mode][1]
    damping_unit = stiffness_unit.replace("/", "*s/") if "/" in stiffness_unit else stiffness_unit + "*s"
    return TransientFit(
        mode=mode,
        relative_to_axle=relative_to_axle,
        window=(start, end),
        inertia=float(inertia),
        fit=fit,
        effective_stiffness=float(inertia) * wn**2,
        effective_damping=2.0 * fit.damping_ratio * wn * float(inertia),
        unit=stiffness_unit,
        damping_unit=damping_unit,
    )


# -- static stiffness ----------------------------------------------------------------------------
DEFAULT_STATIC_LOAD = {"bounce": 100.0, "roll": 100.0, "pitch": 100.0, "warp": 1e-4}  # N, N*m, N*m, m


@dataclass
class StaticStiffness:
    """Static stiffness of one mode: a central difference of two static equilibria, under
    ``+load`` and ``-load`` (:func:`static_stiffness`)."""

    mode: str
    value: float
    unit: str
    tyres: bool
    load: float  # amplitude of the static load (N, N*m) or, for warp, of the contact displacement (m)
    displacement: float  # mode coordinate under +load (m or rad); for warp the corner force (N)

    def as_dict(self) -> dict:
        return {"value": self.value, "unit": self.unit, "tyres": self.tyres, "load": self.load}


def static_stiffness(system, mode: str = "roll", tyres: bool = True, load: float | None = None) -> StaticStiffness:
    """Static stiffness of ``mode`` (bounce N/m, roll and pitch N*m/rad, warp N/m).

    Bounce, roll and pitch: a static force or moment ``+-load`` on the body (default 100 N or
    100 N*m: small enough that the gas law stays linear); the stiffness is ``2*load`` over the
    difference of the body's two static displacements.
    With ``tyres=True`` the wheels stand on their tyres (the vehicle's stiffness against the
    ground); with ``tyres=False`` the wheels are held (rigid tyres: the suspension alone).

    Warp (four-corner cars): the tyre contacts (``tyres=True``) or, with ``tyres=False``, the
    wheels themselves are moved by ``s_i*w`` (``s`` the diagonal pattern of
    :meth:`hisnet.physics.vehicle.Mechanics.warp_pattern`, ``w = +-load``, default 0.1 mm) with the body
    free; the stiffness is the warp force per corner ``sum(s_i F_i)/4`` per unit ``w``, where
    ``F_i`` is the vertical force at contact ``i``.
    """
    mech = system.mech
    if mode not in MODES:
        raise AnalysisError(f"unknown mode {mode!r}; expected one of {', '.join(MODES)}")
    mode_inertia(mech, mode)  # refuses pitch and warp where the model has none
    a = DEFAULT_STATIC_LOAD[mode] if load is None else float(load)
    if not a > 0:
        raise AnalysisError(f"the static load must be positive, got {a}")
    unit = MODE_UNITS[mode][1]
    wheels = mech.wheel
    if mode != "warp":
        dof = {"bounce": 0, "roll": 1, "pitch": mech.pitch_index}[mode]
        x = []
        for sign in (1.0, -1.0):
            f = np.zeros(mech.n)
            f[dof] = sign * a
            y, _ = static_equilibrium(system, f, fixed_dofs=None if tyres else wheels)
            x.append(y[system.mq][dof])
        return StaticStiffness(mode, 2 * a / (x[0] - x[1]), unit, tyres, a, x[0])
    s = mech.warp_pattern()
    forces = []
    for sign in (1.0, -1.0):
        contact = sign * a * s
        if tyres:
            y, _ = static_equilibrium(system, road=contact)
            F = mech.k_t * (contact - y[system.mq][wheels])  # tyre force pushing each wheel up
        else:
            _, reaction = static_equilibrium(system, road=contact, fixed_dofs=wheels, fixed_values=contact)
            F = -reaction[wheels]  # the force the constraint applies to hold each wheel
        forces.append(float(s @ F) / 4.0)
    return StaticStiffness(mode, (forces[0] - forces[1]) / (2 * a), unit, tyres, a, forces[0])


# -- transient figures ---------------------------------------------------------------------------
def transient_figures(result, mode: str, relative_to_axle: bool = False) -> dict:
    """First-peak figures of a mode coordinate: the largest ``|x|`` and its time, and the largest
    ``|dx/dt|`` (the initial rate after an impulse) and its time, in SI."""
    x = mode_coordinate(result, mode, relative_to_axle)
    t = np.asarray(result.time, dtype=float)
    i = int(np.nanargmax(np.abs(x)))
    rate = np.gradient(x, t)
    j = int(np.nanargmax(np.abs(rate)))
    unit = MODE_UNITS[mode][0]
    return {
        "peak": float(x[i]),
        "t_peak": float(t[i]),
        "peak_rate": float(rate[j]),
        "t_peak_rate": float(t[j]),
        "unit": unit,
        "rate_unit": f"{unit}/s",
    }


def scenario_mode(scenario) -> str | None:
    """The mode a scenario excites: that of its first load (bounce force, roll or pitch moment),
    warp for a road input, None when it has neither."""
    kinds = {"bounce_force": "bounce", "roll_moment": "roll", "pitch_moment": "pitch"}
    for ld in getattr(scenario, "loads", ()):
        if ld.kind in kinds:
            return kinds[ld.kind]
    return "warp" if getattr(scenario, "road", None) else None
