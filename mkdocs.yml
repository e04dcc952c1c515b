# The documentation site: `make docs` builds it into site/ (strict: a broken link, a missing page or
# a page left out of the navigation fails the build). docs/about.md says why mkdocs-material.
site_name: mbs-jitter
site_description: Spacecraft micro-vibration and pointing-jitter analysis
docs_dir: docs
site_dir: site
strict: true
use_directory_urls: false
exclude_docs: |
  tools/
validation:
  nav:
    omitted_files: warn
    not_found: warn
    absolute_links: warn
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn
theme:
  name: material
  font: false          # no web fonts: the site is built and read offline
  features:
    - navigation.sections
    - navigation.indexes
    - content.code.copy
hooks:
  - docs/tools/site_hooks.py
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            filters: ["!^_"]
            show_if_no_docstring: false
            merge_init_into_class: true
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.details
nav:
  - Home: index.md
  - Tutorials:
      - The reference spacecraft and its linear model: tutorials/reference_spacecraft.md
      - The jitter budget and micro-stepping (Fig. 13): tutorials/jitter_budget.md
      - What each window convention sees: tutorials/pointing_windows.md
      - Your own appendage from a Nastran run: tutorials/nastran_appendage.md
      - The fast steering mirror and the camera: tutorials/fast_steering_mirror.md
      - Robustness with the LFT and mu: tutorials/robustness_lft.md
      - High fidelity in Exudyn against the linear model: tutorials/high_fidelity_exudyn.md
      - A campaign on a Dask cluster: tutorials/campaign_dask.md
      - Wheels, cryocoolers and other sources: tutorials/wheels_and_sources.md
      - Co-design of the drive: tutorials/co_design.md
  - Theory:
      - Hybrid models and two-port chains: theory/hybrid-models.md
      - The LFT and tau = tan(theta/4): theory/lft.md
      - The drive mechanism (SADM): theory/sadm.md
      - Pointing metrics and windows: pointing-metrics.md
      - The mirror loop and the camera: theory/mirror.md
      - Wheel models: theory/wheels.md
      - The Exudyn FFRF model: theory/exudyn.md
  - The reference case: reference-case.md
  - Validation: validation.md
  - Reference:
      - Command line: reference/cli.md
      - Scenario file: reference/scenario.md
      - API:
          - mbs_jitter: reference/api/mbs_jitter.md
          - mbs_jitter.budget: reference/api/mbs_jitter.budget.md
          - mbs_jitter.campaign: reference/api/mbs_jitter.campaign.md
          - mbs_jitter.cli: reference/api/mbs_jitter.cli.md
          - mbs_jitter.config: reference/api/mbs_jitter.config.md
          - mbs_jitter.design: reference/api/mbs_jitter.design.md
          - mbs_jitter.fsm: reference/api/mbs_jitter.fsm.md
          - mbs_jitter.hifi: reference/api/mbs_jitter.hifi.md
          - mbs_jitter.jobs: reference/api/mbs_jitter.jobs.md
          - mbs_jitter.lft: reference/api/mbs_jitter.lft.md
          - mbs_jitter.sadm: reference/api/mbs_jitter.sadm.md
          - mbs_jitter.sources: reference/api/mbs_jitter.sources.md
          - mbs_jitter.validation: reference/api/mbs_jitter.validation.md
          - mbs_jitter.viewer: reference/api/mbs_jitter.viewer.md
          - structures: reference/api/structures.md
          - nastran_io: reference/api/nastran_io.md
          - mbs_io: reference/api/mbs_io.md
  - Architecture: architecture.md
  - About this site: about.md
extra:
  # Modules whose docstrings the strict build cannot yet check (not in the numpydoc `name : type`
  # form of tests/test_docstrings.py): their griffe warnings dropped (docs/tools/site_hooks.py) and
  # rendered without their "Modules" section. Empty: every module fails the build on a docstring warning.
  not_yet_converted: []
