"""hisnet: simulation of vehicles with a passive Hydraulically Interconnected Suspension.

The stages flow one way::

    circuit = hisnet.load("circuits/halfcar.yaml")      # YAML -> validated SI values
    system = hisnet.assemble(circuit)                    # graph -> one ODE system
    result = hisnet.simulate(system, "roll_50kNm")       # integrate a scenario
    result["body.roll"]                                  # a channel, in SI units

The package's folders are the stages, in the order the data flows; each takes what the one before
gives:

* :mod:`hisnet.input`: YAML to a :class:`~hisnet.input.loader.Circuit` in SI, problems located;
* :mod:`hisnet.physics`: the laws, written once (fluid, vehicle, component families);
* :mod:`hisnet.assembly`: a circuit to one ODE system, its compiled kernel, its operating points;
* :mod:`hisnet.run`: a system and a scenario to a time history, invariants checked;
* :mod:`hisnet.results`: the :class:`~hisnet.results.Result`, named channels with units;
* :mod:`hisnet.analysis`: modes, stiffness and damping, frequency responses, ride and handling;
* :mod:`hisnet.studies`: parameter studies and the layouts library;
* :mod:`hisnet.faces`: the command line, plots, drawings and reports.

:mod:`hisnet.errors` is shared by all. The names below are imported on first use (PEP 562), so
``import hisnet`` and the command line's ``--help`` and ``--version`` load no numerical library.
"""

from __future__ import annotations

import importlib

__version__ = "0.1.0"

#: public name -> the module that defines it
_EXPORTS = {
    "System": "assembly.system",
    "assemble": "assembly.system",
    "CircuitError": "errors",
    "HisnetError": "errors",
    "SchemaError": "errors",
    "SolveError": "errors",
    "TopologyError": "errors",
    "UnitError": "errors",
    "Circuit": "input.loader",
    "load": "input.loader",
    "loads": "input.loader",
    "Result": "results",
    "SolverOptions": "run.solve",
    "simulate": "run.solve",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'hisnet' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
