"""Independent numpy references for the seed 003 blocks (Kastner,
Gattringer, Bremer & Naderer, *Modeling and control of a seven axes hybrid
electric/pneumatic robot arm*, PAMM 2011), written from the equations in
the doc comments of ``crates/pam-core`` (``plant/pneumatics.rs``,
``control/pressure.rs``, ``plant/actuator.rs``, ``estimate/torque_model.rs``,
``estimate/observer.rs``) and ``docs/arm.md``, not from the Rust code's
structure. Where the kernel has a closed form, the reference takes another
route when one is natural: the valve inverse by bisection on the forward
law, the calibration by ``numpy.linalg.lstsq`` on weighted rows, the
observer's filter written as the exact solution of ``x' = K (r - x)`` over
one sample. This module does not import ``pam``.

Units: SI inside (absolute Pa for chamber pressures, gauge Pa where a name
says so, rad, m, N m, kg/s).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

import reference as ref

# ---------------------------------------------------------------------------
# Valve: the static flow law and its inverse (plant/pneumatics.rs)


@dataclass(frozen=True)
class Valve:
    """A proportional 5/3 valve on one chamber: fill from ``supply``
    through the spool opening ``max(s, 0)`` plus the leak, exhaust to
    ``atmosphere`` through ``max(-s, 0)`` plus the leak, each an ISO 6358
    orifice of the full conductance times its opening."""

    conductance: float = 2.7e-8
    critical_ratio: float = 0.3
    leak_fraction: float = 0.005
    null_voltage: float = 5.0
    span: float = 5.0
    dead_band: float = 0.05
    supply: float = 7.0e5
    atmosphere: float = 1.013e5
    temperature: float = 293.15

    def _orifice(self, p_from, p_to, opening):
        return ref.mass_flow(p_from, p_to, opening, self.conductance, self.critical_ratio, self.temperature)

    def flow(self, p, spool):
        """Net mass flow (kg/s) into a chamber at absolute ``p``."""
        spool = np.asarray(spool, dtype=float)
        fill = np.maximum(spool, 0.0) + self.leak_fraction
        exhaust = np.maximum(-spool, 0.0) + self.leak_fraction
        return self._orifice(self.supply, p, fill) - self._orifice(p, self.atmosphere, exhaust)

    def spool_command(self, volts):
        """The spool position a voltage asks for: zero inside the dead band
        around null, then linear to +-1 at null +- span, clamped."""
        u = float(volts) - self.null_voltage
        magnitude = min(max(abs(u) - self.dead_band, 0.0) / (self.span - self.dead_band), 1.0)
        return magnitude if u >= 0.0 else -magnitude

    def volts_for_spool(self, spool):
        """The voltage whose spool command is ``spool`` and that leaves the
        dead band for any non-zero spool (dead-band compensation)."""
        if spool == 0.0:
            return self.null_voltage
        return self.null_voltage + math.copysign(self.dead_band + abs(spool) * (self.span - self.dead_band), spool)

    def command_for_flow(self, mdot, p, iterations=64):
        """``(spool, saturated)`` for net flow ``mdot`` at absolute ``p``
        between atmosphere and supply: there the forward law is
        non-decreasing in the spool (above supply the fill orifice flows
        back, below atmosphere the exhaust one draws in), so bisection on
        ``[-1, 1]`` finds where it meets ``mdot``; a flow outside
        ``[flow(-1), flow(1)]`` is beyond the valve's authority and gets the
        stop toward it. A flow met only on a flat stretch (the chamber at
        supply or atmosphere) is reported from the end the bisection
        reaches; callers test those cases on their own."""
        lo_flow, hi_flow = float(self.flow(p, -1.0)), float(self.flow(p, 1.0))
        if mdot > hi_flow:
            return 1.0, True
        if mdot < lo_flow:
            return -1.0, True
        lo, hi = -1.0, 1.0
        for _ in range(iterations):
            mid = 0.5 * (lo + hi)
            if float(self.flow(p, mid)) < mdot:
                lo = mid
            else:
                hi = mid
        return 0.5 * (lo + hi), False

    def authority(self, p):
        """``(least, most)`` net flow the valve can give at absolute ``p``."""
        return float(self.flow(p, -1.0)), float(self.flow(p, 1.0))


# ---------------------------------------------------------------------------
# Muscle pair on a pulley (docs/arm.md §1, seed 003 section 1)


@dataclass
class MusclePair:
    """Two DMSP-20 muscles on a pulley: ``h_down/up = h0 +/- (r/L0)(q -
    q0)``, ``Q = r (F_down - F_up)``, each chamber ``V = V_braid(h) +
    V_dead`` and ``p' = k (R T m' - p V') / V``. ``params`` as
    ``pam.FlatnessPressure.parameters()`` reports them (SI)."""

    params: dict

    def __post_init__(self):
        p = self.params
        self.braid = ref.Braid(p["rest_length"], p["rest_diameter"], math.degrees(p["braid_angle"]))
        self.valve = Valve(
            conductance=p["valve_conductance"],
            critical_ratio=p["valve_critical_ratio"],
            leak_fraction=p["valve_leak_fraction"],
            null_voltage=p["null_voltage"],
            span=p["valve_span"],
            dead_band=p["valve_dead_band"],
            supply=p["supply"],
            atmosphere=p["atmosphere"],
            temperature=p["temperature"],
        )

    def contractions(self, angle):
        """``(h_up, h_down)``."""
        p = self.params
        dh = p["lever_radius"] / p["rest_length"] * (angle - p["neutral_angle"])
        return p["neutral_contraction"] - dh, p["neutral_contraction"] + dh

    def contraction_rates(self, velocity):
        rate = self.params["lever_radius"] / self.params["rest_length"] * velocity
        return -rate, rate

    def volumes(self, angle, velocity):
        """``((V_up, V_up'), (V_down, V_down'))`` (m^3, m^3/s)."""
        dead = self.params["dead_volume"]
        out = []
        for h, hr in zip(self.contractions(angle), self.contraction_rates(velocity)):
            out.append((float(self.braid.volume(h)) + dead, float(self.braid.volume_slope(h)) * hr))
        return tuple(out)

    def torque_coefficients(self, angle, force_d, force_phi):
        """``(A, B, C)`` (N m/Pa, N m/Pa, N m) of ``Q = A p_down - B p_up +
        C`` from seed 000 eq. (2)-(3) read as ``F = a(h) p + b(h)``: ``a =
        (D1 + D2 h + D3 h^2)`` per bar, ``b = phi(h)``, ``h`` clamped to the
        fit's ``[0, 0.25]``; ``A = r a(h_down)``, ``B = r a(h_up)``, ``C = r
        (b(h_down) - b(h_up))`` on the pulley."""
        r = self.params["lever_radius"]

        def gain_offset(h):
            h = min(max(h, 0.0), ref.Q_MAX)
            gain = np.polyval(list(force_d)[::-1], h) / ref.PA_PER_BAR
            return gain, np.polyval(list(force_phi)[::-1], h)

        (a_up, b_up), (a_down, b_down) = (gain_offset(h) for h in self.contractions(angle))
        return r * a_down, r * a_up, r * (b_down - b_up)

    def pressure_rate(self, p_abs, volume, volume_rate, mdot):
        p = self.params
        return p["polytropic"] * (p["gas_constant"] * p["temperature"] * mdot - p_abs * volume_rate) / volume

    def chamber_rates(self, angle, velocity, state, volts):
        """``[p_up', p_down', s_up', s_down']`` for ``state = [p_up, p_down
        (absolute), s_up, s_down]`` with the valves at ``volts = (up, down)``
        and the spools lagging their commands by ``spool_time_constant``."""
        (v_up, vr_up), (v_down, vr_down) = self.volumes(angle, velocity)
        p_up, p_down, s_up, s_down = state
        tau = self.params["spool_time_constant"]
        return np.array(
            [
                self.pressure_rate(p_up, v_up, vr_up, float(self.valve.flow(p_up, s_up))),
                self.pressure_rate(p_down, v_down, vr_down, float(self.valve.flow(p_down, s_down))),
                (self.valve.spool_command(volts[0]) - s_up) / tau,
                (self.valve.spool_command(volts[1]) - s_down) / tau,
            ]
        )


# ---------------------------------------------------------------------------
# Flatness-based pressure control (control/pressure.rs)


class FlatnessRef:
    """Seed 003's flat chamber model inverted on the reference: from
    ``p' V + p V' = m' R T`` (polytropic ``p' = k (R T m' - p V')/V``) the
    flow that makes ``p' = v`` is ``m' = (V v + k p V') / (k R T)``, with
    ``v = p_ref' + K_p (p_ref - p)``; then the valve law inverted at the
    measured pressure. ``p_ref'`` is the backward difference of the
    reference through the first-order low-pass of time constant
    ``reference_filter``, discretised as ``y += ts/(T_f + ts) (x - y)``,
    zero at the first sample."""

    def __init__(self, params: dict):
        self.p = params
        self.pair = MusclePair(params)
        self.reset()

    def reset(self):
        self.last = None
        self.rate = np.zeros(2)

    def desired_flow(self, reference, rate, angle, gauge, velocity):
        """Flows ``(up, down)`` (kg/s) for gauge references ``reference``
        (Pa), their derivatives ``rate`` (Pa/s), the angle (rad), gauge
        pressures ``gauge`` (Pa) and the joint velocity (rad/s)."""
        p = self.p
        k, rt = p["polytropic"], p["gas_constant"] * p["temperature"]
        out = []
        for r, rr, g, (v, vr) in zip(reference, rate, gauge, self.pair.volumes(angle, velocity)):
            wanted = rr + p["gain"] * (r - g)
            out.append((v * wanted + k * (g + p["atmosphere"]) * vr) / (k * rt))
        return tuple(out)

    def step(self, reference, angle, gauge, velocity):
        """Valve volts ``(up, down)`` for one sample; advances the filter."""
        reference = np.asarray(reference, dtype=float)
        ts, tf = self.p["ts"], self.p["reference_filter"]
        if self.last is not None:
            raw = (reference - self.last) / ts
            self.rate = self.rate + ts / (tf + ts) * (raw - self.rate)
        self.last = reference
        flows = self.desired_flow(reference, self.rate, angle, gauge, velocity)
        volts = []
        for mdot, g in zip(flows, gauge):
            spool, _ = self.pair.valve.command_for_flow(mdot, g + self.p["atmosphere"])
            volts.append(self.pair.valve.volts_for_spool(spool))
        return tuple(volts)


# ---------------------------------------------------------------------------
# Torque-to-pressure allocation (plant/actuator.rs, docs/arm.md §1)


def allocation_torque(coefficients, p_up, p_down):
    a, b, c = coefficients
    return a * p_down - b * p_up + c


def feasible_means(coefficients, torque, max_pressure):
    """The interval ``(lo, hi)`` of mean pressures ``m`` for which the
    co-contraction ``p_up = m - d``, ``p_down = m + d`` with
    ``(A - B) m + (A + B) d + C = Q`` keeps both pressures in
    ``[0, max]``, or None. Found on the segment of the line of constant
    torque in the ``(p_up, p_down)`` plane that the box cuts out: along
    the line ``A p_down - B p_up = Q - C``, parametrised by ``p_up``, and
    ``m = (p_up + p_down)/2`` is affine along it."""
    a, b, c = coefficients
    rhs = torque - c
    # p_down(p_up) = (rhs + B p_up) / A; p_down in [0, max] bounds p_up
    lo_up, hi_up = -rhs / b, (a * max_pressure - rhs) / b
    lo_up, hi_up = max(lo_up, 0.0), min(hi_up, max_pressure)
    if lo_up > hi_up:
        return None
    means = [0.5 * (u + (rhs + b * u) / a) for u in (lo_up, hi_up)]
    return min(means), max(means)


# ---------------------------------------------------------------------------
# Locally calibrated torque model (estimate/torque_model.rs)


def calibrate(min_angle, max_angle, points, angle, p_up, p_down, torque):
    """``(grid, coefficients (points, 3))``: at each of ``points`` grid
    angles spread evenly over ``[min, max]`` (spacing ``h``), a weighted
    least-squares fit of ``Q = (A + A' d) p_down - (B + B' d) p_up + (C +
    C' d)`` with ``d = q - q_k`` over the samples with ``|d| < h``, weights
    ``1 - |d|/h``; ``(A, B, C)`` are the fit at ``d = 0``. Solved by
    ``lstsq`` on rows scaled by ``sqrt(w)``, pressures in bar and ``d`` in
    grid spacings for conditioning (the answer does not depend on them)."""
    grid = np.linspace(min_angle, max_angle, points)
    h = grid[1] - grid[0]
    angle, p_up, p_down, torque = (np.asarray(x, dtype=float) for x in (angle, p_up, p_down, torque))
    out = np.empty((points, 3))
    for k, qk in enumerate(grid):
        d = (angle - qk) / h
        w = 1.0 - np.abs(d)
        use = w > 0.0
        pd, pu = p_down[use] / 1e5, p_up[use] / 1e5
        rows = np.column_stack([pd, -pu, np.ones_like(pd), pd * d[use], -pu * d[use], d[use]])
        sw = np.sqrt(w[use])
        theta, *_ = np.linalg.lstsq(rows * sw[:, None], torque[use] * sw, rcond=None)
        out[k] = theta[0] / 1e5, theta[1] / 1e5, theta[2]
    return grid, out


def calibrated_coefficients(grid, coefficients, angle):
    """Linear between the grid angles, held outside."""
    return tuple(float(np.interp(angle, grid, coefficients[:, i])) for i in range(3))


# ---------------------------------------------------------------------------
# Disturbance observer (estimate/observer.rs)


def observe(q, nominal, inverse_dynamics, gains, ts, cutoff_hz=30.0, damping=1.0, friction=None):
    """Seed 003's ``Q_dis = K_O integral(r - Q_dis) dt`` with the residual
    ``r = M(q) q''^ + h(q, q'^) + d q'^ - Q`` held over each sample: the
    exact solution of ``x' = K (r - x)`` over ``ts`` is ``x(t + ts) = r +
    (x(t) - r) e^(-K ts)``. The velocity and acceleration estimates come
    from each joint's state-variable filter
    (:func:`reference_interaction.differentiate`); the nominal torques go
    through the same filter, read as its value extrapolated over the sample
    (``x + ts (x' + ts x'')``) so that both sides of the residual carry the
    same lag. ``q`` and ``nominal`` are ``(n, N)`` sample arrays; returns
    the estimates ``(n, N)`` and the velocities ``(n, N)``."""
    from reference_interaction import differentiate

    q = np.asarray(q, dtype=float)
    nominal = np.array(nominal, dtype=float)
    n, dof = q.shape
    gains = np.broadcast_to(np.asarray(gains, dtype=float), (dof,))
    friction = np.zeros(dof) if friction is None else np.broadcast_to(np.asarray(friction, float), (dof,))
    qd, qdd = np.empty_like(q), np.empty_like(q)
    for j in range(dof):
        _, qd[:, j], qdd[:, j] = differentiate(q[:, j], ts, cutoff_hz, damping)
        value, rate, second = differentiate(nominal[:, j], ts, cutoff_hz, damping)
        nominal[:, j] = value + ts * (rate + ts * second)
    x = np.zeros(dof)
    out = np.empty_like(q)
    decay = np.exp(-gains * ts)
    for k in range(n):
        r = inverse_dynamics(q[k], qd[k], qdd[k]) + friction * qd[k] - nominal[k]
        x = r + (x - r) * decay
        out[k] = x
    return out, qd


def tool_force(jacobian, disturbance, damping=0.0):
    """The force ``f`` at a point whose joint torques ``J_v^T f`` best
    explain ``disturbance``: the damped least-squares ``argmin |J_v^T f -
    Q_dis|^2 + damping |f|^2`` by ``lstsq`` on the stacked system."""
    jv = np.asarray(jacobian, dtype=float)[:3]
    stacked = np.vstack([jv.T, math.sqrt(damping) * np.eye(3)])
    rhs = np.concatenate([np.asarray(disturbance, dtype=float), np.zeros(3)])
    f, *_ = np.linalg.lstsq(stacked, rhs, rcond=None)
    return f
