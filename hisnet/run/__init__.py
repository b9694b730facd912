"""Run: a system and a scenario to a time history.

Takes a :class:`~hisnet.assembly.system.System` and a scenario and gives the states at the output
times with the run's statistics (:mod:`~hisnet.run.solve`: CVODE or scipy over the compiled or the
numpy right-hand side), its hard-physics events (:mod:`~hisnet.run.events`: a cavity, a spool on its
seat, a wheel off the road) and what a run will cost (:mod:`~hisnet.run.budget`). A run whose
invariants break says so and fails.
"""
