"""Settings: the layer every other imports and that imports nothing of the package.

One idea per module: :mod:`.errors` (the error a bad file raises), :mod:`.paths` (where the
workflow's files are), :mod:`.strict_yaml` (reading a settings file), :mod:`.schema` (validating
it against a JSON Schema, with messages naming file, key, bad value and what is allowed),
:mod:`.defaults` (the schema's defaults, filled once), :mod:`.frozen`, :mod:`.merge`,
:mod:`.published` (the paper's parameter table), :mod:`.case` (a study case, as far as the
schema and its own keys can check it), :mod:`.workflow` (the workflow settings and their
resolutions) and :mod:`.variant_names`. Cross-checks that need domain objects are composed
above the domain: :mod:`replicate.physics.case_loading` (a case's backlash functions) and
:mod:`replicate.study.load` (a resolution's sweep and continuation settings).
"""
