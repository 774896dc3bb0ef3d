"""Figs. 5–9 from synthetic TG/ETG logs: written, the right size, not blank, no pyplot state."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from browser import non_background_fraction, read_png
from synthetic_log import make_synthetic_log

from etg_drake.params import RobotParams
from etg_drake.plots import DPI, FIG_SIZE_IN, write_paper_figures


def _tau_tg(t: np.ndarray) -> np.ndarray:
    tau = np.zeros((t.size, 6))
    tau[:, 0] = 2.0 * np.exp(-t)
    tau[:, 1] = 1.8 * np.exp(-t)
    return tau


def _tau_etg(t: np.ndarray) -> np.ndarray:
    tau = np.zeros((t.size, 6))
    tau[:, 0] = 0.18 * np.sin(np.pi * t / 6.0)
    tau[:, 1] = 0.17 * np.sin(np.pi * t / 6.0)
    return tau


@pytest.fixture(scope="module")
def figures(tmp_path_factory: pytest.TempPathFactory) -> list[Path]:
    tg = make_synthetic_log(
        generator="tg", duration=6.0, tau=_tau_tg, accel_sines=[(1, 14.0, 0.5), (2, 15.0, 0.8)]
    )
    etg = make_synthetic_log(
        generator="etg", duration=6.0, decay_s=1.2, tau=_tau_etg, accel_sines=[(1, 14.0, 0.1), (2, 15.0, 0.2)]
    )
    return write_paper_figures(tg, etg, RobotParams(), tmp_path_factory.mktemp("figs"))


def test_all_five_figures_are_written_with_their_names(figures: list[Path]) -> None:
    assert [p.name for p in figures] == list(FIG_SIZE_IN)
    for p in figures:
        assert p.is_file() and p.stat().st_size > 10_000, p
    assert sorted(q.name for q in figures[0].parent.iterdir()) == sorted(FIG_SIZE_IN)  # no temp files left


def test_figures_have_the_expected_size_and_are_not_blank(figures: list[Path]) -> None:
    for p in figures:
        image = read_png(p)
        w_in, h_in = FIG_SIZE_IN[p.name]
        assert image.shape[:2] == (round(h_in * DPI), round(w_in * DPI)), p.name
        frac = non_background_fraction(p)
        assert 0.02 < frac < 0.6, (p.name, frac)  # drawn on, but not a solid fill


def test_no_pyplot_state(figures: list[Path]) -> None:
    assert figures
    if "matplotlib.pyplot" in sys.modules:
        import matplotlib.pyplot as plt

        assert plt.get_fignums() == []


def test_a_log_without_accel_still_gives_figures(tmp_path: Path) -> None:
    tg = make_synthetic_log(generator="tg", duration=2.0)
    etg = make_synthetic_log(generator="etg", duration=2.0)
    for key in ("accel", "accel_t"):
        del etg[key]
    paths = write_paper_figures(tg, etg, RobotParams(), tmp_path)
    assert len(paths) == 5 and all(p.stat().st_size > 5_000 for p in paths)
