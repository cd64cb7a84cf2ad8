# Local hooks only: pre-commit cannot fetch hook repositories here. Each runs a tool the
# dev environment installs from PyPI (bash tools/dev.sh lint installs them into .venv).
#   .venv/bin/pre-commit install      # once per clone; or: bash tools/dev.sh lint
repos:
  - repo: local
    hooks:
      - id: ruff-check
        name: ruff check
        entry: tools/hook.sh ruff check --force-exclude
        language: system
        types_or: [python, pyi]
      - id: ruff-format
        name: ruff format
        entry: tools/hook.sh ruff format --check --force-exclude
        language: system
        types_or: [python, pyi]
      - id: clang-format
        name: clang-format
        entry: tools/hook.sh clang-format --dry-run -Werror
        language: system
        types_or: [c++, c]
      - id: codespell
        name: codespell
        entry: tools/hook.sh codespell
        language: system
        types_or: [text]
        exclude: '\.(png|wav|npz|csv)$'
      - id: mypy
        name: mypy
        entry: tools/hook.sh mypy
        language: system
        pass_filenames: false
        types_or: [python, pyi]
