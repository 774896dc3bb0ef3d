"""``etg-drake sweep``: many scenarios, run in parallel on Dask, tabulated.

:mod:`~etg_drake.sweep.spec` is the sweep file, :mod:`~etg_drake.sweep.expand`
its expansion into runs (fields named by :mod:`~etg_drake.sweep.paths`),
:mod:`~etg_drake.sweep.tasks` the random point-to-point tasks,
:mod:`~etg_drake.sweep.run` the client (submission, stop, progress) on the cluster of
:mod:`~etg_drake.sweep.cluster`, into the directory of :mod:`~etg_drake.sweep.outdir`
(``sweep.json``, resume),
:mod:`~etg_drake.sweep.worker` what runs on a worker and
:mod:`~etg_drake.sweep.results` the tables and figures.  docs/sweep.md
describes the whole.
"""

from etg_drake.sweep.cluster import MissingExtraError, ensure_warm_up, local_cluster, require_distributed
from etg_drake.sweep.expand import expand_runs
from etg_drake.sweep.outdir import COMPLETE_STATUSES, SweepDirError, prepare_out_dir, run_is_complete
from etg_drake.sweep.paths import get_path, set_path
from etg_drake.sweep.results import (
    collect_rows,
    csv_text,
    summarize,
    summary_markdown,
    write_figures,
    write_results,
)
from etg_drake.sweep.run import SweepReport, execute, run_sweep
from etg_drake.sweep.spec import (
    Axis,
    Grid,
    RandomSpec,
    RunSpec,
    SweepSpec,
    UniformDraw,
    load_sweep,
    random_suite,
)
from etg_drake.sweep.tasks import (
    RANDOM_TASK_DURATION_S,
    RandomTask,
    TaskDraw,
    draw_random_tasks,
    draw_tasks,
    task_target,
)
from etg_drake.sweep.worker import WarmUpPlugin, run_task, warm_up

__all__ = [
    "COMPLETE_STATUSES",
    "RANDOM_TASK_DURATION_S",
    "Axis",
    "Grid",
    "MissingExtraError",
    "RandomSpec",
    "RandomTask",
    "RunSpec",
    "SweepDirError",
    "SweepReport",
    "SweepSpec",
    "TaskDraw",
    "UniformDraw",
    "WarmUpPlugin",
    "collect_rows",
    "csv_text",
    "draw_random_tasks",
    "draw_tasks",
    "ensure_warm_up",
    "execute",
    "expand_runs",
    "get_path",
    "load_sweep",
    "local_cluster",
    "prepare_out_dir",
    "random_suite",
    "require_distributed",
    "run_is_complete",
    "run_sweep",
    "run_task",
    "set_path",
    "summarize",
    "summary_markdown",
    "task_target",
    "warm_up",
    "write_figures",
    "write_results",
]
