"""Seed 002 Fig. 3 (python/pam/seed002_muscle.py): Caldwell's braided muscle
in the binding against the paper's equations written in numpy, and the
study's numbers against the paper's."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pam
from pam import seed002_muscle

# Caldwell, Medrano-Cerda & Goodwin 1995, Table 2 and eq. (4)-(5): h, f
H, F = 0.152, 0.0145
L0 = 0.079
EA = np.pi * 0.0127**2 / 4.0  # end plates at the natural 12.7 mm diameter
EF = 0.45


def area(a):  # eq. (6)
    return np.pi * F * H * np.sin(a) * np.cos(a)


def volume(a):  # eq. (7)
    return np.pi / 4.0 * F**2 * H * np.sin(a) ** 2 * np.cos(a)


A0 = np.arctan(np.sqrt(2.0))  # tan^2 a0 = 2, the volume's maximum


def normalised_force(a):  # eq. (9) over eq. (8), the same charge pressure
    return volume(A0) / volume(a) * (area(a) + 2 * EA) / (area(A0) + 2 * EA)


def signed_force(p_pa, a):  # eq. (10) in the current pressure p = P V0 / V
    return EF * p_pa * (area(a) + 2 * EA - volume(a) / volume(A0) * (area(A0) + 2 * EA))


MUSCLE = pam.CaldwellMuscle()


@settings(max_examples=60)
@given(st.floats(20.0, 70.0))
def test_the_geometry_and_force_are_the_papers_equations(deg):
    a = np.radians(deg)
    at = MUSCLE.at_angle(deg)
    np.testing.assert_allclose(at["length"], H * np.cos(a), rtol=1e-13)
    np.testing.assert_allclose(at["diameter"], F * np.sin(a), rtol=1e-13)
    np.testing.assert_allclose(at["surface_area"], area(a), rtol=1e-13)
    np.testing.assert_allclose(at["volume"], volume(a), rtol=1e-13)
    np.testing.assert_allclose(at["normalised_force"], normalised_force(a), rtol=1e-12)
    q = at["contraction"]
    np.testing.assert_allclose(q, 1.0 - H * np.cos(a) / L0, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(MUSCLE.interweave_angle_deg(q), deg, atol=1e-9)
    np.testing.assert_allclose(MUSCLE.signed_force(2.0, q), signed_force(2e5, a), rtol=1e-10, atol=1e-9)
    np.testing.assert_allclose(MUSCLE.force(2.0, q), max(signed_force(2e5, a), 0.0), rtol=1e-10, atol=1e-9)


def test_arrays_keep_their_shape_and_bad_input_is_named():
    x = np.full((2, 3), 45.0)
    assert all(v.shape == (2, 3) for v in MUSCLE.at_angle(x).values())
    with pytest.raises(pam.PamError, match="`angle_deg`"):
        MUSCLE.at_angle([np.nan])
    with pytest.raises(pam.PamError, match="`pressure_bar`"):
        MUSCLE.force(np.inf, [0.0])
    assert MUSCLE.neutral_angle_deg == pytest.approx(np.degrees(A0), rel=1e-14)
    assert MUSCLE.max_volume == pytest.approx(volume(A0), rel=1e-13)


@pytest.fixture(scope="module")
def study() -> seed002_muscle.MuscleStudy:
    return seed002_muscle.seed002_fig3()


def test_fig3_peaks_and_table_2(study):
    """Fig. 3: the surface area peaks at 45 deg and the volume at
    atan(sqrt 2) (the paper prints 54.5); Table 2's lengths within 2 mm and
    diameters within 0.6 mm (h and f are the paper's averages)."""
    area_peak, volume_peak = study.peaks()
    assert area_peak == pytest.approx(45.0, abs=0.01)
    assert volume_peak == pytest.approx(np.degrees(A0), abs=0.01)
    assert abs(volume_peak - seed002_muscle.PAPER_VOLUME_PEAK_DEG) < 0.3
    for _, length, model_length, dia, model_dia, _ in study.table:
        assert abs(model_length - length) < 2.0 and abs(model_dia - dia) < 0.6
    # normalised: the maxima are 1, the force is 1 at the neutral angle
    assert study.surface_area.max() == pytest.approx(1.0) and study.volume.max() == pytest.approx(1.0)
    assert float(MUSCLE.at_angle(MUSCLE.neutral_angle_deg)["normalised_force"]) == pytest.approx(1.0, rel=1e-12)


def test_the_papers_force_range_at_200_kpa(study):
    """'output force ranges from 50N-75N at 200kPa': the angles where eq.
    (10) gives 75 and 50 N lie inside the stretched range and give those
    forces back."""
    hi_force, lo_force = study.force_angles
    assert 38.0 < hi_force < lo_force < 45.0
    for deg, force in zip(study.force_angles, (75.0, 50.0)):
        q = MUSCLE.at_angle(deg)["contraction"]
        assert float(MUSCLE.signed_force(2.0, q)) == pytest.approx(force, rel=1e-3)


def test_fig3_prints_and_plots(study, tmp_path):
    assert "departures" in study.summary()
    fig = study.plot(tmp_path / "fig3.png")
    assert (tmp_path / "fig3.png").stat().st_size > 20_000
    assert fig.axes[0].get_xlabel() == "interweave angle (deg)"
    assert "seed002-fig3" in pam.scenarios.SCENARIOS
