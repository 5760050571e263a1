# pre-commit install  (once per clone; the hooks then run on every commit)
# Every hook is local and runs the tools of the project's .venv (bash scripts/setup.sh puts
# them there, pinned by requirements.lock), so a hook checks with the same versions as CI and
# needs no download of its own.
repos:
  - repo: local
    hooks:
      - id: trailing-whitespace
        name: trailing whitespace
        entry: .venv/bin/trailing-whitespace-fixer
        language: system
        types: [text]
      - id: end-of-file-fixer
        name: end of file
        entry: .venv/bin/end-of-file-fixer
        language: system
        types: [text]
      - id: ruff
        name: ruff
        entry: .venv/bin/ruff check --force-exclude
        language: system
        types: [python]
      - id: mypy
        name: mypy
        # The whole package, as CI checks it: per-file runs miss cross-module errors.
        entry: .venv/bin/mypy src/rimless
        language: system
        types: [python]
        pass_filenames: false
      - id: import-linter
        name: import-linter (layer contracts in pyproject.toml)
        entry: env PYTHONPATH=src .venv/bin/lint-imports --no-cache
        language: system
        types: [python]
        pass_filenames: false
