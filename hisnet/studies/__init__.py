"""Parameter studies: one scenario of one circuit, run for many values of its parameters.

    hisnet sweep STUDY --out DIR [--workers N] [--scheduler tcp://HOST:PORT] [--quiet]

A study file (YAML; a relative ``circuit`` path is relative to the study file)::

    circuit: ../halfcar.yaml
    scenario: roll_50kNm
    end_time: 0.2 s                         # optional: replaces the scenario's end time
    parameters:                             # YAML path in the circuit file -> the values it takes
      nodes.acc1.precharge_pressure: [0.3 MPa, 0.5 MPa, 0.7 MPa]      # a list: these values
      cylinders.left.bore: {from: 25 mm, to: 35 mm, steps: 3}         # a range: evenly spaced
      nodes.acc2.precharge_volume:                                    # the mapping form; `also`
        values: [150 ml, 250 ml]                                      # sets the same value at
        also: [nodes.acc1.precharge_volume]                           # more paths (symmetry)
    latin_hypercube: {samples: 50, seed: 1}  # optional; without it, every combination (grid)
    figures:                                # what to collect from each run
      - peak: body.roll                     # max |x| over the run, and its time
      - max: node.right_top.p               # largest value, and its time
      - min: node.left_top.p                # smallest value, and its time
      - final: body.roll                    # value at the end time
      - fit: roll                           # or {mode: roll, window: [1 s, 3 s]}
      - static_stiffness: roll              # or {mode: roll, tyres: false}
      - handling: roll_gradient             # static roll gradient, rad per m/s^2 (needs cg_height)

Parameters are YAML paths as ``hisnet run --set`` takes them (``edges.v_left_top.bleed_diameter``,
``edges.v_left_top.forward.cracking_pressure``), with values in units (``"0.5 MPa"``; plain
numbers for dimensionless values; names such as ``Radau`` in lists only). A range
``{from, to, steps}`` gives ``steps`` evenly spaced values, ends included (integers stay integers).
``peak``, ``max``, ``min`` and ``final`` name any :class:`~hisnet.results.Result` channel.
``fit`` fits a damped sinusoid to a mode's transient (:func:`hisnet.analysis.fit_transient`:
bounce, roll, pitch or warp; default window 1 s to the end; ``relative_to_axle: true`` fits the
body's motion relative to its wheels) and gives the natural frequency (Hz), damping ratio,
effective stiffness ``I*omega_n^2`` and damping, and the fit's R^2; ``static_stiffness`` gives a
mode's static stiffness (:func:`hisnet.analysis.static_stiffness`), on the tyres or, with
``tyres: false``, with the wheels held.

Designs. Without ``latin_hypercube`` the variants are the full-factorial grid: every combination
of the parameters' values, the first parameter varying slowest. With ``latin_hypercube:
{samples: N, seed: S}`` the variants are N points of a Latin hypercube in the unit cube
(:class:`scipy.stats.qmc.LatinHypercube`, seeded, so a study is reproducible), mapped linearly
onto each range ``{from, to}`` (no ``steps``); a list parameter takes value ``floor(u*k)`` of its
k values.

Checked before any run, with the circuit loader's file:line messages pointing into the study
file: the keys of the study (did-you-mean for unknown ones), the circuit and the scenario, each
parameter path (every value of a list, both ends of a range, each ``also`` path, by loading the
circuit with that override) and its units, and each figure's channel. A value the circuit
rejects as out of range only makes the variants that use it fail: it is reported as a warning,
and those variants are recorded with the loader's message.

Output, in ``DIR``:

* ``results.csv``: one row per variant, appended (and flushed to disk) as each finishes, in the
  order they finish. Columns: ``id`` (a hash of the variant's parameter values in SI, stable
  across runs), ``variant`` (its number in the design), one column per parameter headed
  ``path [SI unit]`` (SI values), one per figure value headed e.g. ``peak |body.roll| [rad]``,
  ``peak |body.roll| time [s]``, then ``status``, ``failure`` (the message, empty on success)
  and ``wall_s``. Status ``success``; ``failed``: a rejected value, an assembly or solver
  failure, the figures empty; ``partial``: the run succeeded but some figure could not be
  computed (e.g. a fit window without one damped period), whose columns are empty. Either way
  the study goes on.
* ``study.json``: the study's definition and its SHA-256 (of the circuit's text, the scenario,
  the end time, the parameters, the design and the figures). Re-running a study into the same
  folder skips the variants already in ``results.csv`` (failed ones included: their failure is
  deterministic; delete a row to run it again); a *different* study is refused.
* ``sensitivity.png``: each figure against each numeric parameter, one scatter panel per pair.
* ``tornado.png``: per figure, the parameters ranked by how much they move it.

Sensitivity measure (see :func:`sensitivity`): the figure is fitted over the successful variants
by least squares with a linear model in the numeric parameters, each scaled to 0..1 over its
swept span; a parameter's *effect* is its coefficient: the change in the figure that the fit
attributes to moving that parameter from the low end of its range to the high end with the
others held. On a full grid this is the main effect of the parameter's linear trend; on a Latin
hypercube it is a multiple linear regression. The fit's R^2 says how much of the variation the
linear model explains; the standardized coefficient (effect x std of the scaled parameter / std
of the figure) is printed too. Non-numeric parameters are left out of the ranking.

Execution: local processes by default (:class:`concurrent.futures.ProcessPoolExecutor`, spawned,
``--workers`` of them, default ``os.cpu_count()``); with ``--scheduler`` an existing Dask
cluster (``pip install 'hisnet[distributed]'``; hisnet must be installed on its workers, the
circuit's text is sent with each task). Progress over variants, with the estimated time left,
goes to stderr. From Python::

    study = load_study("circuits/studies/halfcar_sweep.yaml")
    report = run_study(study, "runs/halfcar-sweep", workers=2)   # a SweepReport
    results, files = write_sensitivity(study, report.table.rows, Path("runs/halfcar-sweep"))

(the workers are spawned, so a script that calls :func:`run_study` keeps its top level under
``if __name__ == "__main__":``, as with any ``multiprocessing`` code).

Exit codes: 0 the study is complete (every variant has its row; some may have failed, which is
reported as a warning), 2 bad input (study file, circuit, arguments, or ``DIR`` holding another
study), 3 incomplete (a worker process or the cluster lost variants: re-run to resume them) or
no variant succeeded, 130 interrupted (the rows written are kept; re-run to resume).

The package, in the order a study flows through it:

* :mod:`~hisnet.studies.study`: the study file to a checked :class:`Study` and its variants;
* :mod:`~hisnet.studies.variant`: one variant (a :class:`Task`) to its row of figures, in a worker;
* :mod:`~hisnet.studies.table`: the resumable ``results.csv`` and the folder's ``study.json``;
* :mod:`~hisnet.studies.runners`: every variant on local processes or a Dask cluster;
* :mod:`~hisnet.studies.effects`: the figures' sensitivity to the parameters, and its plots;
* :mod:`~hisnet.studies.command`: ``hisnet sweep``.

Every public name is importable from ``hisnet.studies`` itself.
"""

from .command import SweepProgress, add_parser, cmd_sweep
from .effects import (
    Sensitivity,
    format_sensitivity,
    plot_sensitivity,
    plot_tornado,
    read_table,
    sensitivity,
    write_sensitivity,
)
from .runners import SCHEDULER_TIMEOUT, SchedulerError, SweepReport, run_study
from .study import (
    FIGURE_KINDS,
    MAX_VARIANTS,
    RESULTS_CSV,
    STUDY_JSON,
    FigureSpec,
    Parameter,
    Study,
    Variant,
    channel_names,
    design_size,
    load_study,
    make_variants,
    variant_id,
)
from .table import ResultsTable, table_row
from .variant import Task, compute_figures, run_variant

__all__ = [
    "FIGURE_KINDS",
    "MAX_VARIANTS",
    "RESULTS_CSV",
    "SCHEDULER_TIMEOUT",
    "STUDY_JSON",
    "FigureSpec",
    "Parameter",
    "ResultsTable",
    "Sensitivity",
    "SchedulerError",
    "Study",
    "SweepProgress",
    "SweepReport",
    "Task",
    "Variant",
    "add_parser",
    "channel_names",
    "cmd_sweep",
    "compute_figures",
    "design_size",
    "format_sensitivity",
    "load_study",
    "make_variants",
    "plot_sensitivity",
    "plot_tornado",
    "read_table",
    "run_study",
    "run_variant",
    "sensitivity",
    "table_row",
    "variant_id",
    "write_sensitivity",
]
