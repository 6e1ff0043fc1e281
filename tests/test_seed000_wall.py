"""seed000-wall (seed 000 eq. (1) with Raibert-Craig selection on seed
001's two-link chain with motors): the force the arm pushes the wall with
is the plant's own contact force (the wall's spring-damper law in the
simulator, not the loop's reading), and the slide is the hand's true
position from the chain's forward kinematics."""

from __future__ import annotations

import numpy as np
import pytest

from pam import seed000_wall as wall
from pam.scenarios import SCENARIOS


@pytest.fixture(scope="module")
def push() -> wall.WallPush:
    return wall.wall_push()


def test_the_arm_holds_each_set_force_on_the_wall(push):
    errors = push.force_errors()
    assert [f for f, _, _ in errors] == list(wall.FORCES)
    for _, mean, rms in errors:
        # the force PI removes the mean error; the slide's accelerations
        # and the motors' friction leave under a newton
        assert abs(mean) < 0.2
        assert rms < 1.0
    # the hand rests on the wall, pressed in by f / k_wall (sub-millimetre)
    settled = push.run.time > push.contact_time + wall.SETTLE
    depth = push.hand[settled, 0] - wall.WALL_X
    assert np.all(depth > 0.0) and np.max(depth) < 2.0 * wall.FORCES[1] / wall.WALL_STIFFNESS


def test_the_tangent_follows_eq1_while_pushing(push):
    assert push.slide_error() < 1e-3
    assert 0.05 < push.contact_time < wall.SLIDE_START
    assert push.impact_peak > wall.FORCES[0]  # the wound-up PI's impact the summary names
    assert "guarded approach" in push.summary()


def test_the_scenario_is_listed_and_plots(push, tmp_path):
    assert SCENARIOS["seed000-wall"] is wall.wall_push
    push.plot(tmp_path / "wall.png")
    assert (tmp_path / "wall.png").stat().st_size > 10_000
