$schema: "https://json-schema.org/draft/2020-12/schema"
title: study case (data/cases/<case>.yaml)
description: >-
  One study case: overrides of the published parameters, the values chosen for the parameters the
  paper leaves unstated (each with its reason), the System B backlash polynomial, and the search
  space used to recover the set-up of the published polynomial fit.
type: object
additionalProperties: false
required: [description, unstated]
$defs:
  backlash_function:
    description: >-
      A backlash function of the family (src/replicate/physics/backlash_family.py), by `kind`; `b`,
      where a kind takes it, defaults to the case's half backlash (and must equal it: the model's
      event surfaces are D = -/+ b).
    type: object
    required: [kind]
    properties:
      kind: {enum: [piecewise_linear, polynomial, smoothed_dead_zone, tabulated]}
    allOf:
      - if: {properties: {kind: {const: piecewise_linear}}}
        then:
          additionalProperties: false
          properties:
            kind: {const: piecewise_linear}
            b: {type: number, exclusiveMinimum: 0}
            k:
              description: contact stiffness ratio (slope of f outside the backlash)
              type: number
              exclusiveMinimum: 0
              maximum: 100
              default: 1.0
      - if: {properties: {kind: {const: polynomial}}}
        then:
          additionalProperties: false
          properties:
            kind: {const: polynomial}
            coefficients:
              description: "`published` (the paper's 7th-order function), `fitted` (this workflow's fit of `order`), or the coefficients of x, x^3, x^5, ..."
              oneOf:
                - enum: [published, fitted]
                # |c| <= 1e6: the force is of order 1 where the mesh moves (|D| of a few b); larger
                # coefficients make every point fail, so they are refused at parse time
                - {type: array, minItems: 1, maxItems: 10,
                   items: {type: number, minimum: -1.0e+6, maximum: 1.0e+6}}
              default: published
            order:
              description: odd polynomial order, used when coefficients is `fitted`
              enum: [3, 5, 7, 9]
              default: 7
            linear_beyond:
              description: >-
                continue the polynomial linearly (its value and slope at |D| = this) beyond
                |D| = this; absent: the polynomial everywhere
              type: number
              exclusiveMinimum: 0
              maximum: 1000
      - if: {properties: {kind: {const: smoothed_dead_zone}}}
        then:
          additionalProperties: false
          required: [epsilon]
          properties:
            kind: {const: smoothed_dead_zone}
            b: {type: number, exclusiveMinimum: 0}
            epsilon:
              description: width of each rounded corner (1e-6 <= epsilon <= 2 b)
              type: number
              # a narrower corner is a kink to the integrator (its steps would shrink to the corner
              # width); use kind piecewise_linear for sharp corners
              minimum: 1.0e-6
      - if: {properties: {kind: {const: tabulated}}}
        then:
          additionalProperties: false
          required: [table]
          properties:
            kind: {const: tabulated}
            table:
              description: >-
                CSV file with columns D,f (a monotone table, 4 to 10000 rows, |D| and |f| <= 1e6),
                a regular file inside the workflow directory (relative to it; links are followed
                and must stay inside)
              type: string
              minLength: 1
  reasoned_number:
    type: object
    additionalProperties: false
    required: [value, reason]
    properties:
      value: {type: number}
      reason: {type: string, minLength: 10}
properties:
  description: {type: string, minLength: 1}
  extends:
    description: >-
      the name of another case file of the same directory that this one starts from (its keys
      merged under this file's; a key set to null here is removed)
    type: string
  published_overrides:
    description: Replace published parameters (data/published/parameters.yaml) for a variant case.
    type: object
    additionalProperties: false
    default: {}
    properties:
      k33: {type: number, exclusiveMinimum: 0, maximum: 100}
      k: {type: number, minimum: 0, exclusiveMaximum: 1}
      f_m: {type: number, minimum: -100, maximum: 100}
      xi11: {type: number, minimum: 0, maximum: 10}
      xi22: {type: number, minimum: 0, maximum: 10}
      xi33: {type: number, minimum: 0, maximum: 10}
      k11: {type: number, exclusiveMinimum: 0, maximum: 100}
      k22: {type: number, exclusiveMinimum: 0, maximum: 100}
      b: {type: number, minimum: 0.001, maximum: 1000}
  unstated:
    type: object
    additionalProperties: false
    required: [beta_deg, mu_p, mu_g, e_0, e_a, f_a, omega_a_ratio, phi, f_z]
    properties:
      beta_deg:
        allOf:
          - $ref: "#/$defs/reasoned_number"
          - properties: {value: {exclusiveMinimum: 0, exclusiveMaximum: 90}}
      mu_p:
        allOf:
          - $ref: "#/$defs/reasoned_number"
          - properties: {value: {exclusiveMinimum: 0, maximum: 100}}
      mu_g:
        allOf:
          - $ref: "#/$defs/reasoned_number"
          - properties: {value: {exclusiveMinimum: 0, maximum: 100}}
      e_0:
        allOf:
          - $ref: "#/$defs/reasoned_number"
          - properties: {value: {minimum: -100, maximum: 100}}
      e_a:
        allOf:
          - $ref: "#/$defs/reasoned_number"
          - properties: {value: {minimum: 0, maximum: 100}}
      f_a:
        allOf:
          - $ref: "#/$defs/reasoned_number"
          - properties: {value: {minimum: 0, maximum: 100}}
      omega_a_ratio:
        allOf:
          - $ref: "#/$defs/reasoned_number"
          - properties: {value: {exclusiveMinimum: 0, maximum: 100}}
      phi:
        allOf:
          - $ref: "#/$defs/reasoned_number"
          - properties: {value: {minimum: -100, maximum: 100}}
      f_z:
        allOf:
          - $ref: "#/$defs/reasoned_number"
          - properties: {value: {minimum: -100, maximum: 100}}
  backlash:
    type: object
    additionalProperties: false
    default: {}
    properties:
      system_b:
        type: object
        additionalProperties: false
        default: {}
        properties:
          coefficients:
            description: "`published`: the paper's four-decimal 7th-order function; `fitted`: this workflow's fit of `order`"
            enum: [published, fitted]
            default: published
          order:
            description: odd polynomial order, used when coefficients is `fitted`
            enum: [3, 5, 7, 9]
            default: 7
  systems:
    description: >-
      The systems the case compares, each a name, a label and a backlash function of the family
      (src/replicate/physics/backlash_family.py). Without this key the case has the paper's two
      systems: A (piecewise-linear, contact stiffness 1) and B (the polynomial of
      `backlash.system_b`); a case with `systems` gives no `backlash`. Claims name systems (A, B); a
      case whose claims are evaluated (`studies.claims`) must have every system they name.
    type: array
    minItems: 1
    maxItems: 12
    items:
      type: object
      additionalProperties: false
      required: [name, label, backlash]
      properties:
        name:
          description: a letter, then letters or digits (results are named by it, e.g. sweep_<name>.parquet)
          type: string
          pattern: "^[A-Za-z][A-Za-z0-9]{0,15}$"
        label: {type: string, minLength: 1, maxLength: 80}
        reason:
          description: why this system is in the case (which question it answers)
          type: string
        backlash: {$ref: "#/$defs/backlash_function"}
  studies:
    description: Which studies of the workflow run for this case (its sweeps and continuation always run).
    type: object
    additionalProperties: false
    default: {}
    properties:
      claims:
        description: judge the paper's claims (data/published/claims.yaml) on this case's summary
        type: boolean
        default: true
      maps:
        description: the two-parameter maps of the workflow's resolution (docs/maps.md)
        type: boolean
        default: true
      robustness:
        description: >-
          the robustness study of the claim verdicts (key `robustness`; its variant jobs are
          written for the paper's two systems A and B)
        type: boolean
        default: true
  decomposition:
    description: >-
      Attribute the change of each summary metric from system `reference` to system `target`
      to factors, each the change between two systems of the case (`from` -> `to`) that differ
      in that factor alone; what the factors leave over is the interaction (README, docs/model.md).
    type: object
    additionalProperties: false
    required: [reference, target, factors]
    properties:
      reference: {type: string}
      target: {type: string}
      factors:
        type: array
        minItems: 1
        maxItems: 8
        items:
          type: object
          additionalProperties: false
          required: [name, label, from, to]
          properties:
            name: {type: string, pattern: "^[a-z][a-z0-9_]{0,39}$"}
            label: {type: string, minLength: 1}
            from: {type: string}
            to: {type: string}
      metrics:
        description: >-
          the summary metrics to attribute (replicate.results.summary METRICS,
          replicate.analysis.orbits.metrics), each on one branch of the summary
        type: array
        minItems: 1
        items:
          type: object
          additionalProperties: false
          required: [metric, branch]
          properties:
            metric: {type: string}
            branch: {enum: [independent, up, down, continuation, orbits]}
        default:
          - {metric: fraction_period1, branch: independent}
          - {metric: fraction_chaotic, branch: independent}
          - {metric: first_omega_period1_lost, branch: independent}
          - {metric: orbit_stable_folds, branch: orbits}
          - {metric: orbit_fraction_coexistence, branch: orbits}
          - {metric: orbit_attractor_grazing, branch: orbits}
  fit:
    type: object
    additionalProperties: false
    default: {}
    properties:
      half_widths:
        description: candidate fit half-widths B (> b) as an arithmetic range
        type: object
        additionalProperties: false
        required: [start, stop, step]
        properties:
          start: {type: number, exclusiveMinimum: 1, maximum: 100}
          stop: {type: number, exclusiveMinimum: 1, maximum: 100}
          step: {type: number, minimum: 0.001, maximum: 100}
        default: {start: 1.5, stop: 4.0, step: 0.05}
      spacings:
        description: candidate uniform sample spacings for discrete least squares
        type: array
        minItems: 1
        maxItems: 50
        items: {type: number, minimum: 0.0001, maximum: 1}
        default: [0.001, 0.002, 0.005, 0.01, 0.02, 0.025, 0.05, 0.1, 0.2, 0.25, 0.5]
      methods:
        type: array
        minItems: 1
        uniqueItems: true
        items: {enum: [discrete, continuous]}
        default: [discrete, continuous]
  sweep:
    description: >-
      Frequency sweeps of Systems A and B (docs/sweep_schema.md). The number of points and the
      transient/record lengths are settings of the workflow's resolution, not of the case.
    type: object
    additionalProperties: false
    default: {}
    properties:
      omega:
        description: range of the excitation frequency Omega = omega_m / omega_n swept
        type: object
        additionalProperties: false
        required: [start, stop]
        properties:
          # below 0.001 a recorded period holds more local extrema than the record keeps (Omega =
          # 1e-4 fails with status 101 on System A); `replicate point` takes Omega in this range too
          start: {type: number, minimum: 0.001, maximum: 100}
          stop: {type: number, minimum: 0.001, maximum: 100}
        default: {start: 0.1, stop: 3.0}
      initial_state:
        description: >-
          state every independent point and the first continuation point start from: `rest` (the
          loaded static equilibrium of the system, replicate.physics.model.rest_state) or X1..X6
        oneOf:
          - {const: rest}
          - {type: array, minItems: 6, maxItems: 6, items: {type: number, minimum: -1.0e+6, maximum: 1.0e+6}}
        default: rest
      classification:
        description: thresholds of the motion classifier (src/replicate/analysis/classify.py)
        type: object
        additionalProperties: false
        default: {}
        properties:
          max_period: {type: integer, minimum: 1, maximum: 256, default: 64}
          period_rtol: {type: number, exclusiveMinimum: 0, maximum: 0.1, default: 0.001}
          zero_band: {type: number, exclusiveMinimum: 0, maximum: 0.1, default: 0.005}
          sigma_factor: {type: number, exclusiveMinimum: 0, maximum: 100, default: 2.0}
  summary:
    description: >-
      Thresholds of the comparative summary's definitions (src/replicate/results/summary.py: jumps,
      runs, contact loss, grazing); all ours, the paper defines none.
    type: object
    additionalProperties: false
    default: {}
    properties:
      jump_threshold:
        description: a jump is an envelope change (largest local maximum of X5) beyond this many b
        type: number
        exclusiveMinimum: 0
        maximum: 100
        default: 0.2
      jump_isolation:
        description: a jump must be this many times any neighbouring step of the same sign (not a steep flank)
        type: number
        minimum: 1
        maximum: 1000
        default: 3.0
      min_run_points:
        description: consecutive points a regime must last to count in onsets and routes
        type: integer
        minimum: 1
        maximum: 1000
        default: 2
      contact_loss_threshold:
        description: an attractor loses contact if its contact_loss_fraction exceeds this
        type: number
        minimum: 0
        exclusiveMaximum: 1
        default: 0.001
      grazing_window:
        description: a jump within this distance in Omega of a boundary onset is grazing-related
        type: number
        minimum: 0
        maximum: 100
        default: 0.01
  diagnostics:
    description: >-
      Extra frequencies (besides the points picked automatically, one per motion class) at which
      the diagnostics figures (time history, phase portrait, Poincare section, spectrum) are drawn
      for both systems.
    type: array
    uniqueItems: true
    maxItems: 50
    items: {type: number, exclusiveMinimum: 0, maximum: 100}
    default: []
  basins:
    description: >-
      Extra frequencies at which the basins of attraction are computed for both systems (besides
      two coexistence points picked from the continuation automatically).
    type: array
    uniqueItems: true
    maxItems: 20
    items: {type: number, exclusiveMinimum: 0}
    default: []
  robustness:
    description: >-
      Sensitivity of the claim verdicts to what the paper leaves unstated: each listed value
      becomes a variant case (the case with that one value changed, or, for `orders`, System B
      with this workflow's fitted polynomial of that order) swept through the same rules at the
      robustness settings of the workflow's resolution.
    type: object
    additionalProperties: false
    default: {}
    properties:
      design:
        description: "`one_at_a_time`: change one setting per variant; `full`: every combination"
        enum: [one_at_a_time, full]
        default: one_at_a_time
      parameters:
        description: values of unstated parameters to try (the case's own value is the reference)
        type: object
        additionalProperties: false
        default: {}
        properties:
          e_a: {type: array, uniqueItems: true, maxItems: 20, items: {type: number, minimum: 0, maximum: 100}}
          f_a: {type: array, uniqueItems: true, maxItems: 20, items: {type: number, minimum: 0, maximum: 100}}
          phi: {type: array, uniqueItems: true, maxItems: 20, items: {type: number, minimum: -100, maximum: 100}}
          beta_deg:
            type: array
            uniqueItems: true
            maxItems: 20
            items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 90}
      orders:
        description: System B variants with the fitted odd polynomial of these orders
        type: array
        uniqueItems: true
        items: {enum: [3, 5, 7, 9]}
        default: []
      null_parameters:
        description: >-
          null variants: parameters that provably do not enter the mesh equation (docs/model.md),
          each at these values; every verdict of a null variant must equal the reference's
        type: object
        additionalProperties: false
        default: {beta_deg: [10.0, 25.0], mu_p: [0.15, 0.4], mu_g: [0.15, 0.4], e_0: [-0.1, 0.1]}
        properties:
          beta_deg:
            type: array
            uniqueItems: true
            maxItems: 20
            items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 90}
          mu_p: {type: array, uniqueItems: true, maxItems: 20, items: {type: number, exclusiveMinimum: 0, maximum: 100}}
          mu_g: {type: array, uniqueItems: true, maxItems: 20, items: {type: number, exclusiveMinimum: 0, maximum: 100}}
          e_0: {type: array, uniqueItems: true, maxItems: 20, items: {type: number, minimum: -100, maximum: 100}}
      null_tolerance_factor:
        description: >-
          a null variant with every integrator tolerance (sweeps and continuation) multiplied by
          this factor; 0 for none
        type: number
        minimum: 0
        maximum: 1
        default: 0.5
