"""Griffe extension: a name the package's ``__init__`` imports and exports wins over a
submodule of the same name.

``mol_paper.simulate`` is the function (``from .simulate import simulate``), as at run
time, not the module ``mol_paper/simulate.py``; griffe by default gives the submodule
precedence, which would document the module under the public name.
"""

from __future__ import annotations

import griffe


class PublicNames(griffe.Extension):
    def on_package(self, *, pkg: griffe.Module, **kwargs) -> None:
        for name in pkg.exports or ():
            name = getattr(name, "name", name)
            target = pkg.imports.get(name)
            member = pkg.members.get(name)
            if (target and member is not None and member.is_module
                    and target != member.path):
                pkg.set_member(name, griffe.Alias(name, target, parent=pkg))
