$schema: "https://json-schema.org/draft/2020-12/schema"
description: slugflow pipeline configuration (config/config.yaml)
type: object
additionalProperties: false
required: [profile, cases, simulators, profiles]
properties:
  profile:
    type: string
    description: name of an entry of `profiles`
  cases:
    type: array
    minItems: 1
    uniqueItems: true
    items: {type: string, pattern: "^[A-Za-z0-9_-]+$"}
  simulators:
    type: array
    minItems: 1
    uniqueItems: true
    items: {type: string, enum: [dlm, cfddem]}
  threads_per_run:
    type: integer
    minimum: 1
    default: 2
  dlm_command:
    type: string
    default: ""
  resume_runs:
    type: boolean
    default: false
  walls_comparison:
    type: object
    additionalProperties: false
    required: [plane, duct]
    properties:
      plane: {type: string}
      duct: {type: string}
  profiles:
    type: object
    minProperties: 1
    additionalProperties:
      type: object
      additionalProperties: false
      required: [results, set]
      properties:
        description: {type: string}
        results:
          type: string
          description: results folder of this profile, relative to the repository root
          pattern: "^results(/[A-Za-z0-9_-]+)*$"
        rescale_events:
          type: boolean
          default: false
        set:
          $ref: "#/$defs/set"
        second_resolution:
          type: object
          description: a second grid of each simulator, run into <results>/<sim>-res2/<case>/
          additionalProperties: false
          properties:
            cases:
              type: array
              description: cases run at the second resolution (default every case)
              items: {type: string}
            dlm: {$ref: "#/$defs/level"}
            cfddem: {$ref: "#/$defs/level"}
        second_time_step:
          type: object
          description: dlm with a second time-step limit, run into <results>/dlm-dt2/<case>/
          additionalProperties: false
          required: [order, set]
          properties:
            cases: {type: array, items: {type: string}, description: cases run (default every case)}
            order: {type: number, exclusiveMinimum: 0, description: assumed order of the error in dt}
            set: {$ref: "#/$defs/set", minProperties: 1}
        matched_contact:
          type: object
          description: dlm with the CFD-DEM contact law, run into <results>/dlm-hertz/<case>/
          additionalProperties: false
          required: [set]
          properties:
            cases: {type: array, items: {type: string}, description: cases run (default every case)}
            set: {$ref: "#/$defs/set", minProperties: 1}
            second_resolution_cases:
              type: array
              items: {type: string}
              description: cases also run with the matched law at second_resolution.dlm (dlm-hertz-res2)
        convergence:
          type: object
          description: convergence levels per simulator and axis (workflow/rules/convergence.smk)
          additionalProperties: false
          properties:
            default_target:
              type: boolean
              default: false
              description: run the levels with the default target (else only `snakemake convergence`)
            dlm: {$ref: "#/$defs/convergence_axes"}
            cfddem: {$ref: "#/$defs/convergence_axes"}
$defs:
  set:
    type: object
    description: case-file keys (dotted, as for `dlm run --set`) and their values
    propertyNames: {pattern: "^[a-z_]+(\\.[a-z_]+)+$"}
  level:
    type: object
    additionalProperties: false
    required: [order, set]
    properties:
      order:
        type: number
        exclusiveMinimum: 0
        description: assumed order of the discretisation error in the grid spacing
      cases:
        type: array
        items: {type: string}
        description: this level's cases (default second_resolution.cases)
      set:
        $ref: "#/$defs/set"
        minProperties: 1
  convergence_axes:
    type: object
    additionalProperties: false
    minProperties: 1
    properties:
      space: {$ref: "#/$defs/convergence_axis"}
      time: {$ref: "#/$defs/convergence_axis"}
      coupling: {$ref: "#/$defs/convergence_axis"}
  convergence_axis:
    type: object
    additionalProperties: false
    required: [formal_order, levels]
    properties:
      formal_order:
        type: number
        exclusiveMinimum: 0
        description: order assumed with two levels, and the cap on an observed order
      cases:
        type: array
        items: {type: string}
        description: cases of this axis (default every case)
      levels:
        type: array
        minItems: 2
        items:
          type: object
          additionalProperties: false
          required: [name]
          properties:
            name:
              type: string
              pattern: "^(dlm|cfddem)(-[A-Za-z0-9_-]+)?$"
              description: run directory of the level, <results>/<name>/<case>
            set:
              $ref: "#/$defs/set"
              minProperties: 1
              description: the level's overrides (after the profile's); without, another rule makes the run
