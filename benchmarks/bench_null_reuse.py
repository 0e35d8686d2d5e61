"""Benchmark: one null robustness variant's steps for one system, from scratch and taking the
reference variant's mesh results (replicate.results.variant_job), in one process.

    python benchmarks/bench_null_reuse.py [--resolution paper] [--variant mu_p=0.15] [--system A]

At the resolution's robustness settings (``resolutions.<r>.robustness`` of workflow/config.yaml,
applied as common.smk applies them), in a temporary directory: the reference variant's steps
(sweep parts, gather, orbit study) with its mesh files written, then the variant's steps from
scratch, then the variant's steps with the reference's mesh files. CPU seconds
(``time.process_time``) of each, the ratio reuse / scratch, and whether the two give every table
byte for byte. System A only by default: it needs no fit files. Output:
``benchmarks/results/bench_null_reuse_<resolution>.json``.
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime as dt
import filecmp
import json
import os
import sys
import tempfile
import time
from pathlib import Path

import yaml

from bench_integrators import machine_info  # benchmarks/ is the script's directory

REPO = Path(__file__).resolve().parents[1]


def resolution_settings(name: str) -> dict:
    """``resolutions.<name>`` with its ``extends`` chain resolved (sweep, continuation,
    robustness merged key by key, as the workflow does)."""
    config = yaml.safe_load((REPO / "workflow" / "config.yaml").read_text())
    chain, current = [], name
    while current:
        entry = config["resolutions"][current]
        chain.append(entry)
        current = entry.get("extends")
    merged = {"sweep": {}, "continuation": {}, "robustness": {"sweep": {}, "continuation": {}}}
    for entry in reversed(chain):
        merged["sweep"].update(entry.get("sweep", {}))
        merged["continuation"].update(entry.get("continuation", {}))
        for key in ("sweep", "continuation"):
            merged["robustness"][key].update(entry.get("robustness", {}).get(key, {}))
    return merged


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--resolution", default="paper")
    parser.add_argument("--variant", default="mu_p=0.15")
    parser.add_argument("--system", default="A")
    args = parser.parse_args(argv)

    from replicate.analysis.orbits.tracing import OrbitStudySettings
    from replicate.analysis.sweep import SweepResolution
    from replicate.physics.case_loading import load_case
    from replicate.results import robustness
    from replicate.results.variant_job import run_variant_system
    from replicate.study.layout import sweep_parts
    from replicate.study.plan import case_spec, job_settings

    settings = resolution_settings(args.resolution)
    resolution = SweepResolution.from_mapping({**settings["sweep"], **settings["robustness"]["sweep"]},
                                              root=REPO)
    continuation = dataclasses.asdict(OrbitStudySettings.from_mapping(
        {**settings["continuation"], **settings["robustness"]["continuation"]}, REPO))
    base = load_case(REPO / "data" / "cases" / "paper.yaml", root=REPO)
    system = args.system
    out = {"resolution": args.resolution, "variant": args.variant, "system": system,
           "points": resolution.points, "load_average_start": [round(x, 2) for x in os.getloadavg()]}
    with tempfile.TemporaryDirectory(prefix="bench_null_reuse_") as tmp:
        os.chdir(tmp)
        (Path(tmp) / "data").symlink_to(REPO / "data")
        (Path(tmp) / "workflow").symlink_to(REPO / "workflow")

        def job(name, label, reference=None):
            variant = robustness.find_variant(base, name)
            case_file = f"results/paper/robustness/variants/{name}.yaml"
            robustness.write_variant_case(base, name, case_file)
            case = robustness.variant_case(base, variant, case_file, root=tmp)
            outputs = {}
            for path in sweep_parts(label, system, resolution.modes, resolution.chunks):
                stem = f"{Path(path).stem}_{system}"
                outputs[stem] = path
                outputs[f"mesh_{stem}"] = path.removesuffix(".parquet") + "_mesh.json"
            for key in ("sweep", "branches", "points", "membership", "validation", "jumps",
                        "traced"):
                outputs[f"{key}_{system}"] = f"{label}/{key}_{system}" + {
                    "sweep": ".parquet", "branches": ".parquet", "validation": ".json",
                    "traced": ".pickle"}.get(key, ".csv")
            started = time.process_time()
            run_variant_system(
                system, job_settings(case, system, resolution), case_file=case_file,
                orbit_case={**case_spec(case, system, sections=("basins",)),
                            "case_file": case_file},
                continuation=continuation, sweep_resolution=resolution.as_dict(),
                outputs=outputs, reference=reference)
            return outputs, time.process_time() - started

        reference, out["reference_cpu_seconds"] = job(robustness.REFERENCE, "reference")
        scratch, out["scratch_cpu_seconds"] = job(args.variant, "scratch")
        mesh = {k: v for k, v in reference.items() if k.startswith(("mesh_", "traced_"))}
        reused, out["reuse_cpu_seconds"] = job(args.variant, "reuse", reference=mesh)
        tables = [k for k in scratch if not k.startswith(("mesh_", "traced_"))]
        out["tables_byte_equal"] = {k: filecmp.cmp(scratch[k], reused[k], shallow=False)
                                    for k in tables}
    out["ratio_reuse_over_scratch"] = round(out["reuse_cpu_seconds"] / out["scratch_cpu_seconds"], 3)
    for key in ("reference_cpu_seconds", "scratch_cpu_seconds", "reuse_cpu_seconds"):
        out[key] = round(out[key], 2)
    out["load_average_end"] = [round(x, 2) for x in os.getloadavg()]
    out["machine"] = machine_info()
    out["date"] = dt.datetime.now().isoformat(timespec="seconds")
    path = REPO / "benchmarks" / "results" / f"bench_null_reuse_{args.resolution}.json"
    path.write_text(json.dumps(out, indent=2) + "\n")
    print(json.dumps(out, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
