# The documentation site: `make docs` serves it at localhost:8001; the test suite builds it
# with `mkdocs build --strict` (tests/test_docs_site.py), so a broken link or page fails CI.
site_name: gesto
site_description: Human-like, legible robot arm movements, planned and checked in simulation
docs_dir: docs
strict: true
hooks:
  - docs_hooks/readme_index.py
exclude_docs: |
  results/**/*.csv
  results/**/*.txt
  results/**/*.json
theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight
plugins:
  - search
  - neoteroi.mkdocsoad:
      use_pymdownx: true
markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.details
  - pymdownx.superfences
  - pymdownx.tabbed:
      alternate_style: true
validation:
  links:
    not_found: warn
    anchors: warn
    absolute_links: info
    unrecognized_links: warn
nav:
  - Overview: index.md
  - Architecture: architecture.md
  - Robots and specs: robots.md
  - Generative model:
      - Model, data and evaluation: generative.md
      - The paper's GAN and its log: generative-gan.md
  - Planning: planning.md
  - Validation and the experiment: validation.md
  - HTTP API:
      - Service and clients: api.md
      - OpenAPI reference: api-reference.md
  - Deployment and operations: deployment.md
  - Benchmarks: benchmarks.md
  - History:
      - Changelog: changelog.md
      - Status of the issues: status.md
