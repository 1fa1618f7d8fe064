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
        ensembles:
          type: object
          description: initial-condition ensembles, run into <results>/<sim>-ens/<case>/s<seed>/ (docs/ensembles.md)
          additionalProperties: false
          required: [cases, members, jitter_cm]
          properties:
            cases: {type: array, minItems: 1, uniqueItems: true, items: {type: string}}
            members: {type: integer, minimum: 2, description: seeds first_seed .. first_seed + members - 1}
            first_seed: {type: integer, minimum: 0, default: 1}
            jitter_cm:
              type: number
              exclusiveMinimum: 0
              description: bound of the uniform displacement of each centre component (cm)
            set:
              $ref: "#/$defs/set"
              description: keys applied to every member and to its unperturbed twin (<sim>-ens/<case>/lattice)
            case_set:
              type: object
              description: per case, keys added to `set`
              additionalProperties: {$ref: "#/$defs/set"}
        regime:
          type: object
          description: the regime sweep's resolution under this profile (workflow/rules/regime.smk)
          additionalProperties: false
          required: [set]
          properties:
            set: {$ref: "#/$defs/set", description: "overrides of every point (instead of the profile's set)"}
            default_target:
              type: boolean
              default: false
              description: run the map with the default target (else only `snakemake regime_map`)
            points:
              type: array
              items: {type: string, pattern: "^g[0-9p]+_G[0-9p]+_mu[0-9p]+$"}
              description: run only these points (default every point of the axes)
            second_resolution:
              type: object
              additionalProperties: false
              required: [points]
              properties:
                points: {type: array, items: {type: string, pattern: "^g[0-9p]+_G[0-9p]+_mu[0-9p]+$"}}
                dlm: {$ref: "#/$defs/level"}
                cfddem: {$ref: "#/$defs/level"}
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
  regime:
    type: object
    description: regime map, the base case swept over gravity x gradient x viscosity (analysis/regime.py)
    additionalProperties: false
    required: [base, gravity_cm_s2, gradient_dyn_cm3, viscosity_P]
    properties:
      base: {type: string, pattern: "^[A-Za-z0-9_-]+$", description: "case file cases/<base>.yaml"}
      gravity_cm_s2: {$ref: "#/$defs/axis"}
      gradient_dyn_cm3: {$ref: "#/$defs/axis"}
      viscosity_P: {$ref: "#/$defs/axis"}
$defs:
  axis:
    type: array
    minItems: 1
    uniqueItems: true
    items: {type: number, exclusiveMinimum: 0}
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
      model_form:
        $ref: "#/$defs/convergence_axis"
        description: alternative sub-models (a `set` per level, e.g. cfddem.drag), no formal_order; their largest
          distance from the production value is the model-form uncertainty, reported apart from the numerical band
  convergence_axis:
    type: object
    additionalProperties: false
    required: [levels]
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
            case_set:
              type: object
              description: per case, keys added to the level's `set` (e.g. the CFL number that holds a case's
                time step on a finer grid)
              additionalProperties: {$ref: "#/$defs/set"}
            cases:
              type: array
              minItems: 1
              items: {type: string}
              description: the axis's cases that have this level (default all of them), e.g. a coarse grid some cases cannot run at
