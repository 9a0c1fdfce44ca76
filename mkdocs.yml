# The user guide (docs/*.md) and the API reference generated from the docstrings (docs/api/).
# Build: pip install -e ".[docs]" && mkdocs build --strict   (warnings are errors; CI runs it)
site_name: sgim
site_description: SAGG-RIAC and SGIM-D, curiosity- and teacher-driven learning of motor skills
docs_dir: docs
site_dir: site
theme:
  name: mkdocs
strict: true
validation:
  links:
    absolute_links: relative_to_docs
    unrecognized_links: warn
    anchors: warn
nav:
  - Home: index.md
  - User guide:
      - One run: runs.md
      - Competence and interest: interest_model.md
      - The low level: low_level.md
      - Memory and inverse model: inverse_model.md
      - SGIM-D, teachers and sets: sgim_d.md
      - "Beyond the paper: SGIM-ACTS and non-omniscient teachers": sgim_acts.md
      - The fishing rod: fishing.md
      - Reproducing the paper: reproduce.md
      - Sweeps on a cluster: cluster.md
      - Speed: performance.md
  - Algorithms and protocol: algorithms.md
  - How sgim maps to the paper: paper_map.md
  - API reference:
      - Environments: api/envs.md
      - Learners: api/learners.md
      - Competence, interest, memory, inverse model: api/models.md
      - Teachers and sets: api/teachers.md
      - Runs: api/runs.md
      - Sweeps and reports: api/sweep.md
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [src]
          options:
            extensions:
              - tools/griffe_comments.py:SphinxComments
            docstring_style: google
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            members_order: source
            filters: ["!^_"]
            show_signature_annotations: true
            separate_signature: true
            merge_init_into_class: true
            show_if_no_docstring: true
markdown_extensions:
  - toc:
      permalink: true
  - admonition
  - attr_list
