"""What a run will cost, estimated before it starts: memory, the fewest steps, the fastest time scale.

Takes an assembled system, a scenario and solver options; gives a :class:`Budget` whose
``errors`` say why the run cannot be done on this machine (more memory than it has, more than
``MAX_STEPS`` steps) and whose ``warnings`` say why it will be slow or its samples misleading. Each
message carries the estimate it is based on, and names the circuit key behind it (file and line).

* Memory: the integrator keeps every output sample of every state, and the results derive about
  as many channels again and stack them once to write the table, so a run holds about
  ``3 * samples * states * 8`` bytes; a dense Jacobian (scipy's methods, or ``linear_solver:
  dense``) adds ``3 * states^2 * 8``. Refused above the memory the machine has available
  (``MemAvailable`` of /proc/meminfo, else physical memory).
* Steps: CVODE's step is bounded by ``max_step`` and by ``steps_per_cycle`` steps per period of the
  fastest undamped mechanical mode (:func:`hisnet.run.solve.cycle_step`), so a run takes at least
  ``end_time / h_max`` steps. Warned above ``WARN_STEPS``, refused above ``MAX_STEPS`` (at a
  real step cost of 10 to 100 us that is 8 minutes to 1.4 hours; the shipped transients take 1e3 to 1e4).
* Hydraulic time scale: ``1/|dr_i/dy_i|`` of the stiffest node at the initial state, where ``y_i``
  is the node's mass state and ``r_i`` its rate (:func:`hydraulic_time_scale`): the time in which
  the node's flow paths would empty its compliance. It falls with the fluid's bulk modulus: 8.6e-6 s
  on the shipped half car without air (1.4 GPa), 1.2e-7 s at 1e12 Pa, 1.5e-8 s at 1e13 Pa, 1.5e-9 s
  at 1e14 Pa, 1.5e-10 s at 1e15 Pa (0.2 % of entrained air keeps it at 1.1e-6 s at any of these:
  the air is the compliance). Measured on the air-free half car's ``roll_50kNm`` to 0.3 s: 55,000
  steps at 1e12 Pa, 96,000 (14 s) at 1e13 Pa, and at 1e14 Pa 336,000 steps in 120 s reached only
  0.185 s, the Newton iteration failing step after step around the pulse. So a run is warned of
  below ``HYDRAULIC_WARN`` and refused below ``HYDRAULIC_REFUSE``, naming the node, the time scale and
  what to change.
* Time scale: the fastest mechanical time scale ``1/omega_max`` (the generalized eigenvalues of the
  mass and stiffness matrices; for one corner ``sqrt(m/k)``) is warned of when it lies more than
  ``SCALE_RATIO`` times below the output interval (a degenerate mass or stiffness), and the spread
  ``omega_max^2/omega_min^2`` when it exceeds ``STIFFNESS_RATIO``, beyond what the tolerances resolve.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field

import numpy as np

from hisnet.errors import Issue

WARN_STEPS = 1e6
MAX_STEPS = 5e7
SCALE_RATIO = 1e3
STIFFNESS_RATIO = 1e10
#: more states than this are warned of (the full car with its shipped pipes has a few hundred)
MANY_STATES = 20_000
#: a node's hydraulic time scale (s) below which a run is refused, and below which it is warned of
HYDRAULIC_REFUSE = 5e-9
HYDRAULIC_WARN = 5e-8


@dataclass
class Budget:
    """The estimates (bytes, steps, fastest time scale in s) and what they imply."""

    bytes: float
    steps: float
    time_scale: float
    available: float
    errors: list[Issue] = field(default_factory=list)
    warnings: list[Issue] = field(default_factory=list)


def available_memory() -> float:
    """Bytes of memory this machine can give a new run (MemAvailable, else physical memory)."""
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return float(line.split()[1]) * 1024.0
    except OSError:
        pass
    try:
        return float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        return float("inf")


def _gib(x: float) -> str:
    return f"{x / 2**30:.3g} GiB" if x >= 2**27 else f"{x / 2**20:.3g} MiB"


def _at(circuit, path: str, message: str, severity: str, **kw) -> Issue:
    """An Issue at YAML path ``path`` of the circuit file (its line where the path is written)."""
    node, line, col = circuit.raw, None, None
    for key in path.split("."):
        if not isinstance(node, dict) or key not in node:
            break
        if hasattr(node, "where"):
            line, col = node.where(key)
        node = node[key]
    src = circuit.source_lines[line - 1] if line and line <= len(circuit.source_lines) else None
    return Issue(
        "value", path, message, file=circuit.file, line=line, column=col, source_line=src, severity=severity, **kw
    )


def estimate(system, scenario, options, memory: float | None = None) -> Budget:
    """The budget of running ``scenario`` on ``system`` with ``options`` (a SolverOptions);
    ``memory`` overrides the machine's available memory (bytes), for tests."""
    circuit = system.circuit
    n = int(system.n_states)
    samples = math.floor(scenario.end_time / scenario.output_interval + 1e-9) + 2
    dense = options.method != "CVODE" or options.linear_solver == "dense"
    need = 3.0 * samples * n * 8.0 + (3.0 * n * n * 8.0 if dense else 0.0)
    have = available_memory() if memory is None else memory
    mech = system.mech
    omega2 = _eigenvalues(mech)
    omega_max = math.sqrt(max(omega2.max(initial=0.0), 0.0))
    tau = 1.0 / omega_max if omega_max > 0 else float("inf")
    h_max = options.max_step
    if options.method == "CVODE" and options.steps_per_cycle and omega_max > 0:
        h_max = min(h_max, 2.0 * math.pi / (options.steps_per_cycle * omega_max))
    steps = scenario.end_time / h_max if h_max > 0 else float("inf")
    b = Budget(need, steps, tau, have)
    spath = f"scenarios.{scenario.name}"
    if need > have:
        b.errors.append(
            _at(
                circuit,
                f"{spath}.output_interval",
                f"the run needs about {_gib(need)} ({samples:.3g} samples x {n} states x 8 bytes x 3"
                + (f", plus a dense Jacobian of {n}^2" if dense else "")
                + f"), more than the {_gib(have)} this machine has available",
                "error",
                expected=f"at most {_gib(have)}",
                found=f"about {_gib(need)}",
                hint="a longer output_interval, a shorter end_time, or fewer pipe segments (segments, max_frequency)",
            )
        )
    if n > MANY_STATES:
        b.warnings.append(
            _at(
                circuit,
                "edges",
                f"{n} states (the half car has 152): every step of the run costs about {n / 152:.0f} times "
                "the half car's",
                "warning",
                expected=f"at most {MANY_STATES} states",
                found=f"{n} states",
                hint="fewer pipe segments: a lower max_frequency or fixed segments",
            )
        )
    if steps > WARN_STEPS:
        which, why = _step_bound(options, h_max, omega_max)
        issue = _at(
            circuit,
            which,
            f"the run needs at least {steps:.3g} steps ({scenario.end_time:g} s at most {h_max:.3g} s a step, {why})",
            "error" if steps > MAX_STEPS else "warning",
            expected=f"fewer than {MAX_STEPS:.0e} steps" if steps > MAX_STEPS else f"fewer than {WARN_STEPS:.0e}",
            found=f"{steps:.3g}",
            hint="raise solver.max_step or lower solver.steps_per_cycle, or check the masses and stiffnesses",
        )
        (b.errors if steps > MAX_STEPS else b.warnings).append(issue)
    if tau * SCALE_RATIO < scenario.output_interval:
        key, detail = _fastest_corner(circuit, mech)
        b.warnings.append(
            _at(
                circuit,
                key,
                f"the fastest mechanical time scale, {tau:.3g} s ({detail}), is {scenario.output_interval / tau:.3g} "
                f"times below the output interval of {scenario.output_interval:g} s",
                "warning",
                expected=f"time scales within {SCALE_RATIO:g} times the output interval",
                found=f"{tau:.3g} s",
                hint="check the masses and stiffnesses and their units (kg not ug, kN/m not GN/m)",
            )
        )
    _hydraulic(b, system, scenario)
    positive = omega2[omega2 > 1e-14 * omega2.max(initial=0.0)]  # below: a mechanism (rounding), not a stiffness
    if len(positive) and positive.max() / positive.min() > STIFFNESS_RATIO:
        key, detail = _fastest_corner(circuit, mech)
        b.warnings.append(
            _at(
                circuit,
                key,
                f"the mechanical stiffness ratio omega_max^2/omega_min^2 = {positive.max() / positive.min():.3g} "
                f"({detail}) is beyond what the integrator resolves",
                "warning",
                expected=f"a ratio below {STIFFNESS_RATIO:.0e}",
                found=f"{positive.max() / positive.min():.3g}",
                hint="check the masses and stiffnesses and their units",
            )
        )
    return b


def hydraulic_time_scale(system, y=None) -> tuple[float, str | None]:
    """The stiffest node's own time scale ``1/|dr_i/dy_i|`` at state ``y`` (default: the initial
    state), in s, and the node's name (inf and None without fluid nodes).

    ``dr_i/dy_i`` is the diagonal of the Jacobian over the nodes' mass states, by central
    differences of a millionth of each state's typical size, with the columns that share no row
    stepped together (:class:`hisnet.assembly.operating.GroupedJacobian`): a few right-hand sides, where the
    eigenvalues would cost a dense decomposition (10-20 ms on the half and full car). On the half
    car its inverse is within 1.7x of the largest eigenvalue's magnitude at each bulk modulus from
    1.4 GPa to 1e15 Pa."""
    from hisnet.assembly.operating import GroupedJacobian

    if not system.n_p:
        return float("inf"), None
    y0 = system.initial_state() if y is None else np.asarray(y, dtype=float)
    pp = np.arange(system.pp.start, system.pp.stop)
    jac = GroupedJacobian(system, system.rhs, rel_step=1e-6, columns=pp)
    with np.errstate(all="ignore"):
        J = jac(y0, np.zeros(system.mech.n), np.zeros(len(system.source_names)), None)
    diag = J.diagonal()[pp]
    rate = np.where(np.isfinite(diag), np.abs(diag), 0.0)
    k = int(np.argmax(rate))
    return (1.0 / rate[k] if rate[k] > 0 else float("inf")), system.node_names[k]


def _hydraulic(b: Budget, system, scenario) -> None:
    """The hydraulic time scale's warning or refusal (see the module docstring)."""
    tau, node = hydraulic_time_scale(system)
    if tau >= HYDRAULIC_WARN:
        return
    fl = system.fluid
    beta = float(np.asarray(fl.beta(np.array([system.p_static])))[0])
    refuse = tau < HYDRAULIC_REFUSE
    limit = HYDRAULIC_REFUSE if refuse else HYDRAULIC_WARN
    what = (
        "CVODE cannot follow a circuit this stiff (the air-free half car at 1e14 Pa, 1.5e-9 s, took 336,000 "
        "steps for 0.185 s)"
        if refuse
        else "the run will be slow (the air-free half car at 1e13 Pa, 1.5e-8 s, took 96,000 steps for 0.3 s)"
    )
    issue = _at(
        system.circuit,
        "fluid.bulk_modulus",
        f"the stiffest hydraulic time scale is {tau:.3g} s (node {node}; the fluid's bulk modulus at the "
        f"static pressure is {beta:.3g} Pa): {what}",
        "error" if refuse else "warning",
        expected=f"hydraulic time scales above {limit:g} s",
        found=f"{tau:.3g} s at node {node}",
        hint="a bulk modulus nearer a real oil's (1-2 GPa; up to 1e13 Pa runs), or entrained air "
        "(fluid.air_fraction), which is the compliance of a near-rigid liquid; for the rigid-fluid limit "
        "itself, `hisnet modes` gives the vehicle's modes with their quasi-static (rigid-fluid) flags",
    )
    (b.errors if refuse else b.warnings).append(issue)


def _eigenvalues(mech) -> np.ndarray:
    """omega^2 of the undamped mechanics (1/s^2); empty if they cannot be computed."""
    from scipy.linalg import eigh

    try:
        return np.asarray(eigh(mech.stiffness_matrix(), mech.mass_matrix(), eigvals_only=True), dtype=float)
    except (ValueError, np.linalg.LinAlgError):
        return np.zeros(0)


def _step_bound(options, h_max: float, omega_max: float) -> tuple[str, str]:
    if options.max_step <= h_max:
        return "solver.max_step", f"solver.max_step = {options.max_step:g} s"
    return (
        "solver.steps_per_cycle",
        f"{options.steps_per_cycle:g} steps per period of the fastest mechanical mode, "
        f"{omega_max / (2 * math.pi):.3g} Hz",
    )


def _fastest_corner(circuit, mech) -> tuple[str, str]:
    """The YAML key of the stiffest mass-spring pair, and sqrt(m/k) spelt out."""
    best = None
    for name, c in circuit.corners.items():
        m, k = c["unsprung_mass"], c["tyre_stiffness"] + c["spring_stiffness"]
        if k > 0:
            tau = math.sqrt(m / k)
            key = "tyre_stiffness" if c["tyre_stiffness"] >= c["spring_stiffness"] else "spring_stiffness"
            if best is None or tau < best[0]:
                best = (tau, f"vehicle.corners.{name}.{key}", f"corner {name}: sqrt({m:g} kg / {k:.4g} N/m)")
    body = circuit.body.get("mass")
    k_body = sum(c["spring_stiffness"] for c in circuit.corners.values())
    if body and k_body > 0:
        tau = math.sqrt(body / k_body)
        if best is None or tau < best[0]:
            best = (tau, "vehicle.body.mass", f"body: sqrt({body:g} kg / {k_body:.4g} N/m)")
    return (best[1], best[2]) if best else ("vehicle", "the vehicle")
