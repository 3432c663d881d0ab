"""Lazy exports of a package (PEP 562): a name is imported on first use."""

from __future__ import annotations

import importlib

__all__ = ["exports"]


def exports(package: str, table: dict[str, str]):
    """``(__getattr__, __dir__)`` for ``package`` that import ``name`` from the
    submodule ``table[name]`` (relative to ``package``) on first access."""
    def __getattr__(name: str):
        if name not in table:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        return getattr(importlib.import_module(f"{package}.{table[name]}"), name)

    def __dir__() -> list[str]:
        return sorted(table)

    return __getattr__, __dir__
