# The documentation site: `mkdocs build --strict` (scripts/docs; CI runs it). A broken link, a
# missing page or an unresolved API reference is an error.
site_name: dlcs
site_description: Learning classifier systems (strength-based and XCS) controlling a simulated robot, in Rust with a Python front
docs_dir: docs
site_dir: site
strict: true

theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
  palette:
    scheme: default

markdown_extensions:
  - admonition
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
          paths: [python]
          options:
            docstring_style: sphinx
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            members_order: source
            merge_init_into_class: true
            show_signature_annotations: true
            separate_signature: true
            filters: ["!^_"]

hooks:
  - docs/hooks/config_reference.py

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

exclude_docs: |
  hooks/
  figures.json

nav:
  - Home: index.md
  - Tutorial: tutorial.md
  - Python API: api.md
  - Config reference: config.md
  - Command line: cli.md
  - Background:
      - Architecture: ARCHITECTURE.md
      - Design (what is computed): DESIGN.md
      - Gymnasium environments: ENVS.md
      - Interfaces between the crates: INTERFACES.md
      - Defaults and where they come from: DEFAULTS.md
      - Decisions and measurements: DECISIONS.md
