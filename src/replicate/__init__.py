"""Replication of 'Impact of Gear Backlash Function on the Dynamic Behavior of Helical Gear
Transmission Systems': backlash fits, the 3-DOF helical-gear model, sweeps, Lyapunov exponents.

The public Python API is ``__all__``, documented with an example each in ``docs/api.md``. Its
names are imported from their modules on first use (module ``__getattr__``, PEP 562): importing
them all here would load numba, scipy and pandas with every ``import replicate`` (the CLI's
``--version``, the workflow's jobs) and tie this module into the import order of the others.
"""

__version__ = "0.1.0"

#: public name -> the module that defines it
_API = {
    "load_case": "replicate.physics.case_loading",
    "SweepResolution": "replicate.analysis.sweep",
    "independent_point": "replicate.analysis.sweep",
    "run_points": "replicate.analysis.sweep",
    "OrbitStudySettings": "replicate.analysis.orbits.tracing",
    "GearOrbitStudy": "replicate.analysis.orbits.tracing",
    "summarize": "replicate.results.summary",
    "load_claims": "replicate.results.claims",
    "evaluate": "replicate.results.claims",
    "read_table1": "replicate.physics.backlash",
    "FitSetup": "replicate.physics.fit",
    "fit_polynomial": "replicate.physics.fit",
}

__all__ = list(_API)


def __getattr__(name: str):
    if name not in _API:
        raise AttributeError(f"module 'replicate' has no attribute {name!r}")
    from importlib import import_module

    value = getattr(import_module(_API[name]), name)
    globals()[name] = value  # later lookups skip this function
    return value


def __dir__():
    return sorted([*globals(), *__all__])
