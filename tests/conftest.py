"""Shared test fixtures: paths of the shipped configurations."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = ROOT / "components" / "planetary" / "configs"


@pytest.fixture
def lin_parker_config() -> Path:
    """The Lin & Parker (1999) example configuration."""
    return CONFIGS / "lin_parker_1999.toml"
