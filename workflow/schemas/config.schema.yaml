$schema: "https://json-schema.org/draft/2020-12/schema"
title: workflow settings (workflow/config.yaml)
type: object
additionalProperties: false
required: [cases, profile, profiles]
properties:
  cases:
    description: names of study cases; each must be a file data/cases/<name>.yaml
    type: array
    minItems: 1
    uniqueItems: true
    items: {type: string, pattern: "^[A-Za-z0-9][A-Za-z0-9_-]*$"}
  profile:
    description: resolution profile to use
    enum: [paper, ci]
  profiles:
    type: object
    additionalProperties: false
    required: [paper, ci]
    properties:
      paper: {$ref: "#/$defs/profile"}
      ci: {$ref: "#/$defs/profile"}
$defs:
  profile:
    type: object
    additionalProperties: false
    required: [description]
    properties:
      description: {type: string}
