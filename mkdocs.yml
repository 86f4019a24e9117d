site_name: optiride
site_description: Multi-objective optimisation of ship ride-control systems
docs_dir: docs
site_dir: build/site
strict: true
theme:
  name: mkdocs
exclude_docs: |
  gen_cli.py
nav:
  - Home: index.md
  - User guide:
      - Commands: cli.md
      - Vessel and study files: files.md
      - Optimising: optimising.md
      - Score, compare and export: export.md
      - Parallel runs: parallel.md
  - Physics:
      - The model: model.md
      - Beyond the seed's equations: physics_fixes.md
      - Validation: validation.md
      - Where each equation lives: EQUATIONS.md
      - Seed 000 model reference: MODEL_REFERENCE.md
      - Seakeeping from the hull: seakeeping.md
      - Roll stabilisation: roll.md
  - The batch simulator: simulator.md
  - Performance: performance.md
  - Accuracy: accuracy.md
  - Tests: testing.md
  - Package map: modules.md
  - API reference: api.md
  - References: references.md
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            heading_level: 2
            members_order: source
validation:
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn
