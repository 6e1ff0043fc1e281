"""Seed 001/002 plants through the Python API, against numpy recursions
and the published static behaviour."""

from __future__ import annotations

import numpy as np
import pytest

import pam


def test_seed002_arx_plant_is_the_table_3_recursion() -> None:
    a = np.array([-2.4463, 2.0028, -0.5529])
    b = np.array([0.0078, 0.0529, -0.0212])
    d = -0.0237
    plant = pam.ArxPlant("seed002")
    u0 = plant.start_at_equilibrium(1.0)
    assert plant.ts == 0.025
    rng = np.random.default_rng(4)
    u = np.clip(u0 + 0.1 * rng.standard_normal(300), 0.0, 1.0)
    y_pam = np.array([plant.step(v) for v in u])
    # numpy, eq. (11): y(k) = -sum a_i y(k-i) + sum b_j u(k-3-j) + d with a
    # steady history; step(u(k)) returns y(k+1).
    def u_at(k: int) -> float:
        return float(u[k]) if k >= 0 else u0

    y_ref = {k: 1.0 for k in range(-3, 1)}
    for k in range(1, 301):
        y_ref[k] = -sum(a[i] * y_ref[k - 1 - i] for i in range(3)) + sum(
            b[j] * u_at(k - 3 - j) for j in range(3)
        ) + d
    y = np.array([y_ref[k] for k in range(-2, 301)])
    np.testing.assert_allclose(y_pam, y[3:], rtol=0, atol=1e-12)


def test_identification_recovers_seed001_eq_1() -> None:
    plant = pam.ArxPlant("seed001", equation_noise=0.0)
    rng = np.random.default_rng(1)
    u = np.sign(rng.standard_normal(2000)) * 0.2  # PRBS-like
    y = np.empty_like(u)
    y_prev = plant.output
    for k, v in enumerate(u):
        y[k] = y_prev
        y_prev = plant.step(v)
    fit = pam.identify_arx(u, y, na=2, nb=1, delay=2)
    np.testing.assert_allclose(fit["a"], [-1.76, 0.76], atol=1e-9)
    np.testing.assert_allclose(fit["b"], [0.0845], atol=1e-9)


@pytest.fixture(scope="module")
def static_map() -> dict[str, np.ndarray]:
    duties = np.linspace(0.0, 1.0, 6)

    def curve(**kw: float) -> np.ndarray:
        out = []
        for d in duties:
            elbow = pam.PwmElbow(**kw)
            out.append(elbow.settle(d, 240, 20))
        return np.array(out)

    return {"200": curve(supply_kpa=200.0), "300": curve(supply_kpa=300.0), "load": curve(supply_kpa=200.0, load=0.325)}


def test_elbow_static_map_is_monotone_in_the_fig_4_range(static_map: dict[str, np.ndarray]) -> None:
    v = static_map["200"]
    assert np.all(np.diff(v) > 0)
    assert 0.3 < v[0] < 0.8 and 2.0 < v[-1] < 3.0


def test_more_supply_lifts_more_and_a_load_lifts_less(static_map: dict[str, np.ndarray]) -> None:
    assert np.all(static_map["300"][1:] > static_map["200"][1:])
    assert np.all(static_map["load"][1:] < static_map["200"][1:])


def test_linearising_compensation_evens_out_the_joint_gain() -> None:
    def velocity_gain(linearising: bool, angle: float) -> float:
        j = pam.Joint001(linearising=linearising)
        j.rest_at(angle)
        hold = j.holding_input(angle)
        start = j.angle
        for _ in range(3):
            j.step(hold + 0.01)
        return (j.angle - start) / (3 * j.ts * 0.01)

    plain = [velocity_gain(False, a) for a in (-0.3, 0.3)]
    lin = [velocity_gain(True, a) for a in (-0.3, 0.3)]
    assert plain[0] / plain[1] > 1.3  # more gain at negative angles (seed 001 section 3)
    assert abs(lin[0] / lin[1] - 1.0) < abs(plain[0] / plain[1] - 1.0) / 3
