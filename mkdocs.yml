# The documentation site: `python -m pip install -e '.[docs]' && mkdocs serve` (or
# `mkdocs build --strict`, as CI runs it, into site/). The pages are docs/*.md; the API
# pages are read from the docstrings by mkdocstrings.
site_name: shepherd
site_description: Id Shepherds, many tiny all-goals Q-learners for real-time RL, on a PLE-exact WaterWorld
docs_dir: docs
site_dir: site
strict: true

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: google
            # the docstrings name types in prose and group parameters ("alpha, gamma: ...")
            docstring_options:
              warn_missing_types: false
              warn_unknown_params: false
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            heading_level: 2
            members_order: source
            filters: ["!^_"]
            show_if_no_docstring: false
            merge_init_into_class: true
            separate_signature: true
            show_signature_annotations: false

validation:
  nav:
    omitted_files: warn
    not_found: warn
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn

nav:
  - Home: index.md
  - Guide:
      - Install: install.md
      - First run: first-run.md
      - Sweeps and overrides: sweeps.md
      - Reports: reports.md
      - Tracking: tracking.md
      - Searches: searches.md
      - Bring your own env: own-env.md
  - Design:
      - Architecture: architecture.md
      - WaterWorld rules: waterworld.md
      - Goal tasks: goal-tasks.md
      - Store and hashes: store.md
  - Results:
      - Reproduction: reproduction.md
      - Tuning: tuning.md
      - Lifelong: lifelong.md
      - Dimensions: dimensions.md
      - Maze: maze.md
      - Deep race: deep.md
  - Reference:
      - Configuration keys: config.md
      - CLI commands: cli.md
      - API:
          - Environments: api/env.md
          - Agents: api/agents.md
          - Life-long events: api/lifelong.md
          - Harness: api/harness.md
          - Reports: api/report.md
