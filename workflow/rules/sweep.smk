# Frequency sweeps of Systems A and B (docs/sweep_schema.md). The independent sweep of each system
# is scattered into `chunks` jobs and gathered; each continuation sweep (up, down) is one
# sequential job. For the study cases only: a robustness variant runs the same steps in its one
# job (rule robustness_variant). The jobs depend on the case only through `params.settings` (the model
# parameters, System B's coefficients, the sweep settings and the resolution), so editing an
# unrelated key of the case file reruns no sweep.


rule sweep_independent_chunk:
    input:
        unpack(get_sweep_inputs),
    output:
        layout.result("sweep_chunk"),
    log:
        layout.log("sweep_chunk"),
    benchmark:
        layout.benchmark("sweep_chunk")
    wildcard_constraints:
        case=BASE_CASE_PATTERN,
        system=SYSTEM_PATTERN,
        chunk=r"\d+",
    # runtime (minutes) grows with the attempt: a job resubmitted after a timeout (`retries`
    # of profiles/slurm) gets twice the time
    resources:
        runtime=lambda wildcards, attempt: 60 * attempt,
        mem_mb=1000,
    params:
        provenance=get_provenance,
        case_file=get_case_file,
        settings=get_sweep_settings,
    script:
        "../scripts/sweep_independent_chunk.py"


rule sweep_continuation:
    input:
        unpack(get_sweep_inputs),
    output:
        layout.result("sweep_continuation"),
    log:
        layout.log("sweep_continuation"),
    benchmark:
        layout.benchmark("sweep_continuation")
    wildcard_constraints:
        case=BASE_CASE_PATTERN,
        system=SYSTEM_PATTERN,
        direction="up|down",
    resources:
        runtime=lambda wildcards, attempt: 120 * attempt,
        mem_mb=1000,
    params:
        provenance=get_provenance,
        case_file=get_case_file,
        settings=get_sweep_settings,
    script:
        "../scripts/sweep_continuation.py"


rule sweep_gather:
    input:
        unpack(get_sweep_gather_inputs),
    output:
        table=report(
            layout.result("sweep"),
            caption="../report/sweep_table.rst",
            category="Sweep tables",
        ),
    log:
        layout.log("sweep"),
    wildcard_constraints:
        case=BASE_CASE_PATTERN,
        system=SYSTEM_PATTERN,
    params:
        provenance=get_provenance,
        case_file=get_case_file,
        settings=get_sweep_settings,
        reused_from=reused_from,
    script:
        "../scripts/sweep_gather.py"
