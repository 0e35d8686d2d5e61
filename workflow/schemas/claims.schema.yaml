$schema: "https://json-schema.org/draft/2020-12/schema"
title: the paper's claims as predicates (data/published/claims.yaml)
type: object
additionalProperties: false
required: [source, settings, claims]
$defs:
  term:
    oneOf:
      - type: object
        additionalProperties: false
        required: [system, metric]
        properties:
          system: {enum: [A, B, AB]}
          metric: {type: string, minLength: 1}
          branch: {enum: [independent, up, down, continuation, orbits]}
      - type: object
        additionalProperties: false
        required: [value]
        properties:
          value: {type: number}
  comparison:
    type: object
    additionalProperties: false
    required: [left, op, right]
    properties:
      left: {$ref: "#/$defs/term"}
      op: {enum: ["<", "<=", ">", ">="]}
      right: {$ref: "#/$defs/term"}
      factor: {type: number, exclusiveMinimum: 0}
      offset: {type: number}
      margin:
        description: >-
          the comparison is UNDECIDED when left and the bound differ by no more than
          max(absolute, relative * max(|left|, |bound|)): the numerical noise measured by the
          null variants (docs/claims.md, "Margins")
        type: object
        additionalProperties: false
        required: [reason]
        anyOf: [{required: [absolute]}, {required: [relative]}]
        properties:
          absolute: {type: number, minimum: 0}
          relative: {type: number, minimum: 0, exclusiveMaximum: 1}
          reason: {type: string, minLength: 10}
  predicate:
    oneOf:
      - $ref: "#/$defs/comparison"
      - type: object
        additionalProperties: false
        required: [all]
        properties:
          all: {type: array, minItems: 1, items: {$ref: "#/$defs/predicate"}}
      - type: object
        additionalProperties: false
        required: [any]
        properties:
          any: {type: array, minItems: 1, items: {$ref: "#/$defs/predicate"}}
properties:
  source: {type: string, minLength: 1}
  settings:
    type: object
    additionalProperties: false
    required: [max_unclassified_fraction, max_unclassified_reason]
    properties:
      max_unclassified_fraction: {type: number, minimum: 0, maximum: 1}
      max_unclassified_reason: {type: string, minLength: 10}
  claims:
    type: array
    minItems: 1
    items:
      type: object
      additionalProperties: false
      required: [id, section, claim]
      properties:
        id: {type: string, pattern: "^[A-Za-z][A-Za-z0-9_]*$"}
        section: {type: string, minLength: 1}
        claim: {type: string, minLength: 10}
        branches:
          type: array
          minItems: 1
          uniqueItems: true
          items: {enum: [independent, up, down, continuation, orbits]}
        quantifier: {enum: [any, all]}
        predicate: {$ref: "#/$defs/predicate"}
        tolerance: {type: string, minLength: 5}
        not_evaluable: {type: string, minLength: 10}
      oneOf:
        - required: [predicate, branches, quantifier, tolerance]
          not: {required: [not_evaluable]}
        - required: [not_evaluable]
          not:
            anyOf:
              - required: [predicate]
