# Software of every rule (documentation for `snakemake --lint`; the pipeline normally runs in the
# project's venv, see requirements.txt, which pins the same versions).
channels: [conda-forge]
dependencies:
  - python=3.11
  - pip
  - pip:
      - numpy==2.3.5
      - scipy==1.16.3
      - numba==0.62.1
      - llvmlite==0.45.1
      - pandas==3.1.2
      - pyarrow==26.0.1
      - matplotlib==3.11.2
      - PyYAML==6.0.4
      - jsonschema==4.26.0
      - snakemake==9.27.1
