"""Input: circuit files to SI values, every problem located.

Takes a circuit's YAML (a file or text, with command-line overrides) and gives a
:class:`~hisnet.input.loader.Circuit`: every quantity converted to SI once, every problem an error
that names the file, the line, the YAML path, what was expected and what was found.

* :mod:`~hisnet.input.yamlio` reads YAML keeping every value's line; :mod:`~hisnet.input.units`
  reads quantities (``7.07 mm``); :mod:`~hisnet.input.params` declares the keys;
* :mod:`~hisnet.input.loader` checks and converts a circuit, :mod:`~hisnet.input.plausibility`
  flags legal but doubtful values; :mod:`~hisnet.input.scenarios`, :mod:`~hisnet.input.signals` and
  :mod:`~hisnet.input.roads` build a scenario's inputs;
* :mod:`~hisnet.input.schema` and :mod:`~hisnet.input.docgen` write the format's JSON schema and
  its document from the same declarations.
"""
