"""The documentation: the site builds with every warning an error, the tables in docs/
are what benchmarks/make_tables.py generates from the committed results, and every other
table says that it is the record of a measured change or holds no measurements."""

from __future__ import annotations

import importlib.util
import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]


def _make_tables():
    spec = importlib.util.spec_from_file_location("make_tables",
                                                  ROOT / "benchmarks" / "make_tables.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("make_tables", module)   # its dataclass looks itself up there
    spec.loader.exec_module(module)
    return module


def test_site_builds_strict(tmp_path):
    """A broken link or anchor, a docstring role (``:func:`x```) or cross-reference that
    names nothing, or a docstring parameter that is not in the signature fails the
    build (``--strict``)."""
    out = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict",
                          "-f", str(ROOT / "mkdocs.yml"), "-d", str(tmp_path / "site")],
                         cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr[-4000:]
    api = (tmp_path / "site" / "api" / "index.html").read_text(encoding="utf-8")
    # public names are documented under the path users import them by; `simulate` and
    # `sweep` are the functions, not the modules of the same name
    for name in ("simulate", "Sheet", "IDA", "BackwardEuler", "Solution", "sweep",
                 "presets", "quantities", "mechanics", "io", "plots"):
        assert f'id="mol_paper.{name}"' in api, name
    assert 'id="mol_paper.simulate.simulate"' not in api
    # the docstrings' Sphinx roles became links or names (docs/hooks/griffe_public.py)
    assert ":class:`" not in api and ":func:`" not in api
    assert 'href="#mol_paper.Sheet"' in api
    home = (tmp_path / "site" / "index.html").read_text(encoding="utf-8")
    assert 'href="method/"' in home          # README's docs/method.md link, rewritten


def test_tables_match_results():
    """Every generated table in docs/ equals what the committed CSVs give."""
    mt = _make_tables()
    stale = [page for page, (old, new) in mt.generate().items() if old != new]
    assert not stale, f"regenerate with `python benchmarks/make_tables.py`: {stale}"


def test_a_stale_table_is_detected(tmp_path):
    """The comparison can fail: a hand-edited cell makes the page stale."""
    mt = _make_tables()
    docs = tmp_path / "docs"
    docs.mkdir()
    page = (ROOT / "docs" / "performance.md").read_text(encoding="utf-8")
    assert "| plain MondiCF | 200 |" in page
    (docs / "performance.md").write_text(page.replace("| plain MondiCF | 200 |",
                                                      "| plain MondiCF | 201 |"))
    (old, new), = mt.generate(docs, names=["immersion_cost"]).values()
    assert old != new and "| plain MondiCF | 200 |" in new


def _ledger() -> list[dict]:
    import csv
    with (ROOT / "benchmarks" / "results" / "claims.csv").open(newline="") as fh:
        return list(csv.DictReader(fh))


def _holders(row: dict) -> list[str]:
    return [h.strip() for h in row["held_by"].split(";")]


def _unheld(rows: list[dict], collected: set[str], tables, pages: dict[str, str]) -> list[str]:
    """What in the ledger names nothing: a test id pytest does not collect (a function,
    or one parametrisation ``name[id]``), a table make_tables.py does not generate, a
    record whose commit its page does not name."""
    problems = []
    for row in rows:
        if row["page"] not in pages:
            problems.append(f"{row['claim']}: unknown page {row['page']!r}")
        for h in _holders(row):
            if h.startswith("tests/"):
                if not (h in collected or any(c.startswith(h + "[") for c in collected)):
                    problems.append(f"{row['claim']}: no test {h}")
            elif h.startswith("table:"):
                if h[len("table:"):] not in tables:
                    problems.append(f"{row['claim']}: no generated table {h}")
            elif h.startswith("record:"):
                if h[len("record:"):] not in pages.get(row["page"], ""):
                    problems.append(f"{row['claim']}: {row['page']} does not name {h}")
            else:
                problems.append(f"{row['claim']}: held by {h!r}, not a test, table or record")
    return problems


def test_every_claim_is_held_by_something_that_exists():
    """The ledger of docs/validation.md ("What holds each published number"): every test
    it names is collected by pytest (a renamed or deleted test turns this red), every
    table is generated, every record's commit is named on its page."""
    rows = _ledger()
    assert len(rows) >= 80
    files = sorted({h.split("::")[0] for r in rows for h in _holders(r)
                    if h.startswith("tests/")})
    out = subprocess.run([sys.executable, "-m", "pytest", "--collect-only", "-q",
                          "--run-slow", "-p", "no:cacheprovider", *files],
                         cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
    collected = {line.strip() for line in out.stdout.splitlines() if "::" in line}
    pages = {"README.md": (ROOT / "README.md").read_text(encoding="utf-8")}
    pages.update({p: (ROOT / "docs" / p).read_text(encoding="utf-8")
                  for p in ("validation.md", "method.md", "performance.md", "wicking.md")})
    tables = _make_tables().TABLES
    assert _unheld(rows, collected, tables, pages) == []
    # and the check can fail: a renamed test, a missing table, an unnamed commit
    bad = [dict(claim="x", page="method.md", held_by=h) for h in
           ("tests/test_docs.py::test_no_such_test", "table:no_such_table", "record:0000000")]
    assert len(_unheld(bad, collected, tables, pages)) == 3


_MARKERS = ("<!-- record:", "<!-- reference -->")


def unmarked_tables(text: str, regions: dict[str, str]) -> list[int]:
    """Line numbers (1-based) of the Markdown tables in ``text`` that are neither
    generated (inside a region of ``regions``, begin marker → end marker) nor marked as
    the record of a change or a reference table on the line before them."""
    lines = text.splitlines()
    bad, end, previous = [], None, ""
    for i, line in enumerate(lines):
        stripped = line.strip()
        if end is None and stripped in regions:
            end = regions[stripped]
        elif stripped == end:
            end = None
        is_start = (stripped.startswith("|") and i + 1 < len(lines)
                    and lines[i + 1].strip().startswith("|")
                    and set(lines[i + 1].strip()) <= set("|-: ")
                    and (i == 0 or not lines[i - 1].strip().startswith("|")))
        if is_start and end is None and not previous.startswith(_MARKERS):
            bad.append(i + 1)
        if stripped:
            previous = stripped
    return bad


def test_every_table_is_generated_a_record_or_a_reference():
    """Every table of README and docs/ is rendered from committed results by
    make_tables.py, or says it is the record of a measured change (which commits, which
    command), or holds no measurements: a hand-typed table of the current code's numbers
    fails."""
    regions = {t.begin: t.end for t in _make_tables().TABLES.values()}
    pages = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
    bad = {p.name: unmarked_tables(p.read_text(encoding="utf-8"), regions) for p in pages}
    bad = {name: rows for name, rows in bad.items() if rows}
    assert not bad, f"tables without a marker (page: lines): {bad}"


def test_an_unmarked_table_is_detected():
    """The check can fail: a hand-typed table is found, a marked one is not."""
    table = "| a | b |\n|---|---|\n| 1 | 2 |\n"
    regions = {"<!-- table:x -->": "<!-- /table -->"}
    assert unmarked_tables("text\n\n" + table, regions) == [3]
    assert unmarked_tables("<!-- reference -->\n" + table, regions) == []
    assert unmarked_tables("<!-- record: x, measured at abc, cmd -->\n\n" + table,
                           regions) == []
    assert unmarked_tables("<!-- table:x -->\n" + table + "<!-- /table -->\n", regions) == []
    assert unmarked_tables("<!-- table:x -->\n<!-- /table -->\n" + table, regions) == [3]


def test_the_simulate_modules_names_are_written_as_they_import():
    """``mol_paper.simulate`` is the function (``import mol_paper`` binds it over the
    module's name), so ``mol_paper.simulate.scene_solver`` does not exist as an attribute:
    the docs write the module's other names as ``from mol_paper.simulate import NAME``,
    and each such import works."""
    import re

    import mol_paper
    assert callable(mol_paper.simulate) and not hasattr(mol_paper.simulate, "scene_solver")
    pages = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
    imported = set()
    for page in pages:
        text = page.read_text()
        wrong = re.findall(r"mol_paper\.simulate\.(?!simulate\b)\w+", text)
        assert not wrong, (page.name, wrong)
        for names in re.findall(r"from mol_paper\.simulate import\s+([\w,\s]+)", text):
            imported |= {n.strip() for n in names.split(",") if n.strip()}
    assert {"scene_solver", "STRIP_GROWTH", "check_memory", "memory_estimate",
            "available_memory"} <= imported
    namespace: dict = {}
    exec(f"from mol_paper.simulate import {', '.join(sorted(imported))}", namespace)
