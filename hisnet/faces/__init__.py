"""Faces: what users meet, the command line, plots, drawings and reports.

Take the stages' products and give text, figures and files: the ``hisnet`` command
(:mod:`~hisnet.faces.cli`), plots of time histories and sweeps (:mod:`~hisnet.faces.plot`),
circuit drawings (:mod:`~hisnet.faces.draw`) and circuit reports (:mod:`~hisnet.faces.inspect`).
"""
