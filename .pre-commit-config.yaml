# The same checks as `make test`'s lint step, plus the notebook-output check, for anyone who uses
# pre-commit (`pre-commit install`). Local hooks: they use the project's .venv (make venv), no download.
repos:
  - repo: local
    hooks:
      - id: ruff-check
        name: ruff check
        entry: .venv/bin/ruff check
        language: system
        types_or: [python, jupyter]
      - id: ruff-format
        name: ruff format --check
        entry: .venv/bin/ruff format --check
        language: system
        types_or: [python, jupyter]
      - id: notebook-outputs
        name: notebooks committed without outputs
        entry: .venv/bin/python .ci/check_notebook_outputs.py
        language: system
        files: ^notebooks/.*\.ipynb$
