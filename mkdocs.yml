# The documentation site. Its pages live in several places (README.md, docs/, results/), so do not run
# `mkdocs build` on this file directly: `python docs/build.py` gathers the pages and the figures the REPORT
# embeds into a temporary docs_dir, rewrites their links to the site's pages, and builds with --strict
# (any warning, e.g. a broken link, a missing figure or anchor, fails the build). `pip install -e ".[docs]"`.
site_name: prcli
site_description: Power regularisation in cooperative multi-agent RL (Li & Dennis, AAMAS 2023)
theme:
  name: mkdocs
  navigation_depth: 3
nav:
  - Home: index.md
  - Methods: methods.md
  - Theory: theory.md
  - Command reference: cli.md
  - Report: report.md
  - Results index: results.md
  - Pilots and the earlier attempt: archive.md
markdown_extensions:
  - toc:
      permalink: false
  - tables
  - fenced_code
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
