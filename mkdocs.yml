# The documentation site: `mkdocs build --strict` (tests/test_docs.py builds it so in CI).
site_name: mol_paper
site_description: Ink penetration, fiber uptake and hygro-expansion of plain and coated paper
docs_dir: docs
site_dir: build/site
theme:
  name: readthedocs
# README.md is the home page and examples/README.md a page: both are read at build time
# (docs/hooks/pages.py), so they exist in one place only.
hooks:
  - docs/hooks/pages.py
exclude_docs: |
  hooks/
validation:
  nav:
    omitted_files: warn
    not_found: warn
    absolute_links: warn
  links:
    not_found: warn
    absolute_links: warn
    unrecognized_links: warn
    anchors: warn
markdown_extensions:
  - tables
  - toc:
      permalink: true
nav:
  - Home: index.md
  - Method: method.md
  - Validation: validation.md
  - Performance: performance.md
  - Wicking strips: wicking.md
  - Robustness:
      - Backward Euler at any step: backward_euler.md
      - Regularisation: regularisation.md
      - Physical fields and per-step checks: physical_bounds.md
      - Thin coatings and the extremes matrix: extremes.md
      - The stress matrix: stress_tests.md
  - Using it:
      - Command line: cli.md
      - Parameter studies: studies.md
      - Output files: output_files.md
      - Examples: examples.md
  - Decisions: decisions.md
  - API reference: api.md
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: numpy
            extensions:
              - docs/hooks/griffe_public.py:PublicNames
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            show_signature_annotations: true
            separate_signature: true
            merge_init_into_class: true
            members_order: source
            filters: ["!^_"]
            heading_level: 2
