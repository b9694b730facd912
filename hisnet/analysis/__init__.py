"""Analysis: what the runs and the systems say about the car.

Takes :class:`~hisnet.results.Result` records and assembled systems and gives the figures an HIS
designer reads: the stiffness and damping of each mode from transients and from the linearisation
(:mod:`~hisnet.analysis.transients`, with the operating points of
:mod:`hisnet.assembly.operating`), frequency responses linear and at an amplitude
(:mod:`~hisnet.analysis.frequency`), ride figures on rough roads (:mod:`~hisnet.analysis.ride`) and
handling (:mod:`~hisnet.analysis.handling`). The names below are ``hisnet.analysis``'s.
"""

from hisnet.analysis.transients import (  # noqa: F401
    CONTINUATION_SHARES,
    DEFAULT_STATIC_LOAD,
    MODE_UNITS,
    MODES,
    QUASI_STATIC_RATIO,
    STATIC_JACOBIAN_STEP,
    STEADY_MAX_ITER,
    STEADY_TOL,
    AnalysisError,
    DampedFit,
    FirstOrderDecay,
    Mode,
    PressureCoordinates,
    StaticStiffness,
    SteadyStateError,
    TransientFit,
    auto_window,
    axle_motion,
    fit_damped_oscillation,
    fit_transient,
    frequency_response,
    jacobian,
    linear_modes,
    mode_coordinate,
    mode_inertia,
    pressure_jacobian,
    scenario_mode,
    start_state,
    static_equilibrium,
    static_stiffness,
    steady_state,
    transient_figures,
)

__all__ = [
    "AnalysisError",
    "CONTINUATION_SHARES",
    "DEFAULT_STATIC_LOAD",
    "DampedFit",
    "FirstOrderDecay",
    "MODES",
    "MODE_UNITS",
    "Mode",
    "PressureCoordinates",
    "QUASI_STATIC_RATIO",
    "STATIC_JACOBIAN_STEP",
    "STEADY_MAX_ITER",
    "STEADY_TOL",
    "StaticStiffness",
    "SteadyStateError",
    "TransientFit",
    "auto_window",
    "axle_motion",
    "fit_damped_oscillation",
    "fit_transient",
    "frequency_response",
    "jacobian",
    "linear_modes",
    "mode_coordinate",
    "mode_inertia",
    "pressure_jacobian",
    "scenario_mode",
    "start_state",
    "static_equilibrium",
    "static_stiffness",
    "steady_state",
    "transient_figures",
]
