"""Are the engine's results bitwise the same as those of another source tree?

A speed change in ``replicate/ode/`` must not move a single bit of what the workflow computes.
This script computes, in a fresh process for each source tree, a fixed set of outputs:

* ``integrate_periods`` on Systems A and B, DOPRI5 and DOP853, at a handful of Omega
  (periodic, period-n and chaotic ones): the sweep's instrumented field (kink events, time
  inside the backlash, the observable D, the located maxima of X5, the event log) with a
  transient and two samples per period, and the bare smooth field of System B (no events);
* ``integrate_rk4`` on System B;
* whole sweep points (``replicate.analysis.sweep.independent_point``, the schema's default
  resolution, the general 6-state path and the mesh path, both methods): classes, periods, Lyapunov
  exponents, X5 statistics;

and compares every array and number byte for byte (NaN equal to NaN).

    python benchmarks/check_engine_bits.py --reference-src /path/to/other/checkout/src

runs the reference tree with ``PYTHONPATH=<that src>`` and its own numba cache
(``--reference-cache``, default ``<reference src>/../.numba-cache``), then this tree (the
``replicate`` on the current path), and exits with status 1 if anything differs.
``--dump FILE`` only writes this tree's outputs (a pickle), which is what each side runs.
"""

from __future__ import annotations

import argparse
import os
import pickle
import subprocess
import sys
import tempfile
from dataclasses import fields, replace
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
OMEGAS = (0.6, 1.164, 1.5, 2.0, 2.6)
METHODS = ("dopri5", "dop853")


def _flatten(prefix, value, out):
    """Every array and scalar of ``value`` (a dataclass result or a sweep record) under
    ``prefix/<name>``."""
    if hasattr(value, "__dataclass_fields__"):
        items = {f.name: getattr(value, f.name) for f in fields(value)}
    else:
        items = dict(value)
    for name, item in items.items():
        out[f"{prefix}/{name}"] = item


def _module(new: str, old: str):
    """The module ``replicate.<new>``, or ``replicate.<old>`` in a reference tree from before
    the layer packages (issue 23), where the flat modules were ``replicate.sweep`` and the like."""
    import importlib

    try:
        return importlib.import_module(f"replicate.{new}")
    except ModuleNotFoundError:
        return importlib.import_module(f"replicate.{old}")


def compute() -> dict:
    from replicate.ode import IntegratorOptions, integrate_periods, integrate_rk4

    sweep = _module("analysis.sweep", "sweep")
    model = _module("physics.model", "model")
    CONTACT_LOSS_SIGNS, gear_model, rest_state = (
        model.CONTACT_LOSS_SIGNS, model.gear_model, model.rest_state)

    case = sweep.load_sweep_case(REPO / "data" / "cases" / "paper.yaml")
    out = {}
    for system in ("A", "B"):
        for omega in OMEGAS:
            field = sweep.sweep_field(case, system, omega)
            y0 = rest_state(field.params, system)
            for method in METHODS:
                opts = IntegratorOptions(rtol=1e-7, atol=1e-10, method=method)
                tr = integrate_periods(field, y0, n_transient=40, n_record=30,
                                       samples_per_period=2, extremum_component=4,
                                       inside_signs=CONTACT_LOSS_SIGNS, max_events=400,
                                       options=opts)
                _flatten(f"periods/{system}/{omega}/{method}", tr, out)
    bare = gear_model(case, "B", 2.0)
    y0 = rest_state(bare.params, "B")
    for method in METHODS:
        tr = integrate_periods(bare, y0, n_record=50,
                               options=IntegratorOptions(rtol=1e-9, method=method))
        _flatten(f"bare_B/{method}", tr, out)
    _flatten("rk4_B", integrate_rk4(bare, y0, step=bare.period / 200, n_steps=20_000,
                                    steps_per_sample=200), out)
    resolution = sweep.SweepResolution.from_mapping({})
    for system in ("A", "B"):
        for omega in OMEGAS:
            for equations in sweep.EQUATIONS:
                for method in METHODS:
                    res = replace(resolution, equations=equations, method=method)
                    record = sweep.independent_point(case, system, omega, res)
                    _flatten(f"point/{system}/{omega}/{equations}/{method}", record, out)
    return out


def _same(a, b) -> bool:
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()
    if isinstance(a, float) and isinstance(b, float):
        return np.float64(a).tobytes() == np.float64(b).tobytes()
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    return type(a) is type(b) and a == b


def dump_in_process(src: Path | None, cache: Path | None, target: Path) -> None:
    env = dict(os.environ)
    if src is not None:
        env["PYTHONPATH"] = str(src)
    if cache is not None:
        env["NUMBA_CACHE_DIR"] = str(cache)
    subprocess.run([sys.executable, "-W", "ignore", __file__, "--dump", str(target)], env=env,
                   check=True)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dump", type=Path, help="only write this tree's outputs to FILE")
    parser.add_argument("--reference-src", type=Path, help="src/ of the tree to compare with")
    parser.add_argument("--reference-cache", type=Path, default=None)
    args = parser.parse_args(argv)
    if args.dump:
        with open(args.dump, "wb") as fh:
            pickle.dump(compute(), fh)
        return 0
    if args.reference_src is None:
        parser.error("give --reference-src or --dump")
    src = args.reference_src.resolve()
    cache = args.reference_cache or src.parent / ".numba-cache"
    with tempfile.TemporaryDirectory() as tmp:
        ref_path, new_path = Path(tmp) / "reference.pkl", Path(tmp) / "this.pkl"
        dump_in_process(src, cache, ref_path)
        dump_in_process(None, None, new_path)
        reference = pickle.loads(ref_path.read_bytes())
        this = pickle.loads(new_path.read_bytes())
    import replicate

    print(f"reference: {src}\nthis tree: {Path(replicate.__file__).parent}")
    differ = [k for k in sorted(set(reference) | set(this))
              if k not in reference or k not in this or not _same(reference[k], this[k])]
    print(f"{len(reference)} outputs compared, {len(differ)} differ")
    for key in differ[:40]:
        print(f"  DIFFERENT {key}: {reference.get(key)!r:.120} vs {this.get(key)!r:.120}")
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
