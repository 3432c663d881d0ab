"""Griffe extension for the API reference.

1. A name the package's ``__init__`` imports and exports wins over a submodule of the
   same name: ``mol_paper.simulate`` is the function (``from .simulate import
   simulate``), as at run time, not the module ``mol_paper/simulate.py`` (griffe by
   default gives the submodule precedence).
2. The docstrings' Sphinx roles (``:class:`Medium```, ``:func:`~mol_paper.io.save```,
   ``:meth:`title <target>```) are resolved against the package: a target documented on
   the site becomes a link, any other an inline name, and a target that names nothing
   is a warning (an error in ``mkdocs build --strict``): a stale cross-reference fails.
"""

from __future__ import annotations

import importlib.util
import re

import griffe

ROLE = re.compile(r":(?:class|func|meth|mod|attr|data|exc|obj):`([^`<]*?)\s*(?:<([^`>]+)>)?`")
# modules documented whole on the API page (besides the names in ``__all__``)
WHOLE_MODULES = ("presets", "quantities", "mechanics", "io", "plots")


def _lookup(pkg: griffe.Module, path: str):
    """The object at dotted ``path`` inside ``pkg`` (aliases and base classes followed),
    or None."""
    parts = path.split(".")
    if parts[0] != pkg.name:
        return None
    obj = pkg
    for part in parts[1:]:
        try:
            if obj.is_alias:
                obj = obj.final_target
            members = obj.all_members if obj.is_class else obj.members
            obj = members[part]
        except (KeyError, griffe.AliasResolutionError, griffe.CyclicAliasError):
            return None
    return obj


def resolve(pkg: griffe.Module, where, target: str) -> str | None:
    """Full path of the role ``target`` written in the docstring of ``where`` (searched
    as written, from the enclosing scopes outwards, then at the package's top level);
    ``"external:…"`` for an importable module outside the package; None if unknown."""
    target = target.lstrip("~.")
    scope = where
    candidates = [target]
    while scope is not None:
        candidates.append(f"{scope.path}.{target}")
        scope = scope.parent
    candidates.append(f"{pkg.name}.{target}")
    for cand in candidates:
        obj = _lookup(pkg, cand)
        if obj is not None:
            try:
                return obj.final_target.path if obj.is_alias else obj.path
            except (griffe.AliasResolutionError, griffe.CyclicAliasError):
                return None     # an import that names nothing
    top = target.split(".")[0]
    if top != pkg.name and importlib.util.find_spec(top) is not None:
        return "external:" + target
    return None


def public_paths(pkg: griffe.Module) -> dict[str, str]:
    """Where the API page documents things: defining path → public path."""
    out = {}
    for name in pkg.exports or ():
        name = getattr(name, "name", name)
        real = pkg.imports.get(name)     # what ``__init__`` imports under that name
        if real is None:
            member = pkg.members.get(name)
            if member is None:
                continue
            real = member.final_target.path if member.is_alias else member.path
        out[real] = f"{pkg.name}.{name}"
    for name in WHOLE_MODULES:
        out[f"{pkg.name}.{name}"] = f"{pkg.name}.{name}"
    return out


def _public(path: str, public: dict[str, str]) -> str | None:
    """The site's path of ``path`` (a documented object or a public member of one)."""
    for real, shown in public.items():
        if path == real:
            return shown
        if path.startswith(real + "."):
            rest = path[len(real) + 1:]
            if not any(part.startswith("_") for part in rest.split(".")):
                return f"{shown}.{rest}"
    return None


def _objects(obj):
    yield obj
    for member in obj.members.values():
        if not member.is_alias:
            yield from _objects(member)


def unresolved_roles(pkg: griffe.Module) -> list[tuple[str, str]]:
    """(object path, role) of every role whose target names nothing."""
    bad = []
    for obj in _objects(pkg):
        if obj.docstring:
            for m in ROLE.finditer(obj.docstring.value):
                if resolve(pkg, obj, m.group(2) or m.group(1)) is None:
                    bad.append((obj.path, m.group(0)))
    return bad


class PublicNames(griffe.Extension):
    def on_package(self, *, pkg: griffe.Module, **kwargs) -> None:
        # the roles first, while every submodule is still reachable by its path
        public = public_paths(pkg)
        for obj in list(_objects(pkg)):
            if obj.docstring:
                obj.docstring.value = ROLE.sub(
                    lambda m, obj=obj: self._render(pkg, obj, m, public),
                    obj.docstring.value)
        for name in pkg.exports or ():
            name = getattr(name, "name", name)
            target = pkg.imports.get(name)
            member = pkg.members.get(name)
            if (target and member is not None and member.is_module
                    and target != member.path):
                pkg.set_member(name, griffe.Alias(name, target, parent=pkg))

    @staticmethod
    def _render(pkg, obj, m, public) -> str:
        text, target = m.group(1), m.group(2)
        written = (target or text).strip()
        title = text if target else written.lstrip("~.")
        if not target and written.startswith("~"):
            title = title.split(".")[-1]
        path = resolve(pkg, obj, written)
        if path is None:
            griffe.logger.warning(f"{obj.path}: cross-reference {m.group(0)} names nothing")
            return f"`{title}`"
        shown = None if path.startswith("external:") else _public(path, public)
        # a link only to what the page renders: objects with a docstring of their own
        if shown and not _lookup(pkg, path).docstring:
            shown = None
        return f"[`{title}`][{shown}]" if shown else f"`{title}`"
