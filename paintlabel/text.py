"""Words in the one-line summaries and messages a user reads."""

from __future__ import annotations


def count(number: int, noun: str, plural: str | None = None) -> str:
    """``count(1, "attempt")`` -> "1 attempt", ``count(3, "attempt")`` -> "3 attempts"."""
    return f"{number} {noun if number == 1 else plural or noun + 's'}"
