site_name: quadgym
site_description: >-
  Energetically optimal quadruped gaits: the Polet & Bertram (2019) model as a CasADi optimiser
  and a MuJoCo Gymnasium environment
docs_dir: docs
site_dir: site
exclude_docs: |
  make_figures.py
  api_source.py
hooks:
  - docs/api_source.py

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [build/api-source]
          options:
            docstring_style: google
            docstring_options:
              warn_unknown_params: false
              warn_missing_types: false
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            heading_level: 2
            members_order: source
            merge_init_into_class: true
            separate_signature: true
            show_signature_annotations: true
            filters: ["!^_"]

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - The model and the optimiser: model-and-optimiser.md
  - Results: results.md
  - Environments:
      - Overview: environments/index.md
      - Quadruped: environments/quadruped.md
      - QuadrupedSymmetric: environments/quadruped-symmetric.md
      - QuadrupedTracking: environments/quadruped-tracking.md
      - Footfall: environments/footfall.md
      - FootfallAsymmetric: environments/footfall-asymmetric.md
      - FootfallMorphology: environments/footfall-morphology.md
  - Training and warm starts: training.md
  - Benchmarks: benchmarks.md
  - Examples: examples.md
  - API reference: api.md
  - Deviations from the paper: deviations.md
  - Names: names.md
