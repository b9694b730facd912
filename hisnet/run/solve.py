"""Integration of an assembled system over a scenario, behind one interface.

``simulate(system, scenario)`` integrates with SUNDIALS CVODE (through scikit-sundae) by default,
or with one of scipy's stiff methods (``Radau``, ``BDF``; ``LSODA``), each given the Jacobian's
sparsity pattern so that a finite-difference Jacobian costs a few right-hand-side evaluations, not
one per state.

Why CVODE's BDF held to order 2: the pipes' water-hammer modes stay lightly damped (damping ratios
0.01-0.06 with unsteady friction) and sit near the imaginary axis, where variable-order BDF is
unstable at its orders above 2 (BDF3-5 are not A-stable); its error control then holds it to steps
of tens of microseconds for the whole run (half car, 3 s: 85,300 steps with scipy's BDF; CVODE at
order 5 77,900 steps, at order 2 9,100). BDF2 is A-stable and L-stable, so it steps over those
modes once they have decayed. CVODE's steps are cheap (compiled, a Newton matrix kept over many
steps); the states are handed to it in an order that makes the Jacobian a narrow band
(:func:`band_order`), so its band LU works on half-bandwidths of 15/17 (half car), 35/37 (full car)
and 52/52 (three axles) instead of the full matrix; where CVODE is driven from C, a sparse LU in a
minimum-degree order (:mod:`hisnet.run.sparselu`) does less again and is the default. With
the compiled right-hand side (:mod:`hisnet.assembly.compiled`, numba) the Jacobian is a grouped finite
difference inside one compiled call; where a segment's inputs are constant, CVODE calls both from C
(:mod:`hisnet.run.native`), with no Python in a step. Radau IIA (order 5, A- and L-stable) stays available and
takes fewer, dearer steps; scipy's variable-order BDF is the plain baseline of ``tools/bench.py``.

The integration restarts at every input discontinuity (the start and end of a pulse, a flow that
stops), so a 0.01 s pulse is never stepped over, and each segment sees the inputs of its own
piece. Results are sampled on the output grid from the integrator's interpolant. An interrupted
(Ctrl-C) or failed run returns everything computed up to that time, with its status.

No NaN or infinity escapes a run: the initial state's rates are checked before the first step, every
accepted step's state after it, and an exception inside a step (a singular or non-finite Newton
matrix) is caught. The run then stops with status ``failed`` and a message naming the state that
diverged, its value, the time and the YAML line that declared its component, e.g.::

    state node.right_bottom.m became nan at t = 0.0213 s (nodes.right_bottom, circuits/halfcar.yaml:65:3)

and the samples up to the last good step are kept.
"""

from __future__ import annotations

import copy
import logging
import time as _time
from dataclasses import asdict, dataclass, field, replace

import numpy as np
import scipy.sparse as sp

from hisnet.errors import SolveError, warn_issues
from hisnet.input.scenarios import road_record
from hisnet.run import native

log = logging.getLogger("hisnet")

#: scipy's integrators by name (scipy.integrate is imported when one is used: 0.3 s of start-up)
SCIPY_METHODS = ("Radau", "BDF", "LSODA")
METHODS = ("CVODE",) + SCIPY_METHODS
BACKENDS = ("auto", "numba", "numpy")
#: relative fluid-mass error (a circuit's nodes plus what left through its boundaries, or a node's
#: mass state against the mass its recovered pressure holds) beyond which a CVODE segment is redone
#: by Radau and, at the end, the run fails. The node masses are states whose balance is linear in the
#: flows (hisnet.assembly.system), which BDF and Radau keep to round-off whatever ``rtol``: 1e-6 leaves
#: a million times round-off and is still far below anything a result could show.
MASS_TOL = 1.0e-6
#: energy a passive run may appear to create (its stored energy rising above the work put in), as a
#: fraction of the larger of the two, before it fails: the work is summed over the output samples,
#: which leaves an error of the order of the power in one output interval (hence no tighter)
ENERGY_TOL = 0.05
#: output samples at which the invariant check evaluates the stored energy
ENERGY_SAMPLES = 400
#: seeded shuffles tried by :func:`band_order` (a few milliseconds, once per system)
BAND_TRIES = 200
#: the largest system whose spectral order :func:`band_order` finds with a dense eigensolver
SPECTRAL_DENSE_MAX = 800
#: non-finite right-hand sides CVODE may meet, retrying smaller steps, before the run fails
NON_FINITE_TRIES = 20
LINEAR_SOLVERS = ("auto", "band", "dense")
CALLBACKS = ("auto", "python")


@dataclass
class SolverOptions:
    """Integrator settings. ``atol_scale`` times each state's typical size is its absolute tolerance
    (typical sizes: 1 MPa, 1e-4 m^3/s, 10 mm, 0.1 m/s, 1 mm of spool lift).

    ``max_order`` bounds CVODE's BDF order (2: A-stable, see the module docstring); ``backend``
    picks the right-hand side (``numba``: the compiled kernel of :mod:`hisnet.assembly.compiled`, ``numpy``:
    :meth:`hisnet.assembly.system.System.rhs`, ``auto``: numba where it is installed and covers the
    circuit); ``linear_solver`` CVODE's (``auto``, the default: the sparse LU of
    :mod:`hisnet.run.sparselu` where CVODE is driven from C, :mod:`hisnet.run.native`, else
    ``band``; ``band``: LU of a band after reordering the states, see :func:`band_order`;
    ``dense``). ``steps_per_cycle`` bounds CVODE's step to that
    fraction of the period of the vehicle's fastest mechanical mode (:func:`cycle_step`; 0: no
    bound besides ``max_step``). ``trace_steps`` records which state limited each of CVODE's
    steps where CVODE is driven from C (:func:`step_limits`; the run is the same, slower by the
    Python in each step), into ``RunStats.step_limits``.
    """

    method: str = "CVODE"
    rtol: float = 1e-4
    atol_scale: float = 1e-4
    max_step: float = float("inf")
    max_order: int = 2
    backend: str = "auto"
    linear_solver: str = "auto"
    steps_per_cycle: float = 80.0
    callbacks: str = "auto"
    trace_steps: bool = False

    @classmethod
    def from_circuit(cls, circuit, **overrides) -> SolverOptions:
        keys = (
            "method",
            "rtol",
            "atol_scale",
            "max_step",
            "max_order",
            "backend",
            "linear_solver",
            "steps_per_cycle",
            "callbacks",
            "trace_steps",
        )
        base = {k: circuit.solver[k] for k in keys if k in circuit.solver}
        base.update({k: v for k, v in overrides.items() if v is not None})
        return cls(**base)


@dataclass
class RunStats:
    method: str
    backend: str = "numpy"
    nfev: int = 0
    njev: int = 0
    nlu: int = 0
    steps: int = 0
    segments: int = 0
    #: segments CVODE handed to Radau when a closed circuit lost fluid mass (see _MassGuard)
    fallbacks: int = 0
    fallback_times: list = field(default_factory=list)
    wall_s: float = 0.0
    success: bool = False
    status: str = "running"  # "success", "failed", "interrupted"
    message: str = ""
    t_reached: float = 0.0
    #: how well the run kept its invariants (see :func:`check_invariants`)
    invariants: dict = field(default_factory=dict)
    #: with ``SolverOptions.trace_steps``: which states limited the steps (:func:`step_limits`)
    step_limits: dict = field(default_factory=dict)
    #: the traced steps' end times, sizes and limiting states (system indices), gathered from each
    #: segment's stepper for :func:`step_limits`; not part of :meth:`as_dict`
    step_trace: tuple = field(default_factory=lambda: ([], [], []), repr=False)
    #: the node pressures (Pa) of the output samples, as the checks recovered them, for the run's
    #: channels to reuse (:meth:`hisnet.results.Result.from_states`); not part of :meth:`as_dict`
    pressures: np.ndarray | None = field(default=None, repr=False)

    def as_dict(self) -> dict:
        out = asdict(replace(self, step_trace=(), pressures=None))  # the trace's lists are not copied
        del out["step_trace"], out["pressures"]
        return out


def _output_grid(t_end: float, dt: float) -> np.ndarray:
    n = int(np.floor(t_end / dt + 1e-9))
    grid = np.arange(n + 1) * dt
    if t_end - grid[-1] > 1e-12:
        grid = np.append(grid, t_end)
    return grid


def diverged_state(system, y, dy=None) -> tuple[str, float]:
    """Name and value of the state that is non-finite or, failing that, changing fastest."""
    bad = ~np.isfinite(y)
    if bad.any():
        i = int(np.argmax(bad))
        return system.layout.names[i], float(y[i])
    if dy is not None and np.all(np.isfinite(dy)):
        i = int(np.argmax(np.abs(dy) / system.layout.typical_array()))
    else:
        i = int(np.argmax(~np.isfinite(dy))) if dy is not None else 0
    return system.layout.names[i], float(y[i])


def state_origin(system, name: str) -> str:
    """Where the component owning state ``name`` is declared: ``"nodes.acc1, file:line:col"``."""
    c = system.circuit
    el = system.element_of(name)
    if el is None:
        return "vehicle.body" if name.startswith("body.") else name
    line, col = el.where()
    where = f"{c.file or '<circuit>'}:{line}:{col}" if line else (c.file or "<circuit>")
    return f"{el.path}, {where}"


def divergence_message(system, t: float, y, dy=None) -> str:
    """What went non-finite (or, failing that, changed fastest) at time ``t``, and where it is declared."""
    names = system.layout.names
    bad_y = ~np.isfinite(y)
    if bad_y.any():
        i = int(np.argmax(bad_y))
        what = f"state {names[i]} became {y[i]}"
    elif dy is not None and not np.all(np.isfinite(dy)):
        i = int(np.argmax(~np.isfinite(dy)))
        what = f"the rate of state {names[i]} became {dy[i]} (state {y[i]:.6g})"
    else:
        name, value = diverged_state(system, y, dy)
        i = names.index(name)
        what = f"state {name} = {value:.6g} changed fastest"
    return f"{what} at t = {t:.6g} s ({state_origin(system, names[i])})"


def _safe_rates(fun, t, y):
    try:
        with np.errstate(all="ignore"):
            return np.asarray(fun(t, y), dtype=float)
    except (ArithmeticError, ValueError):
        return np.full_like(y, np.nan)


def rhs_backend(system, backend: str = "auto"):
    """The compiled kernel for ``system`` (:class:`hisnet.assembly.compiled.CompiledRHS`), or None for the
    numpy right-hand side. ``auto`` falls back to numpy when numba is missing or the circuit holds a
    component the kernel does not cover; ``numba`` then refuses with the reason."""
    if backend not in BACKENDS:
        raise SolveError(f"unknown right-hand-side backend {backend!r}; choose one of {', '.join(BACKENDS)}")
    if backend == "numpy":
        return None
    kernel = getattr(system, "_compiled_rhs", None)
    if kernel is None:
        from hisnet.assembly import compiled

        try:
            kernel = compiled.compile_system(system)
            _warm_up_logged(system, kernel)
        except compiled.NotCompilable as exc:
            if backend == "numba":
                raise SolveError(f"the numba backend cannot run this circuit: {exc}") from None
            kernel = False
        system._compiled_rhs = kernel
    return kernel or None


def handling_system(system):
    """``system`` with the rolled body's weight moment ``m_s g h' phi`` switched on (the roll-axis
    model's, :mod:`hisnet.physics.vehicle`): a shallow copy sharing the assembly, with its own mechanics
    and, when the system has one, its own compiled kernel. Cached on ``system``; ``system`` itself
    when it has no roll axis or is such a copy already."""
    mech = system.mech
    if not mech.weight_roll_coefficient or mech.roll_gravity == mech.weight_roll_coefficient:
        return system
    cached = getattr(system, "_handling_system", None)
    if cached is not None:
        return cached
    out = copy.copy(system)
    out.mech = copy.copy(mech)
    out.mech.roll_gravity = mech.weight_roll_coefficient
    out._fastest_mode = None
    kernel = rhs_backend(system, "auto")
    out._compiled_rhs = kernel.with_roll_gravity(mech.weight_roll_coefficient) if kernel is not None else False
    system._handling_system = out
    return out


def _warm_up_logged(system, kernel) -> None:
    """:func:`_warm_up`, saying so through the ``hisnet`` logger when numba has to compile the
    kernel (once per machine and hisnet version: some 15-25 s, with CVODE's C callbacks of
    :mod:`hisnet.run.native`, compiled here too) rather than load it from its cache."""
    from hisnet.assembly import compiled, jitcache

    cached = compiled.kernel_is_cached()
    if not cached:
        log.info(
            "compiling the right-hand side with numba: once per machine and hisnet version, some 15-25 s "
            "(cached in %s)",
            jitcache.configure(),
        )
    start = _time.perf_counter()
    _warm_up(system, kernel)
    if not cached and native.available() is None:
        native._callbacks()  # compiled now, inside the time the note announces
    if not cached:
        log.info("compiled in %.1f s; later runs load it from the cache", _time.perf_counter() - start)


def _warm_up(system, kernel) -> None:
    """Call each compiled function CVODE uses once, so that numba loads them from its cache (some
    0.2 s in a new process) here, with the kernel, and not inside the first run's timing."""
    n = system.n_states
    y = system.initial_state()
    y.flags.writeable = False  # SUNDIALS hands its vectors over read-only: numba types them apart
    f_ext, q_src = np.zeros(system.mech.n), np.zeros(len(system.source_names))
    view = kernel.ordered(np.arange(n))
    f = np.empty(n)
    view.rhs_into(0.0, y, f, f_ext, q_src)
    f.flags.writeable = False
    view.jacobian_into(0.0, y, f, np.zeros((n, n)), f_ext, q_src)


class _Inputs:
    """The loads, source flows and road input of one integration segment (between two input
    discontinuities). Inputs that cannot change inside the segment are evaluated once."""

    def __init__(self, system, scenario, ta: float, tb: float, packed_road=None):
        self.tm = tm = 0.5 * (ta + tb)
        #: the road as CVODE's C callbacks read it (hisnet.run.native.pack_road, once a run), or None
        self.packed_road = packed_road
        self.scenario = scenario
        self.names = system.source_names
        self.corners = system.mech.corner_names
        self.f_ext = scenario.generalised_loads(tm, system.mech.n)
        # loads that change inside the segment (a lateral acceleration's ramp or sine) are read at each time
        self.steady_loads = not (hasattr(scenario, "loads_vary") and scenario.loads_vary())
        self.n_dof = system.mech.n
        self.steady_flows = not any(n in scenario.flows for n in self.names)
        self.q_src = scenario.source_flows(tm, self.names, tm) if self.steady_flows else None
        self.flat = not scenario.road

    def loads(self, t):
        return self.f_ext if self.steady_loads else self.scenario.load_input(t, self.n_dof, self.tm)

    def flows(self, t):
        return self.q_src if self.steady_flows else self.scenario.source_flows(t, self.names, self.tm)

    def road(self, t):
        return None if self.flat else self.scenario.road_input(t, self.corners, self.tm)


class _StepCounter:
    """CVODE's accepted and retried steps, from the times of its right-hand-side calls (``count(t)``
    at each; true when the call opens a step after an accepted one).

    Every step attempt starts with a call at its new time ``t_n + h``; the Newton iterations and
    CVODE's own difference quotients keep that time, and a retry after a failed attempt goes back
    to a shorter step. So a call later than the last one opens a step after an accepted one
    (``accepted``: that step's time), and one earlier starts a retry. The count is high by the
    start-up calls of CVODE's first-step estimate, one to three a segment: 8,575 against CVODE's
    8,571 on the half car's ``roll_50kNm``, 23,229 against 23,225 on the full car's
    ``roll_100kNm`` (CVODE's own count read from a loop of its ``onestep`` mode)."""

    def __init__(self, t0: float):
        self.steps = self.rejected = 0
        self.accepted = self._last = t0  # the first call, at t0, opens no step

    def __call__(self, t: float) -> bool:
        last, self._last = self._last, t
        if t > last:
            self.steps += 1
            self.accepted = last
            return True
        if t < last:
            self.rejected += 1
        return False


class _CvodeStepper(native.SegmentOutputs):
    """SUNDIALS CVODE (through scikit-sundae) behind the step-by-step interface of scipy's
    ``OdeSolver``: ``step()``, ``t``, ``y``, ``status``, ``sample(ts)`` and the counters.

    Each ``step()`` advances to the next output time of ``grid`` (CVODE's normal mode: it steps
    past it and interpolates), or to the segment end ``t_bound``, which it never passes. Why not
    one internal step a call (``onestep``): each call of scikit-sundae costs some 20-60 us of
    Python around CVODE (a result object, the stop time set and cleared), as much as the step
    itself on the half car, and after an interpolated sample CVODE's next ``onestep`` call returns
    the step it already returned without taking one, so that a count of the calls overstated the
    steps (by the number of samples: 11,178 counted for 8,571 taken on the half car's
    ``roll_50kNm``). ``perm`` is the order in which CVODE sees the states (``rhs_into``,
    ``jac_into`` and ``pattern`` are in that order); ``t``, ``y`` and ``sample`` are in the
    system's order.

    ``steps`` is CVODE's accepted steps, counted from the times of its right-hand-side calls
    (:class:`_StepCounter`), which scikit-sundae does not report."""

    def __init__(self, rhs_into, jac_into, t0, y0, t_bound, opts, atol, pattern, linear, perm, max_step, grid, bad):
        from sksundae.cvode import CVODE

        self.nfev_outside = 0  # rhs calls made by our own Jacobian, which CVODE does not count
        self._count = count = _StepCounter(t0)

        def counted(tt, ycv, out):
            if count(tt) and bad and count.accepted > bad["t"]:
                bad.clear()  # an accepted step has passed the earliest non-finite rate
            rhs_into(tt, ycv, out)

        options = dict(
            method="BDF",
            rtol=opts.rtol,
            atol=np.asarray(atol)[perm],
            max_order=opts.max_order,
            max_num_steps=1_000_000,
            max_step=max_step if np.isfinite(max_step) else 0.0,
            linsolver=linear,
        )
        if jac_into is None:  # CVODE's difference quotients over the pattern (sksundae's grouped routine)
            options["sparsity"] = pattern
        if linear == "band":  # ``pattern`` is already in CVODE's order
            lower, upper = half_bandwidths(pattern, np.arange(pattern.shape[0]))
            options.update(lband=lower, uband=upper)
        if jac_into is not None:
            options["jacfn"] = jac_into
        self._perm, self._iperm = perm, np.argsort(perm)
        self._cv = CVODE(counted, **options)
        r = self._cv.init_step(t0, np.asarray(y0, dtype=float)[perm])
        if not r.success:
            raise RuntimeError(r.message)
        self._start(t0, y0, t_bound, grid)
        self.nfev = self.njev = self.nlu = 0

    @property
    def steps(self) -> int:
        return self._count.steps

    def step(self):
        target = self._targets[self._next]
        r = self._cv.step(target, method="normal", tstop=self.t_bound)
        self.nfev, self.njev = int(r.nfev), int(r.njev)
        if not r.success:
            self.status = "failed"
            return r.message
        self._reached(r.t, r.y[self._iperm], target)
        return None

    def _interpolate(self, tk: float) -> np.ndarray:
        r = self._cv.step(tk)
        if not r.success:  # never a sample CVODE could not give
            raise RuntimeError(f"CVODE could not interpolate t = {tk:.9g} s: {r.message}")
        return r.y[self._iperm]


#: the steppers that drive CVODE (through scikit-sundae, or directly) and count their own steps
_CVODE_STEPPERS = (_CvodeStepper, native.NativeCvodeStepper)


def cycle_step(system, steps_per_cycle: float) -> float:
    """The largest step that puts ``steps_per_cycle`` steps in a period of the vehicle's fastest
    undamped mechanical mode (springs and tyres, :meth:`hisnet.physics.vehicle.Mechanics.stiffness_matrix`;
    about 10.6 Hz, wheel hop, on the paper's cars), or infinity for 0.

    Why: BDF2 (CVODE at order 2) lags the phase of an oscillation by about ``(omega*h)^2/3`` of its
    frequency and damps it by about ``(omega*h)^4/4`` a step. Where nothing else limits the step
    (the slow ring-down after a pulse, which the effective stiffness and damping are fitted to), its
    error control lets ``h`` grow tenfold, and the phase error builds up over the ring-down. The
    default, 80 steps per wheel-hop period (1.2 ms on the
    paper's cars), holds a lightly damped mode over a whole record: on the Table 1 half car without
    hydraulics, whose roll mode rings for the 3 s of a roll pulse, body roll stays within 5.1e-4 of
    its peak of the exact solution (40 steps: 2.0e-3, 60: 9.0e-4;
    ``tests/validation/test_long_record.py``), and the half car's roll ring-down after 1 s stays
    within 0.2 % of that tail's amplitude of a tight run's, where without the bound it departs
    five times as far and more (``tests/unit/test_cvode.py``). The shipped cars' hydraulics damp their modes
    more: at 40 steps their roll records were already within 3e-5 (half car) and 2.9e-4 (full car)
    of a tight run; from 20 to 80 steps per period the full car's steps rise by 8 %, steadily
    (``python tools/bench.py --steps-per-cycle``, docs/benchmarks.md)."""
    if not steps_per_cycle:
        return float("inf")
    f = getattr(system, "_fastest_mode", None)
    if f is None:
        from scipy.linalg import eigh

        mech = system.mech
        lam = eigh(mech.stiffness_matrix(), mech.mass_matrix(), eigvals_only=True)
        f = system._fastest_mode = float(np.sqrt(max(lam.max(), 0.0)) / (2.0 * np.pi))
    return float("inf") if f <= 0 else 1.0 / (steps_per_cycle * f)


def half_bandwidths(pattern, perm) -> tuple[int, int]:
    """Lower and upper half-bandwidths of ``pattern`` with its states in the order ``perm``."""
    iperm = np.argsort(perm)
    coo = pattern.tocoo()
    r, c = iperm[coo.row], iperm[coo.col]
    return int(max(0, (r - c).max(initial=0))), int(max(0, (c - r).max(initial=0)))


def _spectral_orders(sym) -> list[np.ndarray]:
    """The states sorted by the Fiedler vector of the pattern's graph (the Laplacian's eigenvector
    of its second smallest eigenvalue), both ways: the classic spectral envelope-reducing order
    (Barnard, Pothen and Simon, "A spectral algorithm for envelope reduction of sparse matrices",
    Numer. Linear Algebra Appl. 2, 1995). None for a graph of more than one component."""
    from scipy.sparse import csgraph

    n = sym.shape[0]
    adj = (sym != 0).astype(float).tocsr()
    adj.setdiag(0.0)
    adj.eliminate_zeros()
    if n < 3 or csgraph.connected_components(adj, directed=False)[0] != 1:
        return []
    lap = csgraph.laplacian(adj)
    try:
        if n <= SPECTRAL_DENSE_MAX:
            _, vecs = np.linalg.eigh(lap.toarray())
            fiedler = vecs[:, 1]
        else:
            from scipy.sparse.linalg import eigsh

            # shift-invert about a point just below 0: the two smallest eigenvalues, 0 and the Fiedler value
            v0 = np.random.default_rng(0).random(n)  # seeded: the same order every time
            vals, vecs = eigsh(lap.tocsc(), k=2, sigma=-1e-3, which="LM", v0=v0)
            fiedler = vecs[:, int(np.argsort(vals)[1])]
    except (np.linalg.LinAlgError, RuntimeError, ValueError):
        return []
    order = np.argsort(fiedler, kind="stable")
    return [order, order[::-1].copy()]


def band_order(pattern, tries: int = BAND_TRIES) -> np.ndarray:
    """The states in an order that turns the Jacobian's ``pattern`` into a narrow band:
    ``pattern[perm][:, perm]`` has the fewest band LU operations (``l*(l+u)`` for lower and upper
    half-bandwidths ``l``, ``u``) among the spectral orders (:func:`_spectral_orders`) and the
    reverse Cuthill-McKee orders of the pattern's graph started from the given order and from
    ``tries`` seeded shuffles of it (RCM's result depends on the order it meets ties in). The
    spectral order wins on the shipped cars: half-bandwidths 15/17 of 152 states on the half car
    (RCM 15/19), 35/37 of 346 on the full car (52/64) and 52/52 of 538 on the three-axle car
    (94/109): a hub (the body) joined to long chains (the lines) is what RCM's level sets widen on
    (``tests/unit/test_cvode.py``)."""
    from scipy.sparse.csgraph import reverse_cuthill_mckee

    n = pattern.shape[0]
    sym = (pattern + pattern.T).tocsr()
    rng = np.random.default_rng(0)
    candidates = _spectral_orders(sym)
    for k in range(tries + 1):
        start = np.arange(n) if k == 0 else rng.permutation(n)
        shuffled = sym[start][:, start]
        candidates.append(start[np.asarray(reverse_cuthill_mckee(shuffled, symmetric_mode=True), dtype=int)])
    best, best_cost = None, None
    for perm in candidates:
        lower, upper = half_bandwidths(pattern, perm)
        cost = lower * (lower + upper)
        if best_cost is None or cost < best_cost:
            best, best_cost = perm, cost
    return best


def integrate_scenario(system, scenario, options: SolverOptions | None = None, y0=None, progress=None):
    """Integrate; returns (t_out, Y_out, stats). Y_out rows are states at the output times."""
    opts = options or SolverOptions()
    if opts.method not in METHODS:
        raise SolveError(f"unknown integration method {opts.method!r}; choose one of {', '.join(METHODS)}")
    if opts.linear_solver not in LINEAR_SOLVERS:
        raise SolveError(f"unknown linear solver {opts.linear_solver!r}; choose one of {', '.join(LINEAR_SOLVERS)}")
    if opts.callbacks not in CALLBACKS:
        raise SolveError(f"unknown callbacks {opts.callbacks!r}; choose one of {', '.join(CALLBACKS)}")
    kernel = rhs_backend(system, opts.backend)
    if kernel is not None:
        kernel.forget()  # the same run to the last bit whatever the kernel computed before it
    rhs = system.rhs if kernel is None else kernel.rhs
    from hisnet.assembly.operating import start_state  # the scenario's `start`: rest, or steady (a given y0 wins)

    y = start_state(system, scenario, rhs) if y0 is None else np.array(y0, dtype=float)
    grid = _output_grid(scenario.end_time, scenario.output_interval)
    Y = np.full((len(grid), len(y)), np.nan)
    Y[0] = y
    pos = {"filled": 1, "t": 0.0}  # samples written and time reached, kept when a step fails
    stats = RunStats(method=opts.method, backend="numba" if kernel is not None else "numpy")
    atol = system.atol(opts.atol_scale)
    sparsity = system.jac_sparsity()
    pattern = kernel.jac_pattern if kernel is not None else sparsity.tocsc()
    pattern.sort_indices()
    linear = opts.linear_solver
    if linear == "auto":
        linear = "band"
    edges = [0.0] + scenario.breakpoints() + [scenario.end_time]
    guard = _MassGuard(system, opts.rtol, kernel) if opts.method == "CVODE" else None
    t0_wall = _time.perf_counter()
    solver = None
    bad: dict = {}
    try:
        first = _Inputs(system, scenario, 0.0, edges[1])
        callbacks_c = kernel is not None and opts.callbacks == "auto"
        packed_road = native.pack_road(scenario, system.mech.corner_names) if callbacks_c else None
        dy0 = _safe_rates(lambda tt, yy: system.rhs(tt, yy, first.f_ext, first.flows(tt), first.road(tt)), 0.0, y)
        if not (np.all(np.isfinite(y)) and np.all(np.isfinite(dy0))):
            stats.status = "failed"
            stats.message = "the initial state is not finite: " + divergence_message(system, 0.0, y, dy0)
            raise _Stop
        for ta, tb in zip(edges[:-1], edges[1:]):
            if tb <= ta:
                continue
            inp = _Inputs(system, scenario, ta, tb, packed_road)

            def fun(tt, yy, inp=inp):
                dy = rhs(tt, yy, inp.loads(tt), inp.flows(tt), inp.road(tt))
                if not bad and not np.isfinite(dy).all():  # the first non-finite rate since the last step
                    bad.update(t=tt, y=np.array(yy), dy=np.array(dy))
                return dy

            def failure(solver=None, fun=fun):
                """Where it went non-finite: the first bad rate of the failed step, else the current state."""
                if bad:
                    return divergence_message(system, bad["t"], bad["y"], bad["dy"])
                return divergence_message(system, solver.t, solver.y, _safe_rates(fun, solver.t, solver.y))

            def scipy_solver(t_start, y_start, method, fun=fun, tb=tb):
                kwargs = dict(rtol=opts.rtol, atol=atol, max_step=opts.max_step)
                if method in ("BDF", "Radau"):
                    kwargs["jac_sparsity"] = sparsity
                from scipy import integrate

                return _started(stats, bad, t_start, getattr(integrate, method), fun, t_start, y_start, tb, **kwargs)

            if kernel is not None:  # warm pressure recovery for CVODE only (CompiledRHS.warm_start)
                kernel.warm_start(opts.method == "CVODE")
            if opts.method == "CVODE":
                args = (system, kernel, inp, fun, bad, ta, y, tb, opts, atol, pattern, linear, grid)
                solver = _started(stats, bad, ta, _cvode_stepper, *args)
            else:
                solver = scipy_solver(ta, y, opts.method)
            stats.segments += 1
            y_end = y
            check = guard if isinstance(solver, _CVODE_STEPPERS) else None
            if check is not None:
                check.start(ta, y, pos["filled"])
            while True:
                try:
                    y_end = _advance(solver, system, stats, Y, grid, pos, bad, failure, progress, check)
                    break
                except _Rollback:
                    # CVODE accepted steps that lost fluid mass: Radau takes over from the last
                    # sample that held it, to the end of this segment
                    _count(stats, solver)
                    solver = None  # counted: a failing start of Radau must not count it again
                    t_good, y_good, pos["filled"] = check.t_good, check.y_good, check.filled_good
                    Y[pos["filled"] :] = np.nan
                    bad.clear()  # CVODE's trial rates are not Radau's
                    stats.fallbacks += 1
                    stats.fallback_times.append(round(float(check.t_bad), 6))
                    if kernel is not None:
                        kernel.warm_start(False)
                    solver, check = scipy_solver(t_good, y_good, "Radau"), None
            _count(stats, solver)
            solver = None
            y = y_end
        stats.status = "success"
        stats.success = True
    except _Stop:
        _count(stats, solver)
    except KeyboardInterrupt:
        _count(stats, solver)
        stats.status = "interrupted"
        stats.message = f"interrupted by the user at t = {pos['t']:.6g} s"
    finally:
        if kernel is not None:
            kernel.warm_start(False)  # the kernel's other users (steady states, checks) start cold
    stats.wall_s = _time.perf_counter() - t0_wall
    if opts.trace_steps:
        bound = min(opts.max_step, cycle_step(system, opts.steps_per_cycle))
        stats.step_limits = step_limits(system.layout, *stats.step_trace, stats.steps, bound)
    filled = pos["filled"]
    stats.t_reached = float(grid[filled - 1]) if stats.status != "success" else scenario.end_time
    if filled > 0:
        with np.errstate(all="ignore"):
            if system.n_p:
                stats.pressures = system.pressures(Y[:filled]) if kernel is None else kernel.pressures(Y[:filled])
            stats.invariants, broken = check_invariants(
                system, scenario, grid[:filled], Y[:filled], kernel, stats.pressures
            )
        if broken and stats.status == "success":
            stats.status, stats.success = "failed", False
            stats.message = broken
    return grid[:filled], Y[:filled], stats


#: what a step (or an integrator's start) raises when the rates or the linear algebra fail: the
#: run fails with the samples before, it does not crash
_STEP_ERRORS = (ArithmeticError, ValueError, np.linalg.LinAlgError, RuntimeError)


def _started(stats, bad, t_start, make, *args, **kwargs):
    """``make(*args, **kwargs)``, the integrator of a segment starting at ``t_start``; its first
    rates (its initial step's trial) failing as a step's would ends the run as a failure
    (:func:`_advance`), not a crash."""
    try:
        with np.errstate(all="ignore"):
            return make(*args, **kwargs)
    except _STEP_ERRORS as exc:
        stats.status = "failed"
        where = f" (first non-finite rate at t = {bad['t']:.6g} s)" if bad else ""
        stats.message = f"integrator failed starting at t = {t_start:.6g} s{where} ({type(exc).__name__}: {exc})"
        raise _Stop from None


def check_invariants(system, scenario, t, Y, kernel=None, P=None) -> tuple[dict, str | None]:
    """How well the states ``Y`` at times ``t`` keep the physics, and what broke (None: nothing).

    * ``mass_error``: the largest relative error of a fluid circuit's mass, counting the mass that
      left through its reservoirs and flow sources (open circuits too), and ``node_mass_error``: of a
      node's mass state against ``V(p)/v(p)`` at its recovered pressure; beyond ``MASS_TOL`` the run
      failed.
    * ``p_min`` (Pa, absolute), its node and time: below zero the cavity model has left its range
      (a cavity some ``p_v/CAVITY_STIFFNESS`` times the node's liquid volume) and the run failed.
    * ``energy_residual``: for a system without boundaries, the largest rise of the stored energy
      above the work put in by the loads and the road (both from the output samples), relative to
      the larger of the two; above ``ENERGY_TOL`` a passive system created energy and the run failed.
      None where boundaries exchange energy unaccounted here.

    ``kernel`` (a :class:`hisnet.assembly.compiled.CompiledRHS` of ``system``, or None) recovers the pressures
    of every sample in compiled code (some 7x faster than numpy's; the two agree to 1e-11, the
    recovery's own tolerance). ``P``: those pressures, when the caller holds them.
    """
    out: dict = {}
    problems = []
    names = system.node_names
    if system.n_p:
        if P is None:
            P = system.pressures(Y) if kernel is None else kernel.pressures(Y)
        mb = system.mass_balance(Y, P)
        k = int(np.argmax(mb["circuit"]))
        out["mass_error"] = float(mb["circuit"][k])
        j = int(np.argmax(mb["node"]))
        out["node_mass_error"] = float(mb["node"][j])
        if not out["mass_error"] <= MASS_TOL:
            members = ", ".join(system.circuit_members[k][:3])
            problems.append(f"fluid circuit {k} ({members}) lost {100 * out['mass_error']:.3g} % of its mass")
        if not out["node_mass_error"] <= MASS_TOL:
            problems.append(f"node {names[j]}'s mass is {100 * out['node_mass_error']:.3g} % off its pressure's")
        bad = ~np.isfinite(P)
        if bad.any():
            r, c = np.argwhere(bad)[0]
            problems.append(f"node {names[c]}'s pressure has no solution at t = {t[r]:.6g} s")
            P = np.where(bad, np.inf, P)
        r, c = np.unravel_index(int(np.argmin(P)), P.shape)
        out["p_min"], out["p_min_node"], out["p_min_time"] = float(P[r, c]), names[c], float(t[r])
        if P[r, c] < 0.0:
            problems.append(
                f"node {names[c]} reached an absolute pressure of {P[r, c] / 1e3:.4g} kPa at t = {t[r]:.6g} s "
                "(a cavity beyond the model's range)"
            )
    out["energy_residual"] = None
    # reservoirs (even between two of them, with no pressure node at all) and flow sources do
    # work that the stored energy does not count
    boundaries = len(system.bnd_node) or len(system.p_fixed) or len(system.source_names)
    if not boundaries and len(t) > 1:
        out["energy_residual"] = res = _energy_residual(system, scenario, t, Y, P if system.n_p else None)
        if res > ENERGY_TOL:
            problems.append(f"the stored energy rose {100 * res:.3g} % above the work put in (a passive system)")
    return out, ("invariant broken: " + "; ".join(problems)) if problems else None


def _energy_residual(system, scenario, t, Y, P=None) -> float:
    """Largest ``E(t) - E(0) - W(t)`` over ``max(|E|, |W|)`` at up to ``ENERGY_SAMPLES`` of
    the samples: ``W`` sums the loads' work ``f(t_mid) . dq`` over each output interval and the
    road's power (tyre force times road velocity) by the trapezoidal rule."""
    mech = system.mech
    n = mech.n
    q, v = Y[:, system.mq], Y[:, system.mv]
    mid = 0.5 * (t[1:] + t[:-1])
    f_mid = np.array([scenario.generalised_loads(float(tm), n) for tm in mid])
    work = np.concatenate([[0.0], np.cumsum(np.sum(f_mid * np.diff(q, axis=0), axis=1))])
    roads = road_record(scenario, t, mech.corner_names)
    if roads is not None:
        zr, zr_dot = roads
        tyre = mech.k_t * (zr - q[:, mech.wheel]) + mech.c_t * (zr_dot - v[:, mech.wheel])
        power = np.sum(tyre * zr_dot, axis=1)
        work = work + np.concatenate([[0.0], np.cumsum(0.5 * (power[1:] + power[:-1]) * np.diff(t))])
    else:
        roads = None
    pick = np.unique(np.linspace(0, len(t) - 1, min(len(t), ENERGY_SAMPLES)).astype(int))
    picked = None if roads is None else (roads[0][pick], roads[1][pick])
    energy = system.energy(Y[pick], picked, None if P is None else P[pick])["total"]
    rise = energy - energy[0] - work[pick]
    # relative to the energy the system holds or is given: an undamped ring's E - E(0) is the
    # integrator's noise alone and no scale for it
    scale = max(float(np.max(np.abs(energy))), float(np.max(np.abs(work))), 1e-12)
    return float(np.max(rise) / scale) if np.all(np.isfinite(rise)) else float("inf")


def _advance(solver, system, stats, Y, grid, pos, bad, failure, progress, check):
    """Step ``solver`` to the end of its segment, writing the output samples it passes into ``Y``
    (``pos["filled"]`` of them are written, ``pos["t"]`` is the time reached: both stay current
    when a step fails); returns the last state. Raises _Stop on a failure, _Rollback when
    ``check`` (a :class:`_MassGuard`, or None) finds a closed circuit's fluid mass lost."""
    y_end = solver.y
    with np.errstate(all="ignore"):
        while solver.status == "running":
            try:
                message = solver.step()
            except _STEP_ERRORS as exc:
                stats.status = "failed"
                what = f"{type(exc).__name__}: {exc}"
                stats.message = failure(solver) + f"; integrator failed at t = {solver.t:.6g} s ({what})"
                raise _Stop from None
            if solver.status == "failed":
                stats.status = "failed"
                stats.message = failure(solver) + f"; integrator failed at t = {solver.t:.6g} s: {message}"
                raise _Stop
            if bad and (solver.t > bad["t"] or "times" not in bad):
                bad.clear()  # CVODE's trials: only once a step has passed the earliest bad rate
            if not isinstance(solver, _CVODE_STEPPERS):  # a CVODE stepper counts its own
                stats.steps += 1
            if not np.isfinite(solver.y).all():
                stats.status = "failed"
                stats.message = divergence_message(system, solver.t, solver.y)
                raise _Stop
            t = pos["t"] = solver.t
            y_end = solver.y
            filled = pos["filled"]
            if filled < len(grid) and grid[filled] <= t:  # output samples passed by this step
                hi = pos["filled"] = _write_samples(solver, stats, Y, grid, filled, t)
                if check is not None:
                    check.sample(grid, Y, hi)
            if progress is not None:
                progress(t)
    if check is not None:
        check.end(pos["t"], y_end, pos["filled"])
    return y_end


def _write_samples(solver, stats, Y, grid, filled: int, t: float) -> int:
    """Write into ``Y`` the output samples from ``grid[filled]`` to the step's time ``t``, and
    return how many are written then. Raises _Stop when CVODE cannot interpolate."""
    if grid[filled] == t and (filled + 1 == len(grid) or grid[filled + 1] > t):
        Y[filled] = solver.y  # the usual CVODE step: to the next output time, exactly
        return filled + 1
    hi = int(np.searchsorted(grid, t, side="right"))
    ts = grid[filled:hi]
    if isinstance(solver, _CVODE_STEPPERS):
        try:
            Y[filled:hi] = solver.sample(ts)
        except RuntimeError as exc:
            stats.status = "failed"
            stats.message = f"integrator failed at t = {solver.t:.6g} s ({exc})"
            raise _Stop from None
    else:
        dense = solver.dense_output()
        Y[filled:hi] = dense(ts).T if len(ts) > 1 else dense(ts[0])[None, :]
    return hi


class _Rollback(Exception):
    pass


class _MassGuard:
    """The fluid mass of every circuit (with what left through its reservoirs and flow sources),
    which the equations conserve exactly, and the existence of every node's pressure, checked on
    CVODE's output every ``every`` samples (a direct run's batch, :data:`hisnet.run.native.BATCH`)
    and at each segment end.

    Why: CVODE's modified Newton iteration keeps a Jacobian over many steps and judges convergence
    by the size of its corrections. Where a node's compliance collapses within a step (an
    accumulator emptying: dm/dp falls some 1e5-fold across its 2 % band) a stale Jacobian gives
    corrections too small to notice, and a step can be accepted that does not satisfy the
    equations (seen on the half car with its accumulator precharged to 1.6 MPa, when the states
    were pressures: a circuit lost 73 % of its fluid). With mass states the balance holds to
    round-off by construction; a loss beyond ``MASS_TOL`` (or a node whose pressure has no solution)
    still rolls the segment back to the last sample that held the mass, and Radau takes over to its
    end."""

    def __init__(self, system, rtol: float, kernel=None, every: int = native.BATCH):
        self.system = system
        if kernel is None:
            self.pressures_exist = lambda y: bool(np.all(np.isfinite(system.pressures(y))))
        else:
            self.pressures_exist = lambda y: kernel.pressures_exist(np.ascontiguousarray(y, dtype=float))
        self._mass, self._mass0 = system.mass_map() if system.n_p else (None, None)
        self.every = every
        self.tol = MASS_TOL  # not rtol's multiple: at rtol 0.1 that allowed 500 % (issue 13)
        self.m0 = None

    @property
    def active(self) -> bool:
        return bool(self.system.n_p)

    def _total(self, y):
        """Each circuit's mass held plus the mass that left through its boundaries (kg)."""
        return self._mass @ y + self._mass0

    def _holds(self, y) -> bool:
        m = self._total(y)
        if self.m0 is None:
            self.m0 = m
        drift = np.abs(m - self.m0)
        return bool((drift <= self.tol * np.abs(self.m0)).all()) and self.pressures_exist(y)

    def start(self, t, y, filled):
        self.t_good, self.y_good, self.filled_good = t, np.array(y), filled
        self.last = filled
        if self.m0 is None and self.active:
            self._holds(y)

    def sample(self, grid, Y, filled):
        if not self.active or filled - self.last < self.every:
            return
        self.last = filled
        k = filled - 1
        if self._holds(Y[k]):
            self.t_good, self.y_good, self.filled_good = float(grid[k]), Y[k].copy(), filled
        else:
            self.t_bad = float(grid[k])
            raise _Rollback

    def end(self, t, y, filled):
        if self.active and not self._holds(y):
            self.t_bad = float(t)
            raise _Rollback


def _cvode_stepper(system, kernel, inp, fun, bad, ta, y, tb, opts, atol, pattern, linear, grid):
    """A :class:`_CvodeStepper` for one segment, its right-hand side and Jacobian callbacks bound
    to the segment's inputs: the compiled kernel in CVODE's state order and its grouped
    finite-difference Jacobian, or the numpy right-hand side with CVODE's difference quotients
    over the sparsity pattern. With the band solver CVODE sees the states in :func:`band_order`."""
    n = system.n_states
    max_step = min(opts.max_step, cycle_step(system, opts.steps_per_cycle))
    if linear == "band":
        perm = getattr(system, "_band_order", None)
        if perm is None:
            perm = system._band_order = band_order(pattern)
    else:
        perm = np.arange(n)
    iperm = np.argsort(perm)
    coo = pattern.tocoo()
    cv_pattern = sp.csc_matrix((np.ones(coo.nnz), (iperm[coo.row], iperm[coo.col])), shape=(n, n))

    def non_finite(tt, ycv, out):
        """A non-finite rate: CVODE (which cannot be told so) retries with smaller steps. The
        earliest such rate is kept; once NON_FINITE_TRIES trial times have given one and no
        accepted step has passed it, the run fails there (see the step loop)."""
        if not bad or tt < bad["t"]:
            bad.update(t=tt, y=np.asarray(ycv)[iperm], dy=np.asarray(out)[iperm])
        times = bad.setdefault("times", set())
        times.add(tt)
        if len(times) >= NON_FINITE_TRIES:
            raise _NonFinite

    if kernel is None:
        y_sys = np.empty(n)

        def rhs_into(tt, ycv, out):
            y_sys[perm] = ycv
            out[:] = fun(tt, y_sys)[perm]
            if not np.isfinite(out).all():
                non_finite(tt, ycv, out)

        return _CvodeStepper(rhs_into, None, ta, y, tb, opts, atol, cv_pattern, linear, perm, max_step, grid, bad)

    ordered = kernel.ordered(perm)
    if linear == "band" and opts.callbacks == "auto" and inp.steady_loads and inp.steady_flows:
        road = inp.packed_road
        if (inp.flat or road is not None) and native.available() is None:
            lower, upper = half_bandwidths(cv_pattern, np.arange(n))
            inputs = (inp.f_ext, inp.q_src, None)
            lu = _lu_plan(system, ordered) if opts.linear_solver == "auto" and native.sparse_lu() is None else None
            args = (ordered, inputs, ta, y, tb, opts, atol, lower, upper, max_step, grid, bad, road, lu)
            return native.NativeCvodeStepper(*args)

    def rhs_into(tt, ycv, out):
        if not ordered.rhs_into(tt, ycv, out, inp.loads(tt), inp.flows(tt), inp.road(tt)):
            non_finite(tt, ycv, out)

    def jac_into(tt, ycv, fcv, out):
        ordered.jacobian_into(tt, ycv, fcv, out, inp.loads(tt), inp.flows(tt), inp.road(tt))
        stepper.nfev_outside += kernel.calls_per_jacobian

    stepper = _CvodeStepper(rhs_into, jac_into, ta, y, tb, opts, atol, cv_pattern, linear, perm, max_step, grid, bad)
    return stepper


def _lu_plan(system, ordered) -> dict:
    """The sparse LU's plan (:func:`hisnet.run.sparselu.plan`) of the Jacobian's pattern in CVODE's
    order ``ordered.perm``, made once per system and order."""
    from hisnet.run import sparselu

    plans = system.__dict__.setdefault("_lu_plans", {})
    key = ordered.perm.tobytes()
    if key not in plans:
        plans[key] = sparselu.plan(ordered.rows, ordered.cols, len(ordered.perm))
    return plans[key]


class _Stop(Exception):
    pass


class _NonFinite(ArithmeticError):
    """Raised from CVODE's right-hand-side callback: the rates stayed non-finite (see
    ``_cvode_stepper``)."""

    def __str__(self) -> str:
        return f"the rates stayed non-finite over {NON_FINITE_TRIES} tries with ever smaller steps"


#: states :func:`step_limits` lists, those that limited the most steps first
STEP_LIMITS_TOP = 10


def step_limits(layout, times, sizes, who, steps: int, max_step: float = np.inf, top: int = STEP_LIMITS_TOP) -> dict:
    """Which states limited a run's steps, from the trace of :meth:`hisnet.run.native.NativeCvodeStepper._traced`
    (each accepted step's end time, size and the system index of the state whose weighted local
    error was the largest): ``traced_steps`` and ``untraced_steps`` (those of segments CVODE did
    not take from C, of ``steps`` in all), ``median_step`` (s), ``at_max_step`` (the share of the
    traced steps as long as ``max_step``, the run's bound, :func:`cycle_step` included: the bound
    limited those, not the error), ``kinds`` (each state kind's share of the traced steps that
    the error limited, ``lift_rate`` for the spools' rates, largest first) and ``states``, the ``top`` states that
    limited the most of them, each with its ``steps``, ``share`` (of all traced steps),
    ``median_step`` and ``from``/``to``, the 5th and 95th percentiles of the times of those steps
    (where it limited them).

    Why: the steps of a run follow its fastest events (a spool chattering on its seat, a valve
    closing into a line), and those are seldom where one would guess. CVODE's error test passes
    a step when the weighted RMS norm of its local error estimate is at most one; the state
    contributing the largest term is the one a smaller error there would have let the step grow
    for."""
    t = np.asarray(times, dtype=float)
    h = np.asarray(sizes, dtype=float)
    w = np.asarray(who, dtype=np.int64)
    n = len(t)
    out = {
        "traced_steps": n,
        "untraced_steps": max(int(steps) - n, 0),
        "median_step": None,
        "at_max_step": 0.0,
        "kinds": {},
        "states": [],
    }
    if n == 0:
        return out
    out["median_step"] = float(np.median(h))
    bounded = h >= max_step * (1.0 - 1e-9)
    out["at_max_step"] = float(bounded.mean())
    t, h, w = t[~bounded], h[~bounded], w[~bounded]
    kinds = np.asarray(layout.kinds)[w]
    names, counts = np.unique(kinds, return_counts=True)
    out["kinds"] = {str(k): float(c / n) for k, c in sorted(zip(names, counts), key=lambda kc: -kc[1])}
    per_state = np.bincount(w, minlength=len(layout.names))
    for i in np.argsort(-per_state, kind="stable")[:top]:
        if per_state[i] == 0:
            break
        mine = w == i
        lo, hi = np.percentile(t[mine], [5.0, 95.0])
        out["states"].append(
            {
                "state": layout.names[i],
                "steps": int(per_state[i]),
                "share": float(per_state[i] / n),
                "median_step": float(np.median(h[mine])),
                "from": float(lo),
                "to": float(hi),
            }
        )
    return out


def _count(stats: RunStats, solver) -> None:
    if solver is not None:
        trace = getattr(solver, "trace", None)
        if trace is not None:
            for kept, new in zip(stats.step_trace, trace):
                kept.extend(new)
        stats.nfev += solver.nfev + getattr(solver, "nfev_outside", 0)
        if isinstance(solver, _CVODE_STEPPERS):
            stats.steps += solver.steps
        stats.njev += solver.njev
        stats.nlu += solver.nlu


def simulate(system, scenario, options: SolverOptions | None = None, progress=None, y0=None):
    """Run ``scenario`` on ``system`` and return a :class:`hisnet.results.Result`.

    ``scenario`` is a :class:`hisnet.input.scenarios.Scenario` or the name of one in the circuit file.
    The run starts where the scenario's ``start`` says (:func:`hisnet.assembly.operating.start_state`), or
    from the state ``y0`` when one is given.
    A failed or interrupted run still returns its results up to the time reached; check
    ``result.solver['status']`` (the command line turns it into an exit code).
    """
    from hisnet.results import Result

    if isinstance(scenario, str):
        scenario = system.circuit.scenario(scenario)
    if options is None:
        options = SolverOptions.from_circuit(system.circuit)
    if getattr(
        scenario, "lateral", None
    ):  # a handling run: the rolled body's weight moment acts (hisnet.physics.vehicle)
        system = handling_system(system)
    t, Y, stats = integrate_scenario(system, scenario, options, y0=y0, progress=progress)
    result = Result.from_states(system, scenario, t, Y, stats, options)
    if y0 is not None:
        result.meta["scenario_settings"]["start"] = "y0"  # the caller's state, not the scenario's start
    warn_issues(result.event_issues, during_run=True)  # CavitationWarning & co. (the CLI prints them)
    return result
