"""The shipped parameter file, `baseline.toml`, read once: each value with its unit and its
source (a section of the paper, or "assumed" and why), the excitation and analysis defaults
and the named variants. The one module that reads it; `bridge.parameters` builds the
baseline `Bridge` from it and `bridge.files` reads users' files in its layout.
"""
from __future__ import annotations

import tomllib
from importlib import resources
from typing import Any


def _load_file() -> dict[str, Any]:
    with resources.files("bridge").joinpath("baseline.toml").open("rb") as f:
        return tomllib.load(f)


BASELINE_FILE: dict[str, Any] = _load_file()


def values(section: str) -> dict[str, Any]:
    """The values of one section of the file, by name (a fresh dict)."""
    return {name: entry["value"] for name, entry in BASELINE_FILE[section].items()}


def sources(section: str = "bridge") -> dict[str, str]:
    """Where each baseline value comes from, by parameter name (paper section or 'assumed: ...')."""
    return {name: entry["source"] for name, entry in BASELINE_FILE[section].items()}


def units(section: str = "bridge") -> dict[str, str]:
    """The unit of each baseline value, by parameter name."""
    return {name: entry["unit"] for name, entry in BASELINE_FILE[section].items()}


def assumed(section: str = "bridge") -> list[str]:
    """Names of the baseline values the paper does not give (marked 'assumed' in the file)."""
    return [name for name, src in sources(section).items() if src.startswith("assumed")]


EXCITATION: dict[str, float] = values("excitation")
ANALYSIS: dict[str, Any] = values("analysis")
#: what a parameter set's name (`Bridge.variant`) may be: it names a folder under reports/
NAME_PATTERN = r"[A-Za-z0-9][A-Za-z0-9_.-]*"
VARIANTS: dict[str, dict[str, Any]] = BASELINE_FILE.get("variants", {})
