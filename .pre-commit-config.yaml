# Formatting and linting as habits: `pip install pre-commit && pre-commit install` runs
# these on the files of each commit; `pre-commit run --all-files` on the whole tree.
# The configurations: [tool.ruff] in pyproject.toml, .clang-format.
exclude: ^(build|research|docs/gallery|docs/reference/generated)/
repos:
  - repo: https://github.com/astral-sh/ruff-pre-commit
    rev: v0.17.8
    hooks:
      - id: ruff
        args: [--fix]
      - id: ruff-format
  - repo: https://github.com/pre-commit/mirrors-clang-format
    rev: v23.1.5
    hooks:
      - id: clang-format
        types_or: [c++]
  - repo: https://github.com/pre-commit/pre-commit-hooks
    rev: v5.0.0
    hooks:
      - id: check-toml
      - id: check-yaml
      - id: end-of-file-fixer
      - id: trailing-whitespace
