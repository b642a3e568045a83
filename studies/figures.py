"""Matplotlib for the studies' figures: the headless backend, and :func:`save_figure` (atomic PNG, then closed)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from components.planetary.results import save_figure  # noqa: E402

__all__ = ["plt", "save_figure"]
