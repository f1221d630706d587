# The documentation site: `mkdocs build --strict` (or `mkdocs serve`), after
# `pip install -e ".[docs]"`. Notebooks under docs/tutorials are executed at build time.
site_name: rockflex
site_description: Seismic analysis of buildings on rocking foundations and rocking podiums
docs_dir: docs
site_dir: site
strict: true

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.suggest

markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.details
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true

validation:
  nav:
    omitted_files: warn
    not_found: warn
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn

plugins:
  - search
  - mkdocs-jupyter:
      execute: true
      allow_errors: false
      include: ["tutorials/*.ipynb"]
      include_source: true
      remove_tag_config:
        remove_input_tags: ["hide-input"]
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            members_order: source
            heading_level: 2
            merge_init_into_class: true
            show_signature_annotations: false
            filters: ["!^_"]

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Concepts: concepts.md
  - Tutorials:
      - A first time history: tutorials/01-first-time-history.ipynb
      - Uplifted modes and Figs 3–4: tutorials/02-uplifted-modes.ipynb
      - A spectrum on a Dask cluster: tutorials/03-spectrum-dask.ipynb
      - Overturning fragility, surrogate against full: tutorials/04-fragility.ipynb
      - Assess and size a base at a site: tutorials/05-assess-and-size.ipynb
  - How-to guides:
      - Run a time history: how-to/time-history.md
      - Compute uplifted modes: how-to/uplifted-modes.md
      - Spectra on a Dask cluster: how-to/spectra-dask.md
      - Overturning fragility: how-to/fragility.md
      - Assess and design at a site: how-to/assess-design.md
      - OpenSees side by side: how-to/opensees.md
      - Command-line habits: how-to/command-line.md
  - Guides in depth:
      - Sweeps and fragility: sweeps.md
      - Hazard, selection and scaling: hazard.md
      - The ASCE 7 assessment: assess.md
      - Collapse margin, risk and sizing: design.md
      - The explorer in the browser: explore.md
      - rockflex and OpenSeesPy: opensees.md
      - How far to trust the surrogate: surrogate-accuracy.md
  - Reference:
      - Physics and numerics: physics.md
      - Input errors: errors.md
      - Robustness: robustness.md
      - Architecture: architecture.md
      - Speed: speed.md
      - API:
          - rockflex: reference/rockflex.md
          - rockflex.model: reference/model.md
          - rockflex.io: reference/io.md
          - rockflex.simulate: reference/simulate.md
          - rockflex.plotting: reference/plotting.md
          - rockflex.studies: reference/studies.md
          - rockflex.paper and rockflex.opensees: reference/front-doors.md
