"""Assembly: a circuit's graph to one ODE system.

Takes a :class:`~hisnet.input.loader.Circuit` and gives a :class:`~hisnet.assembly.system.System`
(:func:`~hisnet.assembly.system.assemble`): its named states (:mod:`~hisnet.assembly.layout`), its
right-hand side and Jacobian pattern, its fluid mass and energy; the same right-hand side compiled
(:mod:`~hisnet.assembly.compiled`, cached by :mod:`~hisnet.assembly.jitcache`); and its operating
points (:mod:`~hisnet.assembly.operating`: static equilibrium, steady state, Jacobians).
"""

from hisnet.assembly.system import System, assemble, build_graph, pipe_wave_speed

__all__ = ["System", "assemble", "build_graph", "pipe_wave_speed"]
