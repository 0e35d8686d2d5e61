"""How a robustness variant's changed value is printed in its name (and its results/
directory): values that print alike would name one variant."""

from __future__ import annotations


def variant_number(value: float) -> str:
    return f"{float(value):g}"
