# The documentation site: `pip install -e ".[docs]"`, then `mkdocs serve` or `mkdocs build --strict`
# (tests/test_docs.py runs the strict build; CI installs the extra, so it never skips there).
site_name: elastic_bench
site_description: Reproducible experiments with the elastic basis for spectral shape correspondence
docs_dir: docs
site_dir: site
strict: true
exclude_docs: |
  tools/
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
hooks:
  - docs/tools/docs_hooks.py
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Configuration:
      - Concepts: configuration.md
      - Reference (generated): configuration-reference.md
  - Methods:
      - Overview: methods/index.md
      - LB ZoomOut: methods/lb-zoomout.md
      - Elastic ZoomOut: methods/elastic.md
      - LB then elastic: methods/lb-then-elastic.md
      - Hybrid basis: methods/hybrid.md
      - Bijective refinements: methods/non-isometric.md
      - SmoothShells: methods/smooth-shells.md
      - LAB: methods/lab.md
      - RHM: methods/rhm.md
      - Published maps and none: methods/published.md
      - Learned features (start): methods/learned-features.md
  - Datasets: datasets.md
  - The judge: judge.md
  - Reproduction: reproduction.md
  - Reports and regression: reports.md
  - Scale-out: scale-out.md
  - Benchmarks and cost: benchmarks.md
  - Extending: extending.md
  - Troubleshooting: troubleshooting.md
  - API reference: api.md
markdown_extensions:
  - tables
  - admonition
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.details
  - pymdownx.snippets:
      base_path: [.]
      check_paths: true
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: sphinx
            show_source: false
            show_root_heading: true
            members_order: source
            show_if_no_docstring: false
            heading_level: 3
validation:
  nav:
    omitted_files: info
  links:
    not_found: warn
    anchors: warn
