"""Seed 000 Fig. 8 (free motion, 10 deg step at 20 deg/s, 3 kg tip, cascade
position control): the acceptance numbers of the foundation issue."""

from __future__ import annotations

import numpy as np
import pytest

import pam


@pytest.fixture(scope="module")
def run() -> pam.Run:
    return pam.scenarios.fig8_step()


def test_steady_state_error_below_0_1_deg(run: pam.Run) -> None:
    assert run.fault is None
    assert run.step_metrics().steady_state_error < 0.1


def test_overshoot_below_1_deg(run: pam.Run) -> None:
    assert run.step_metrics().overshoot < 1.0


def test_response_is_fast_and_settles(run: pam.Run) -> None:
    m = run.step_metrics()
    # the set-point itself needs 0.4 s from 10 % to 90 % of the step
    assert 0.35 < m.rise_time < 0.6
    assert m.settling_time < 1.0


def test_pressures_follow_their_references(run: pam.Run) -> None:
    late = run.time > 2.0
    for p, ref in [
        (run.pressure_up_bar, run.pressure_ref_up_bar),
        (run.pressure_down_bar, run.pressure_ref_down_bar),
    ]:
        assert np.max(np.abs(p[late] - ref[late])) < 0.02
        assert np.all((ref >= 0.0) & (ref <= 6.0))


def test_valves_stay_in_range_and_finite(run: pam.Run) -> None:
    for v in (run["valve_up"], run["valve_down"]):
        assert np.all(np.isfinite(v))
        assert np.all((v >= 0.0) & (v <= 10.0))


def test_run_is_deterministic(run: pam.Run) -> None:
    again = pam.scenarios.fig8_step()
    for key in run.keys():
        np.testing.assert_array_equal(run[key], again[key])


@pytest.mark.parametrize("tip_mass", [2.0, 4.0, 6.0])
def test_paper_gains_hold_from_2_to_6_kg(tip_mass: float) -> None:
    """The paper tuned the cascade for 3 kg; in simulation it stays stable
    and accurate from 2 to 6 kg (below about 1.5 kg it limit-cycles: see
    docs/model.md, "Known limitations")."""
    run = pam.scenarios.fig8_step(tip_mass=tip_mass, duration=4.0)
    m = run.step_metrics()
    assert m.steady_state_error < 0.1
    assert m.overshoot < 1.5
    late = run.time > 3.0
    assert np.std(run.pressure_ref_up_bar[late]) < 0.01, "sustained oscillation"


def test_plot_writes_a_png(run: pam.Run, tmp_path) -> None:
    out = tmp_path / "fig8.png"
    run.plot(out)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_cli_prints_the_summary(tmp_path, capsys) -> None:
    from pam.__main__ import main

    assert main(["fig8", "--out", str(tmp_path / "cli.png")]) == 0
    printed = capsys.readouterr().out
    assert "overshoot" in printed and "steady-state error" in printed
    assert (tmp_path / "cli.png").exists()
