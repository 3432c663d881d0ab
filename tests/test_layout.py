"""The package's layout: no import cycles, no private names across modules, lazy
top-level imports, the modules that do not integrate work without SUNDIALS, and the
old flat module paths still work (with a DeprecationWarning)."""

import ast
import importlib
import subprocess
import sys
import warnings
from pathlib import Path

import pytest

import mol_paper

PACKAGE = Path(mol_paper.__file__).parent
ROOT = PACKAGE.parent


def _modules() -> dict[str, Path]:
    out = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = list(path.relative_to(ROOT).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


MODULES = _modules()


def _is_package(name: str) -> bool:
    return MODULES[name].name == "__init__.py"


def _runtime_nodes(tree):
    """Every node of ``tree`` except those under ``if TYPE_CHECKING:`` (never run)."""
    stack = [tree]
    while stack:
        node = stack.pop()
        yield node
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and isinstance(child.test, ast.Name) \
                    and child.test.id == "TYPE_CHECKING":
                stack.extend(child.orelse)
                continue
            stack.append(child)


def _imports(name: str):
    """``(target module, imported name or None, node)`` of every import ``name`` runs,
    at module level or inside a function."""
    tree = ast.parse(MODULES[name].read_text())
    package = name if _is_package(name) else name.rpartition(".")[0]
    for node in _runtime_nodes(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] == "mol_paper":
                    yield alias.name, None, node
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.split(".")[0] != "mol_paper":
                continue
            for alias in node.names:
                sub = f"{target}.{alias.name}"
                yield (sub, None, node) if sub in MODULES else (target, alias.name, node)


def _graph() -> dict[str, set[str]]:
    graph = {}
    for name in MODULES:
        deps = set()
        # the packages that hold this module: initialised before it, never by it
        own = {".".join(name.split(".")[:k]) for k in range(1, name.count(".") + 1)}
        for target, _, _ in _imports(name):
            parts = target.split(".")
            # importing a module runs the __init__ of every package above it too
            deps.update(p for p in (".".join(parts[:k]) for k in range(1, len(parts) + 1))
                        if p in MODULES and (p not in own or p == target))
        deps.discard(name)
        graph[name] = deps
    return graph


def _cycle(graph):
    """One import cycle as a list of modules, or None."""
    state, path = {}, []

    def visit(n):
        state[n] = "open"
        path.append(n)
        for m in sorted(graph[n]):
            if state.get(m) == "open":
                return path[path.index(m):] + [m]
            if m not in state:
                found = visit(m)
                if found:
                    return found
        state[n] = "done"
        path.pop()
        return None

    for n in sorted(graph):
        if n not in state:
            found = visit(n)
            if found:
                return found
    return None


def test_the_cycle_finder_finds_a_cycle():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set(), "c": {"a", "b"}}) is None


def test_no_import_cycles_among_the_modules():
    graph = _graph()
    assert "mol_paper.problem.parameters" in graph and "mol_paper.io" in graph
    assert "mol_paper.solution" in graph["mol_paper.io"]   # the graph sees real edges
    assert _cycle(graph) is None, " → ".join(_cycle(graph))


def _private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def test_no_module_uses_another_modules_private_names():
    found = []
    for name in MODULES:
        tree = ast.parse(MODULES[name].read_text())
        module_aliases = set()
        for target, imported, node in _imports(name):
            for alias in node.names:
                if imported is not None and alias.name == imported and _private(imported) \
                        and target != name:
                    found.append(f"{name}: from {target} import {imported}")
                if imported is None and f"{target}".endswith(alias.name.split(".")[-1]):
                    module_aliases.add(alias.asname or alias.name.split(".")[0])
        for node in _runtime_nodes(tree):
            if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) \
                    and node.value.id in module_aliases and _private(node.attr):
                found.append(f"{name}: {node.value.id}.{node.attr}")
    assert found == [], found


def test_import_mol_paper_imports_no_submodule_until_a_name_is_used():
    code = ("import sys, mol_paper as mp\n"
            "loaded = [m for m in sys.modules if m.startswith('mol_paper.')]\n"
            "assert loaded == ['mol_paper._compat'], loaded   # the deprecated-path finder\n"
            "assert 'sksundae' not in sys.modules and 'scipy' not in sys.modules\n"
            "import mol_paper.simulate\n"   # the submodule does not hide the function
            "assert callable(mp.simulate) and not isinstance(mp.simulate, type(sys))\n"
            "assert mp.simulate is sys.modules['mol_paper.simulate'].simulate\n"
            "for n in mp.__all__: getattr(mp, n)\n")
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT,
                   env={"PYTHONPATH": str(ROOT), "PATH": ""})


def test_problem_laws_and_mechanics_work_without_sundials():
    code = ("import sys\n"
            "sys.modules['sksundae'] = None   # unimportable\n"
            "import mol_paper.mechanics, mol_paper.problem, mol_paper.laws\n"
            "import mol_paper.problem.serialise, mol_paper.problem.presets as P\n"
            "import mol_paper as mp\n"
            "sheet = mp.Sheet(P.MONDI_CF, P.COATING, 'both')\n"
            "scene = mp.Immersion(sheet, P.DW)\n"
            "assert mp.problem.scene_from_dict(mp.problem.scene_to_dict(scene)) == scene\n"
            "import numpy as np\n"
            "plain = mp.Sheet(P.MONDI_CF)\n"
            "z = np.linspace(0.0, plain.thickness, 5)\n"
            "eps, kappa = mp.sheet_response(plain, z, np.full(5, 'paper'), np.zeros((2, 5)))\n"
            "assert np.all(eps == 0.0) and np.all(kappa == 0.0)\n"
            "assert 'mol_paper.integrate' not in sys.modules\n"
            "try:\n"
            "    mp.simulate\n"
            "except ImportError:\n"
            "    pass\n"
            "else:\n"
            "    raise AssertionError('simulate needs sksundae')\n")
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT,
                   env={"PYTHONPATH": str(ROOT), "PATH": ""})


OLD_PATHS = {"parameters": "problem.parameters", "presets": "problem.presets",
             "scenes": "problem.scenes", "quantities": "analysis.quantities",
             "measured": "analysis.measured", "fitting": "analysis.fitting",
             "calibration": "analysis.calibration", "sweep": "studies.sweep",
             "discretisation": "transport.dae", "mesh": "transport.mesh",
             "stack": "transport.stack", "integrators": "integrate",
             "similarity": "analysis.similarity"}


@pytest.mark.parametrize("old", list(OLD_PATHS))
def test_old_module_paths_are_deprecated_aliases_of_the_new_modules(old):
    new = importlib.import_module(f"mol_paper.{OLD_PATHS[old]}")
    sys.modules.pop(f"mol_paper.{old}", None)
    with pytest.warns(DeprecationWarning, match=f"mol_paper.{OLD_PATHS[old]}"):
        alias = importlib.import_module(f"mol_paper.{old}")
    assert alias is new
    # the package keeps its public names: mp.sweep is still the function
    assert callable(mol_paper.sweep) and not isinstance(mol_paper.sweep, type(sys))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert mol_paper.presets is importlib.import_module(
            "mol_paper.problem.presets")


@pytest.mark.parametrize("name", ["io", "mechanics", "plots", "presets", "quantities"])
def test_the_documented_modules_are_attributes_of_the_package(name):
    """docs/api.md documents these as ``mol_paper.<name>``: ``mp.<name>`` must work
    without an explicit submodule import (the package is lazy)."""
    code = (f"import mol_paper as mp; m = mp.{name}; import types; "
            f"assert isinstance(m, types.ModuleType), m")
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT)


MAX_FUNCTION_LINES = 80
MAX_CLASS_LINES = 300
# Functions and classes over the limits, to be split; the list only shrinks: an entry
# that is gone or within its limit fails the test until it is removed from here.
TOO_LONG: set[str] = set()


def _definitions(name: str):
    """``(qualified name, ast node)`` of every function and class defined in ``name``."""
    def walk(node, prefix):
        for child in ast.iter_child_nodes(node):
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                qualname = f"{prefix}{child.name}"
                yield qualname, child
                yield from walk(child, qualname + ".")
            else:
                yield from walk(child, prefix)
    yield from walk(ast.parse(MODULES[name].read_text()), "")


def _too_long() -> dict[str, int]:
    found = {}
    for name in MODULES:
        for qualname, node in _definitions(name):
            lines = node.end_lineno - node.lineno + 1    # docstring included
            limit = MAX_CLASS_LINES if isinstance(node, ast.ClassDef) else MAX_FUNCTION_LINES
            if lines > limit:
                found[f"{name}:{qualname}"] = lines
    return found


def test_no_function_over_80_lines_and_no_class_over_300():
    found = _too_long()
    assert "mol_paper.analysis.calibration:calibrate" in {   # the scan sees functions
        f"{n}:{q}" for n in MODULES for q, _ in _definitions(n)}
    new = {k: v for k, v in found.items() if k not in TOO_LONG}
    assert new == {}, f"split these (lines): {new}"
    done = sorted(TOO_LONG - set(found))
    assert done == [], f"within the limits now: remove {done} from TOO_LONG"


def test_a_deprecated_alias_reached_by_a_test_fails_it():
    """pyproject.toml turns mol_paper's own DeprecationWarnings into errors in the tests
    (the tests of the aliases catch them with pytest.warns); other packages' stay
    warnings."""
    from mol_paper.analysis.fitting import with_fitted_law
    from mol_paper.problem import presets as P
    with pytest.raises(DeprecationWarning, match="by its class"):
        with_fitted_law(P.MONDI_CF, "brooks_corey")
    sys.modules.pop("mol_paper.fitting", None)
    with pytest.raises(DeprecationWarning, match="import mol_paper.analysis.fitting"):
        importlib.import_module("mol_paper.fitting")
    with warnings.catch_warnings(record=True) as caught:
        warnings.warn("numpy.thing is deprecated", DeprecationWarning, stacklevel=1)
    assert [str(w.message) for w in caught] == ["numpy.thing is deprecated"]


TESTS = Path(__file__).parent


def _test_module_imports(path: Path, test_modules: set[str]) -> list[str]:
    """The test modules (and conftests) a test file imports."""
    found = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            names = [node.module or ""] + [alias.name for alias in node.names
                                           if not node.module]
        else:
            continue
        found += [n for n in names if set(n.split(".")) & (test_modules | {"conftest"})]
    return found


def test_no_test_module_imports_another(tmp_path):
    """Shared test code lives in helper modules (``tests/extreme_cases.py``,
    ``tests/laws/law_cases.py``) or fixtures, not in another test module: importing
    one collects its tests twice over and ties the two files' layout together."""
    paths = sorted(TESTS.rglob("test_*.py"))
    test_modules = {p.stem for p in paths}
    assert "test_layout" in test_modules and "test_laws_curl" in test_modules
    found = {str(p.relative_to(TESTS)): _test_module_imports(p, test_modules)
             for p in paths}
    assert {k: v for k, v in found.items() if v} == {}
    # the check sees what it looks for
    probe = tmp_path / "test_probe.py"
    probe.write_text("import numpy\nfrom law_cases import LAWS\n"
                     "from test_laws_end_to_end import x\nimport conftest\n")
    assert _test_module_imports(probe, test_modules) == ["test_laws_end_to_end", "conftest"]


def test_test_basenames_are_unique_and_folders_are_not_packages():
    """pytest imports test files by basename (rootdir-relative, no ``__init__.py``)."""
    stems = [p.stem for p in TESTS.rglob("test_*.py")]
    assert len(stems) == len(set(stems)), sorted(s for s in stems if stems.count(s) > 1)
    assert list(TESTS.rglob("__init__.py")) == []
