"""Counted nouns and articles in messages ("1 case", "2 cases", "an Immersion")."""

from __future__ import annotations

__all__ = ["count", "with_article", "brief"]


def count(n, noun: str, plural: str | None = None) -> str:
    """``n`` and ``noun`` in the number ``n`` takes: ``count(1, "step")`` is "1 step",
    ``count(3, "step")`` "3 steps" (``plural``: an irregular plural)."""
    return f"{n} {noun if n == 1 else plural or noun + 's'}"


def with_article(word: str) -> str:
    """``word`` after its indefinite article, by its first letter: "an Immersion",
    "a CurlTest"."""
    return f"{'an' if word[:1].lower() in 'aeiou' else 'a'} {word}"


def brief(value, limit: int = 60) -> str:
    """``value`` for a message, short: a dataclass (a Medium, a Sheet, a scene) as its
    type and its ``name`` if it has one (``Medium 'MondiCF'``, ``Sheet``), anything
    else its repr, cut to ``limit`` characters."""
    import dataclasses
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        name = getattr(value, "name", None)
        return type(value).__name__ + (f" {name!r}" if isinstance(name, str) and name else "")
    text = repr(value)
    return text if len(text) <= limit else text[:limit - 1] + "…"
