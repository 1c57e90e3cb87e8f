# Hooks run from the project's own venv (`make install` puts ruff there): hook repositories
# cannot be cloned on every machine this project builds on. `make test` runs the same check.
repos:
  - repo: local
    hooks:
      - id: ruff
        name: ruff (pyflakes, bugbear, complexity; pyproject.toml [tool.ruff])
        entry: .venv/bin/ruff check --force-exclude
        language: system
        types: [python]
      - id: clang-format
        name: clang-format (LAMMPS's style, fixes/.clang-format)
        entry: .venv/bin/clang-format --dry-run --Werror --style=file:fixes/.clang-format
        language: system
        files: ^fixes/.*\.(h|cpp)$
