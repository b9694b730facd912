"""Physics: the laws, each written once.

Takes SI parameters and gives the laws (:mod:`hisnet.physics.laws`) that the numpy model and the
compiled kernel both run: the fluid (:mod:`~hisnet.physics.fluid`), the vehicle's mechanics
(:mod:`~hisnet.physics.vehicle`), the smooth stand-ins for non-smooth functions
(:mod:`~hisnet.physics.smooth`) and the component families (:mod:`hisnet.physics.components`, whose
docstring says where a new family goes and what it must provide).
"""
