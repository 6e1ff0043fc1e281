"""pam.sweep: the same points give the same results on every executor
(serial, threads, a spawned process pool, a two-worker dask cluster), in
grid order, with errors naming the point; and the seed 000 force map it
runs."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import pam
from pam import seed000
from pam.sweeps import grid_points, sweep

GRID = {"tip_mass": [0.0, 3.0], "target_deg": [35.0, 40.0]}


def step_point(tip_mass: float, target_deg: float) -> pam.Run:
    """A module-level point function, so a process pool can pickle it."""
    return pam.simulate(
        pam.Rig(tip_mass=tip_mass), pam.CascadeLoop(), pam.Setpoint(30.0, slope_deg_s=20.0, steps=[(0.1, target_deg)]),
        duration=1.2,
    )


def failing_point(tip_mass: float, target_deg: float) -> dict[str, float]:
    if tip_mass > 1.0:
        raise RuntimeError("no rig for this mass")
    return {"ok": 1.0}


@pytest.fixture(scope="module")
def serial() -> pam.SweepResult:
    return sweep(step_point, GRID, executor="serial")


def test_grid_is_the_product_in_key_order() -> None:
    assert grid_points(GRID) == [
        {"tip_mass": 0.0, "target_deg": 35.0}, {"tip_mass": 0.0, "target_deg": 40.0},
        {"tip_mass": 3.0, "target_deg": 35.0}, {"tip_mass": 3.0, "target_deg": 40.0},
    ]
    explicit = [{"a": 1}, {"a": 2, "b": 3}]
    assert grid_points(explicit) == explicit


@pytest.mark.parametrize(
    "grid, names",
    [({}, "`grid` is empty"), ({"a": []}, "grid['a']"), ({"a": 3}, "grid['a']"), ({"a b": [1]}, "not a keyword"),
     ([], "`grid`"), ([{"a": 1}, 7], "grid[1]"), ("ab", "`grid`")],
)
def test_bad_grids_are_refused_by_name(grid: object, names: str) -> None:
    with pytest.raises(pam.PamError, match=names.replace("[", r"\[").replace("]", r"\]")):
        sweep(step_point, grid)  # type: ignore[arg-type]


def test_serial_metrics_are_the_runs_step_metrics(serial: pam.SweepResult) -> None:
    assert len(serial) == 4
    for point, metrics, run in zip(serial.points, serial.metrics, serial.runs):
        assert run is not None and metrics["fault"] is None
        expected = run.step_metrics()
        assert metrics["rise_time"] == expected.rise_time
        assert metrics["overshoot"] == expected.overshoot
        assert run.setpoint_deg[-1] == pytest.approx(point["target_deg"])
    # The heavier arm rises more slowly to the same step.
    assert serial.metrics[2]["rise_time"] > serial.metrics[0]["rise_time"]


def same_results(a: pam.SweepResult, b: pam.SweepResult) -> None:
    assert a.points == b.points
    assert a.metrics == b.metrics
    for ra, rb in zip(a.runs, b.runs):
        assert ra is not None and rb is not None
        np.testing.assert_array_equal(ra["angle"], rb["angle"])


def test_threads_give_the_serial_results_in_grid_order(serial: pam.SweepResult) -> None:
    same_results(sweep(step_point, GRID, executor="threads", max_workers=2), serial)
    with ThreadPoolExecutor(max_workers=3) as pool:
        same_results(sweep(step_point, GRID, executor=pool), serial)


def test_a_spawned_process_pool_gives_the_serial_results(serial: pam.SweepResult) -> None:
    same_results(sweep(step_point, GRID, executor="processes", max_workers=2), serial)


def test_a_two_worker_dask_cluster_gives_the_serial_results(serial: pam.SweepResult) -> None:
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            same_results(sweep(step_point, GRID, executor=client), serial)
            lean = sweep(step_point, GRID, executor=client, keep_runs=False)
    assert lean.metrics == serial.metrics and lean.runs == [None] * 4


@pytest.mark.parametrize("executor", ["serial", "threads"])
def test_a_failing_point_is_named(executor: str) -> None:
    with pytest.raises(pam.PamError, match=r"at point \{'tip_mass': 3.0, 'target_deg': 35.0\}: no rig") as info:
        sweep(failing_point, GRID, executor=executor)
    assert isinstance(info.value.__cause__, RuntimeError)


def test_bad_arguments_are_refused_by_name() -> None:
    with pytest.raises(pam.PamError, match="`executor`"):
        sweep(step_point, GRID, executor="gpu")
    with pytest.raises(pam.PamError, match="`max_workers`"):
        sweep(step_point, GRID, max_workers=0)
    with pytest.raises(pam.PamError, match="must return"):
        sweep(lambda **_: 3.0, GRID, executor="serial")


def test_frame_and_lookup(serial: pam.SweepResult) -> None:
    pd = pytest.importorskip("pandas")
    frame = serial.frame()
    assert isinstance(frame, pd.DataFrame) and len(frame) == 4
    assert list(frame.columns[:2]) == ["tip_mass", "target_deg"]
    assert frame["rise_time"].tolist() == [m["rise_time"] for m in serial.metrics]
    run = serial.run(tip_mass=3.0, target_deg=40.0)
    assert run is serial.runs[3]
    with pytest.raises(pam.PamError, match="not a point"):
        serial.run(tip_mass=1.0, target_deg=40.0)


def test_progress_bar_goes_to_stderr(capfd: pytest.CaptureFixture[str]) -> None:
    sweep(failing_point, {"tip_mass": [0.0], "target_deg": [1.0, 2.0]}, executor="serial", progress=True)
    assert "sweep" in capfd.readouterr().err
    sweep(failing_point, {"tip_mass": [0.0], "target_deg": [1.0, 2.0]}, executor="serial", progress=False)
    assert capfd.readouterr().err == ""


def test_force_map_reaches_what_the_muscles_can_push() -> None:
    """Seed 000's rig can push at most about 34 N with no tip mass at the
    61.5 deg stop (docs/interaction.md): the map must show 40 N out of
    reach there and every force up to 30 N held at every mass, while the
    load cell reads below the set-point (the hysteresis the estimate
    ignores)."""
    fmap = seed000.fig11_map(masses=(0.0, 3.0, 6.0), forces=(10.0, 30.0, 40.0, 50.0))
    held = fmap.held()
    assert held[:, :2].all()
    assert not held[0, 2] and not held[0, 3]
    assert held[1:, 2:].all()
    assert fmap.grid("settled_force")[0, 3] == pytest.approx(34.0, abs=1.5)
    shortfall = fmap.grid("load_cell_force") - np.array(fmap.forces)
    assert np.all(shortfall[held] < -2.0) and np.all(shortfall[held] > -10.0)
    assert all(m["fault"] is None for m in fmap.result.metrics)
    assert "holds up to 30 N" in fmap.summary()
