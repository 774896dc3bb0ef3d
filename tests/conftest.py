"""Shared fixtures: the paper's experiment, run once per test session and read by every test that needs it."""

from __future__ import annotations

import pytest

from etg_drake.paper import PaperResult, run_paper


@pytest.fixture(scope="session")
def paper_run(tmp_path_factory: pytest.TempPathFactory) -> PaperResult:
    """`etg-drake paper`'s code path to the end: TG and ETG, 12 s each, on the elastic plant and welded,
    with the figures and the replay (``tg``, ``etg``, ``tg_rigid``, ``etg_rigid`` in ``outcomes``)."""
    return run_paper(tmp_path_factory.mktemp("paper_full"), show_progress=False)
