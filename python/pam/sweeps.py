"""Parameter sweeps on local threads, a process pool or a dask cluster.

``pam.sweep(run_point, grid)`` calls ``run_point(**point)`` once per point
of ``grid`` and gathers the results in grid order, whatever order the
workers finish in. The kernel releases the GIL while it simulates, so the
default thread pool runs points truly in parallel with no pickling; a
process pool or a ``dask.distributed.Client`` needs a ``run_point`` that
pickles (a module-level function; dask also takes closures).

``run_point`` returns one of:

- a ``pam.Run``: its metrics are its ``fault`` and, if its set-point moves
  and the first move has finished, that move's ``StepMetrics``;
- a mapping of scalar metrics (numbers, strings, booleans, None);
- a pair ``(metrics, run)`` of the two, ``run`` may be None.
"""

from __future__ import annotations

import itertools
import multiprocessing
import os
from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures import Executor, ProcessPoolExecutor, ThreadPoolExecutor, as_completed
from dataclasses import asdict, dataclass
from typing import Any

from pam import _pam
from pam.progress import Progress
from pam.run import Run

Metrics = dict[str, Any]
#: What the sweep's ``executor`` keyword takes by name.
EXECUTORS = ("threads", "processes", "serial")


@dataclass(frozen=True)
class SweepResult:
    """Points, metrics and (when kept) runs of a sweep, aligned by index in
    grid order."""

    points: list[dict[str, Any]]
    metrics: list[Metrics]
    runs: list[Run | None]

    def __len__(self) -> int:
        return len(self.points)

    def frame(self) -> Any:
        """A ``pandas.DataFrame``: one row per point, the grid's columns
        then the metrics' (a metric missing at a point is NaN). Needs
        pandas (not a dependency of pam)."""
        try:
            import pandas as pd  # type: ignore[import-untyped]
        except ImportError as e:
            raise ImportError("SweepResult.frame needs pandas: pip install pandas") from e
        rows = [{**p, **m} for p, m in zip(self.points, self.metrics)]
        return pd.DataFrame(rows, columns=list(dict.fromkeys(k for row in rows for k in row)))

    def run(self, **point: Any) -> Run:
        """The run recorded at the grid point with these values (every
        grid key given). Raises ``PamError`` if there is no such point or
        its run was not kept."""
        for p, run in zip(self.points, self.runs):
            if p == point:
                if run is None:
                    raise _pam.PamError(f"the run at {point} was not kept (keep_runs=False, or run_point returned none)")
                return run
        raise _pam.PamError(f"`point` {point} is not a point of this sweep")


def grid_points(grid: Mapping[str, Sequence[Any]] | Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """The points of ``grid``: a mapping of keyword -> values gives their
    Cartesian product (the last key varying fastest); a sequence of
    mappings gives those points as they are."""
    if isinstance(grid, Mapping):
        if not grid:
            raise _pam.PamError("`grid` is empty: give at least one keyword with its values")
        for key, values in grid.items():
            if not isinstance(key, str) or not key.isidentifier():
                raise _pam.PamError(f"`grid` key {key!r} is not a keyword name")
            if isinstance(values, (str, bytes)) or not isinstance(values, Sequence) or len(values) == 0:
                raise _pam.PamError(f"`grid[{key!r}]` must be a non-empty sequence of values, got {values!r}")
        keys = list(grid)
        return [dict(zip(keys, combo)) for combo in itertools.product(*(grid[k] for k in keys))]
    if isinstance(grid, (str, bytes)) or not isinstance(grid, Sequence) or len(grid) == 0:
        raise _pam.PamError("`grid` must be a mapping of keyword -> values or a non-empty sequence of points")
    points = []
    for i, point in enumerate(grid):
        if not isinstance(point, Mapping) or not all(isinstance(k, str) and k.isidentifier() for k in point):
            raise _pam.PamError(f"`grid[{i}]` must be a mapping of keyword -> value, got {point!r}")
        points.append(dict(point))
    return points


def run_metrics(run: Run) -> Metrics:
    """The metrics a sweep records for a bare ``Run``: its fault and the
    first move's step figures when there is one that finished."""
    metrics: Metrics = {"fault": run.fault}
    if run.joints == 1 and run.fault is None:
        try:
            metrics.update(asdict(run.step_metrics()))
        except ValueError:
            pass  # a set-point that holds, or a move cut off by the run's end
    return metrics


@dataclass(frozen=True)
class _PointTask:
    """``run_point`` wrapped to return ``(metrics, run-or-None)``; it runs
    where the point runs, so with ``keep_runs=False`` a worker sends back
    only the metrics."""

    run_point: Callable[..., Any]
    keep_runs: bool

    def __call__(self, point: dict[str, Any]) -> tuple[Metrics, Run | None]:
        result = self.run_point(**point)
        if isinstance(result, Run):
            metrics, run = run_metrics(result), result
        elif isinstance(result, Mapping):
            metrics, run = dict(result), None
        elif isinstance(result, tuple) and len(result) == 2 and isinstance(result[0], Mapping):
            metrics, run = dict(result[0]), result[1]
            if run is not None and not isinstance(run, Run):
                raise TypeError(f"run_point returned ({type(result[0]).__name__}, {type(run).__name__}): the second item must be a pam.Run or None")
        else:
            raise TypeError(
                f"run_point must return a pam.Run, a mapping of metrics or (metrics, run), got {type(result).__name__}"
            )
        return metrics, run if self.keep_runs else None


def _is_dask_client(executor: Any) -> bool:
    return type(executor).__module__.split(".")[0] == "distributed" and hasattr(executor, "gather")


def _completed(executor: Any, futures: list[Any]) -> Iterator[Any]:
    if _is_dask_client(executor):
        from distributed import as_completed as dask_completed  # type: ignore[import-untyped]

        yield from dask_completed(futures)
    else:
        yield from as_completed(futures)


def sweep(
    run_point: Callable[..., Any],
    grid: Mapping[str, Sequence[Any]] | Sequence[Mapping[str, Any]],
    *,
    executor: str | Executor | Any = "threads",
    max_workers: int | None = None,
    keep_runs: bool = True,
    progress: bool | None = None,
) -> SweepResult:
    """Runs ``run_point(**point)`` at every point of ``grid`` (see
    ``grid_points``) and returns the results in grid order.

    ``executor``: ``"threads"`` (default; a thread pool of ``max_workers``,
    default the CPU count), ``"processes"`` (a process pool; ``run_point``
    must pickle), ``"serial"`` (in this thread, in order: for debugging), a
    ``concurrent.futures.Executor`` of your own, or a
    ``dask.distributed.Client``. ``keep_runs=False`` drops the runs where
    they are made (only metrics travel back). ``progress``: a bar on
    stderr (None: when stderr is a terminal). A point that raises stops the
    sweep with a ``PamError`` naming the point, raised from the original
    error."""
    points = grid_points(grid)
    if max_workers is not None and (isinstance(max_workers, bool) or not isinstance(max_workers, int) or max_workers < 1):
        raise _pam.PamError(f"`max_workers` must be a positive integer, got {max_workers!r}")
    task = _PointTask(run_point, keep_runs)
    results: list[tuple[Metrics, Run | None] | None] = [None] * len(points)
    with Progress(len(points), "sweep", progress, unit="point") as bar:
        if executor == "serial":
            for i, point in enumerate(points):
                results[i] = _checked(task, point)
                bar.update()
        else:
            owned = _owned_executor(executor, max_workers)
            pool: Any = owned if owned is not None else executor
            try:
                futures = [pool.submit(task, point) for point in points]
                index = {id(f): i for i, f in enumerate(futures)}
                for future in _completed(pool, futures):
                    i = index[id(future)]
                    try:
                        results[i] = future.result()
                    except Exception as e:
                        for f in futures:
                            f.cancel()
                        raise _pam.PamError(f"the sweep failed at point {points[i]}: {e}") from e
                    bar.update()
            finally:
                if owned is not None:
                    owned.shutdown(wait=True, cancel_futures=True)
    done = [r for r in results if r is not None]
    return SweepResult(points, [m for m, _ in done], [run for _, run in done])


def _checked(task: _PointTask, point: dict[str, Any]) -> tuple[Metrics, Run | None]:
    try:
        return task(point)
    except Exception as e:
        raise _pam.PamError(f"the sweep failed at point {point}: {e}") from e


def _owned_executor(executor: Any, max_workers: int | None) -> Executor | None:
    """The pool the sweep makes (and shuts down) for a named executor;
    None for one the caller passed in."""
    if isinstance(executor, str):
        if executor == "threads":
            return ThreadPoolExecutor(max_workers=max_workers or os.cpu_count() or 1)
        if executor == "processes":
            # Spawned, not forked: a fork of a process running threads
            # (a progress bar's, a thread pool's) can deadlock.
            context = multiprocessing.get_context("spawn")
            return ProcessPoolExecutor(max_workers=max_workers or os.cpu_count() or 1, mp_context=context)
        raise _pam.PamError(f"`executor` {executor!r} is not one of {EXECUTORS}, an Executor or a dask Client")
    if isinstance(executor, Executor) or _is_dask_client(executor):
        return None
    raise _pam.PamError(f"`executor` {executor!r} is not one of {EXECUTORS}, an Executor or a dask Client")


__all__ = ["EXECUTORS", "SweepResult", "grid_points", "run_metrics", "sweep"]
