"""Words of the studies' summaries computed from their numbers, so that a summary never says what the data no longer show.

A study states a claim of the paper, the criterion that decides it on our data, and the verdict that
:func:`verdict` (or :func:`partial_verdict`) derives from the numbers; directions and comparisons
("rises", "lower", "3.1× lower") come from :func:`direction`, :func:`relation` and :func:`times`. A
sentence that explains a difference is written only when the numbers show that difference.
"""

from __future__ import annotations

REPRODUCED, PARTLY, NOT_REPRODUCED = "reproduced", "partly reproduced", "not reproduced"


def verdict(holds: bool) -> str:
    """"reproduced" when the claim's criterion holds on our data, else "not reproduced"."""
    return REPRODUCED if holds else NOT_REPRODUCED


def partial_verdict(holding: int, of: int) -> str:
    """The verdict of a claim made of ``of`` parts of which ``holding`` hold: all, some or none."""
    if not 0 <= holding <= of or of < 1:
        raise ValueError(f"partial_verdict: holding = {holding} must lie in 0 … of = {of}, of ≥ 1")
    return REPRODUCED if holding == of else NOT_REPRODUCED if holding == 0 else PARTLY


def direction(change: float, tolerance: float, words: tuple[str, str, str] = ("rises", "falls", "does not change")) -> str:
    """``words[0]`` if ``change`` > ``tolerance``, ``words[1]`` if ``change`` < −``tolerance``, else ``words[2]``."""
    if tolerance < 0:
        raise ValueError(f"direction: tolerance = {tolerance} must be ≥ 0")
    return words[0] if change > tolerance else words[1] if change < -tolerance else words[2]


def relation(value: float, reference: float, words: tuple[str, str, str] = ("above", "below", "equal to")) -> str:
    """``words[0]`` if ``value`` > ``reference``, ``words[1]`` if below, ``words[2]`` if equal."""
    return words[0] if value > reference else words[1] if value < reference else words[2]


def times(value: float, reference: float, words: tuple[str, str] = ("higher", "lower")) -> str:
    """How many times ``value`` is above or below ``reference`` (both > 0): "3.1× higher", "2.0× lower"."""
    if value <= 0 or reference <= 0:
        raise ValueError(f"times: value = {value} and reference = {reference} must both be > 0")
    ratio = value / reference
    return f"{ratio:.1f}× {words[0]}" if ratio >= 1 else f"{1 / ratio:.1f}× {words[1]}"


def percent_change(value: float, reference: float, words: tuple[str, str] = ("more", "less")) -> str:
    """``value`` against ``reference`` (≠ 0) in percent of |reference|: "44 % less", "12 % more"."""
    if reference == 0:
        raise ValueError("percent_change: the reference must not be 0")
    change = 100 * (value - reference) / abs(reference)
    return f"{abs(change):.0f} % {words[0] if change >= 0 else words[1]}"
