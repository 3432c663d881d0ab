"""Counted nouns and articles in messages ("1 case", "2 cases", "an Immersion")."""

from __future__ import annotations

__all__ = ["count", "with_article"]


def count(n, noun: str, plural: str | None = None) -> str:
    """``n`` and ``noun`` in the number ``n`` takes: ``count(1, "step")`` is "1 step",
    ``count(3, "step")`` "3 steps" (``plural``: an irregular plural)."""
    return f"{n} {noun if n == 1 else plural or noun + 's'}"


def with_article(word: str) -> str:
    """``word`` after its indefinite article, by its first letter: "an Immersion",
    "a CurlTest"."""
    return f"{'an' if word[:1].lower() in 'aeiou' else 'a'} {word}"
