"""MkDocs hook: README.md becomes the site's home page and examples/README.md its
examples page, read at build time so that each text lives in one file only.

Their links are written for a reader of the repository (``docs/method.md``,
``examples/README.md``); here they are rewritten to the pages of the site, so that
``mkdocs build --strict`` checks them like every other link.
"""

from __future__ import annotations

import pathlib
import re

from mkdocs.structure.files import File

ROOT = pathlib.Path(__file__).resolve().parents[2]
# (source in the repository, page of the site)
PAGES = (("README.md", "index.md"), ("examples/README.md", "examples.md"))
_LINK = re.compile(r"\]\((?!https?://|#)([^)\s]+)\)")


def site_link(target: str, source: str) -> str:
    """The site page of a link ``target`` written in the repository file ``source``."""
    path, sep, anchor = target.partition("#")
    resolved = (ROOT / source).parent.joinpath(path).resolve().relative_to(ROOT).as_posix()
    pages = {src: page for src, page in PAGES}
    if resolved in pages:
        resolved = pages[resolved]
    elif resolved.startswith("docs/"):
        resolved = resolved[len("docs/"):]
    return resolved + sep + anchor


def on_files(files, config):
    for source, page in PAGES:
        text = (ROOT / source).read_text(encoding="utf-8")
        text = _LINK.sub(lambda m, s=source: f"]({site_link(m.group(1), s)})", text)
        files.append(File.generated(config, page, content=text))
    return files
