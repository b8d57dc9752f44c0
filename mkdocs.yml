site_name: lava_taichi
site_description: SPH lava flows and domes in 3-D with Taichi
docs_dir: docs
exclude_docs: |
  /hooks/
hooks:
  - docs/hooks/generated_pages.py
strict: true
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

theme:
  name: material
  features:
    - navigation.sections
    - navigation.indexes
    - navigation.top
    - content.code.copy
    - toc.follow

plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: null
            show_root_heading: true
            show_source: false
            members_order: source
            heading_level: 2
  - mkdocs-jupyter:
      include: ["*.ipynb"]
      execute: false
      cache: false

markdown_extensions:
  - admonition
  - attr_list
  - md_in_html
  - tables
  - toc:
      permalink: true
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.highlight
  - pymdownx.inlinehilite
  - pymdownx.superfences

extra_javascript:
  - javascripts/mathjax.js
  - https://unpkg.com/mathjax@3/es5/tex-mml-chtml.js

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Scenes:
      - scenes/index.md
      - scenes/dam-break.md
      - scenes/vent-on-plane.md
      - scenes/model1.md
      - scenes/model2.md
      - scenes/channel-on-slope.md
      - scenes/model2-similar.md
      - scenes/model3.md
      - scenes/real-dem-dome.md
      - scenes/resting-pool.md
  - Using it:
      - guide/viewing.md
      - guide/slices.md
      - guide/sweeps.md
      - guide/run-directories.md
  - Notebooks:
      - examples/quickstart.ipynb
      - examples/dome.ipynb
      - examples/sweep.ipynb
  - Reference:
      - Command line: reference/cli.md
      - Parameters: reference/parameters.md
      - Python API:
          - reference/api/lava_taichi.md
          - reference/api/setup.md
          - reference/api/solver.md
          - reference/api/runs.md
          - reference/api/analysis.md
          - reference/api/viz.md
          - reference/api/study.md
  - Method: method.md
  - Validation and benchmarks:
      - benchmarks/index.md
      - validation/paper-models.md
      - validation/dam-break.md
      - validation/slopes.md
      - validation/channels.md
      - validation/domes.md
      - validation/stability.md
      - benchmarks/run-time.md
      - benchmarks/scenes.md
      - benchmarks/costs.md
  - Known limits: known-limits.md
  - Architecture: architecture.md
  - Design notes:
      - design/index.md
      - design/density-solve.md
      - design/viscosity.md
      - design/boundary.md
      - design/neighbours.md
      - design/rheology.md
      - design/time-stepping.md
      - design/carapace.md
