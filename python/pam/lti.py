"""pam's linear models as python-control systems (docs/identification-and-design.md,
"python-control and scipy").

Polynomials in pam are in the delay operator, ``P(z^-1) = c0 + c1 z^-1 +
... + cn z^-n`` stored ``[c0, c1, ...]`` (the order scipy.signal's ``lfilter``
and ``freqz`` use); python-control's ``TransferFunction`` holds descending
powers of ``z``. A ratio ``N(z^-1) / D(z^-1)`` becomes a transfer function
in ``z`` by multiplying both by ``z^n``, ``n = max(deg N, deg D)``: both
coefficient lists are padded with zeros on the right to ``n + 1``
entries. A delay ``z^-d`` is ``d`` leading zeros of ``N``.

``linearize`` gives the seed 000 rig (and its closed loop) as a
``control.StateSpace`` around a rest state. python-control is an optional
extra (``pip install 'pam[control]'``); the functions that build or read its
systems import it when called.
"""

from __future__ import annotations

import copy
import sys
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pam import _pam
from pam.urdf import _error

if TYPE_CHECKING:
    import control  # type: ignore[import-untyped]

FloatArray = NDArray[np.float64]

#: The rig's state, in the kernel's order, with its units.
STATE_NAMES = ("angle", "velocity", "pressure_up", "pressure_down", "spool_up", "spool_down")
STATE_UNITS = ("rad", "rad/s", "Pa (absolute)", "Pa (absolute)", "1 (-1 exhaust .. 1 fill)", "1")
#: The scale of each state (and of the valve voltages, 1 V) that sets its
#: finite-difference step: a radian, a radian per second, a bar, full opening.
STATE_SCALES = np.array([1.0, 1.0, 1e5, 1e5, 1.0, 1.0])
VOLT_SCALE = 1.0
#: Central-difference step relative to the scale: eps^(1/3) balances the
#: truncation error (h^2) against rounding (eps / h).
RELATIVE_STEP = float(np.finfo(float).eps ** (1.0 / 3.0))
#: Markov parameters taken from a loop to realise it (ticks).
LOOP_MARKOV = 64


def _control() -> Any:
    try:
        import control
    except ImportError as e:  # pragma: no cover - exercised without the extra
        raise ImportError(
            "pam.lti and pam.linearize need python-control: pip install 'pam[control]' (or control)"
        ) from e
    return control


def _is_tf(x: object) -> bool:
    """A python-control TransferFunction (python-control imported already,
    as it must be for the caller to hold one)."""
    control = sys.modules.get("control")
    return control is not None and isinstance(x, control.TransferFunction)


def _trim(c: FloatArray) -> FloatArray:
    """Drops exactly-zero trailing coefficients (zero terms), keeping one."""
    nz = np.flatnonzero(c)
    return c[: nz[-1] + 1] if nz.size else c[:1]


def to_transfer_function(
    num: ArrayLike, den: ArrayLike = (1.0,), *, ts: float, delay: int = 0
) -> control.TransferFunction:
    """``z^-delay num(z^-1) / den(z^-1)`` (pam's coefficients, powers of
    ``z^-1``) as a discrete ``control.TransferFunction`` with ``dt = ts`` (s)."""
    control = _control()
    n_ = _trim(np.atleast_1d(np.asarray(num, dtype=float)))
    d_ = _trim(np.atleast_1d(np.asarray(den, dtype=float)))
    for name, c in (("num", n_), ("den", d_)):
        if c.ndim != 1 or not np.all(np.isfinite(c)):
            raise _error(name, f"must be a 1-D array of finite coefficients (got {c!r})")
    if d_[0] == 0.0:
        raise _error("den", f"must have a non-zero leading coefficient c0 (got {d_!r}): it would not be causal")
    if not (isinstance(delay, int) and delay >= 0):
        raise _error("delay", f"must be a whole number of samples >= 0 (got {delay!r})")
    if not (np.isfinite(ts) and ts > 0):
        raise _error("ts", f"must be a positive sample time in s (got {ts!r})")
    n_ = np.concatenate([np.zeros(delay), n_])
    n = max(len(n_), len(d_))
    return control.tf(np.pad(n_, (0, n - len(n_))), np.pad(d_, (0, n - len(d_))), ts)


def from_transfer_function(
    sys_: control.TransferFunction, *, ts: float | None = None, name: str = "sys"
) -> tuple[FloatArray, FloatArray]:
    """``(num, den)`` in powers of ``z^-1`` (``den[0] = 1``, any delay as
    leading zeros of ``num``) of a discrete SISO transfer function; ``ts``
    (s), when given, must be its ``dt``. A continuous-time, MIMO or improper
    system is a ``PamError`` naming ``name``."""
    control = _control()
    if not isinstance(sys_, control.TransferFunction):
        raise _error(name, f"must be a control.TransferFunction (got {type(sys_).__name__})")
    if sys_.ninputs != 1 or sys_.noutputs != 1:
        raise _error(name, f"must be SISO (got {sys_.noutputs} outputs x {sys_.ninputs} inputs)")
    if not control.isdtime(sys_, strict=True):
        raise _error(
            name, f"is continuous-time (dt = {sys_.dt}): discretise it first, e.g. control.sample_system(sys, ts)"
        )
    if ts is not None:
        if sys_.dt is True:
            raise _error(name, f"has no sample time (dt = True) to check against ts = {ts} s")
        if not np.isclose(float(sys_.dt), ts, rtol=1e-9, atol=0.0):
            raise _error(name, f"has dt = {sys_.dt} s, but the sample time here is ts = {ts} s")
    num = np.trim_zeros(np.atleast_1d(np.asarray(sys_.num[0][0], dtype=float)), "f")
    den = np.trim_zeros(np.atleast_1d(np.asarray(sys_.den[0][0], dtype=float)), "f")
    if num.size == 0:
        num = np.zeros(1)
    if len(num) > len(den):
        raise _error(name, f"is improper (numerator degree {len(num) - 1} > denominator {len(den) - 1}): not causal")
    lead = den[0]
    num = np.concatenate([np.zeros(len(den) - len(num)), num]) / lead
    return _trim(num), _trim(den / lead)


def polynomial(p: ArrayLike | control.TransferFunction, *, name: str = "p") -> FloatArray:
    """pam's coefficients of a polynomial in ``z^-1`` given as an array or
    as a transfer function whose denominator is a power of ``z`` (a FIR);
    other transfer functions are a ``PamError`` naming ``name``."""
    if not _is_tf(p):
        return np.atleast_1d(np.asarray(p, dtype=float))
    num, den = from_transfer_function(p, name=name)  # type: ignore[arg-type]
    if len(den) != 1:
        raise _error(name, f"has poles away from z = 0 (denominator {den!r} in z^-1): a polynomial must be a FIR")
    return num


def _sample_time(ts: float | None, args: Sequence[tuple[str, object]]) -> float:
    """``ts``, or the ``dt`` of the transfer functions among ``args``, all equal."""
    dts = [(n, float(a.dt)) for n, a in args if _is_tf(a) and a.dt is not True]  # type: ignore[attr-defined]
    if ts is None and not dts:
        raise _error("ts", "is required: no argument is a TransferFunction with a sample time")
    ref_name, ref = ("ts", float(ts)) if ts is not None else dts[0]
    for n, dt in dts:
        if not np.isclose(dt, ref, rtol=1e-9, atol=0.0):
            raise _error(n, f"has dt = {dt} s, but {ref_name} is {ref} s")
    return ref


def solve_diophantine(
    a: ArrayLike | control.TransferFunction,
    b: ArrayLike | control.TransferFunction,
    t: ArrayLike | control.TransferFunction,
    *,
    integrator: bool = True,
    order: str = "minimum",
    np: int = 2,
) -> tuple[FloatArray, FloatArray, float, float]:
    """The kernel's ``solve_diophantine`` (``(F, G, H = G(1), residual)``
    solving ``(1 - z^-1)^i A F + B G = T``); ``a``, ``b``, ``t`` are arrays in
    ``z^-1`` or FIR transfer functions (:func:`polynomial`) of one ``dt``."""
    polys = {"a": a, "b": b, "t": t}
    if any(_is_tf(p) for p in polys.values()):
        _sample_time(None, list(polys.items()))
    a_, b_, t_ = (polynomial(p, name=n) for n, p in polys.items())
    return _pam.solve_diophantine(a_, b_, t_, integrator=integrator, order=order, np=np)  # type: ignore[arg-type]


def loop_gain(
    b: ArrayLike | control.TransferFunction,
    g: ArrayLike | control.TransferFunction,
    a: ArrayLike | control.TransferFunction,
    f: ArrayLike | control.TransferFunction,
    hz: ArrayLike,
    *,
    ts: float | None = None,
    integrator: bool = True,
) -> NDArray[np.complex128]:
    """The kernel's ``loop_gain``, ``B G / ((1 - z^-1)^i A F)`` at ``hz``;
    the polynomials are arrays in ``z^-1`` or FIR transfer functions, and
    ``ts`` may be left to their ``dt``."""
    polys = {"b": b, "g": g, "a": a, "f": f}
    ts_ = _sample_time(ts, list(polys.items()))
    b_, g_, a_, f_ = (polynomial(p, name=n) for n, p in polys.items())
    return _pam.loop_gain(b_, g_, a_, f_, hz, ts=ts_, integrator=integrator)


def loop_transfer_function(
    b: ArrayLike, g: ArrayLike, a: ArrayLike, f: ArrayLike, *, ts: float, integrator: bool = True
) -> control.TransferFunction:
    """The loop gain :func:`loop_gain` evaluates, ``B G / ((1 - z^-1)^i A
    F)``, as a transfer function (seed 002 Fig. 6)."""
    a_ = _pam.poly_mul(a, [1.0, -1.0]) if integrator else np.asarray(a, dtype=float)
    return to_transfer_function(_pam.poly_mul(b, g), _pam.poly_mul(a_, f), ts=ts)


def rst_transfer_functions(controller: _pam.RstController, *, ts: float) -> dict[str, control.TransferFunction]:
    """An RST law ``R u = T r - S y`` as ``{"R", "S", "T"}`` polynomial
    (FIR) transfer functions; in pam's names ``R = r``, ``S = g``, ``T = h``."""
    return {k: to_transfer_function(p, ts=ts) for k, p in (("R", controller.r), ("S", controller.g), ("T", controller.h))}


def arx_transfer_function(model: Mapping[str, Any], *, delay: int, ts: float) -> control.TransferFunction:
    """An ARX model (``identify_arx``'s or ``Rls.model()``'s dict: ``a`` =
    ``[a1 ..]``, ``b`` = ``[b0 ..]``) as ``z^-delay B(z^-1) / A(z^-1)``; the
    offset ``d`` is not part of the transfer function."""
    return to_transfer_function(model["b"], np.concatenate([[1.0], model["a"]]), ts=ts, delay=delay)


def operating_point(rig: _pam.Rig, angle_deg: float, *, mean_pressure_bar: float = 3.0) -> dict[str, Any]:
    """The rig at rest at ``angle_deg``: eq. (7) pressures ``P0 -/+ dP``
    balancing gravity (``Rig.equilibrium``) and each spool where the valve's
    flow, leak included, is zero (``valve_command_for_flow`` of no flow).
    Keys ``state`` (SI, ``STATE_NAMES``), ``valve`` (V, up and down),
    ``dp_bar`` and ``dead_band_margin`` (V, per valve: how far the command
    may move toward the null before it enters the dead band, the end of the
    linear model's validity). Relaxes the rig's hysteresis elements there (as
    ``simulate`` does on its copy)."""
    x, dp_bar = rig.equilibrium(angle_deg, mean_pressure_bar)
    p = rig.parameters()
    cmd = _pam.valve_command_for_flow(
        [0.0, 0.0],
        x[2:4],
        supply_pa=p["supply"],
        atmosphere_pa=p["atmosphere"],
        temperature=p["temperature"],
        conductance=p["valve_conductance"],
        critical_ratio=p["valve_critical_ratio"],
        dead_band=p["valve_dead_band"],
        leak_fraction=p["valve_leak_fraction"],
    )
    if np.any(cmd["saturated"]):
        raise _error("angle_deg", f"has no rest state the valves can hold at {angle_deg} deg")
    x = x.copy()
    x[4:6] = cmd["spool"]
    rig.relax_hysteresis(x)
    volts = np.asarray(cmd["volts"], dtype=float)
    margin = np.abs(volts - p["null_voltage"]) - p["valve_dead_band"]
    return {"state": x, "valve": volts, "dp_bar": dp_bar, "dead_band_margin": margin}


def _plant_jacobians(rig: _pam.Rig, x: FloatArray, u: FloatArray) -> tuple[FloatArray, FloatArray]:
    def f(x_: FloatArray, u_: FloatArray) -> FloatArray:
        return rig.derivatives(x_, float(u_[0]), float(u_[1]))

    a = np.empty((6, 6))
    b = np.empty((6, 2))
    for i, h in enumerate(RELATIVE_STEP * STATE_SCALES):
        e = np.zeros(6)
        e[i] = h
        a[:, i] = (f(x + e, u) - f(x - e, u)) / (2 * h)
    h = RELATIVE_STEP * VOLT_SCALE
    for j in range(2):
        e = np.zeros(2)
        e[j] = h
        b[:, j] = (f(x, u + e) - f(x, u - e)) / (2 * h)
    return a, b


def _plant(rig: _pam.Rig, angle_deg: float, mean_pressure_bar: float) -> tuple[Any, dict[str, Any]]:
    control = _control()
    op = operating_point(rig, angle_deg, mean_pressure_bar=mean_pressure_bar)
    x, u = op["state"], op["valve"]
    # the spool's kink at closed and the dead band's edges: the central
    # difference must stay on one side of them
    h = RELATIVE_STEP
    if np.any(np.abs(x[4:6]) <= 10 * h) or np.any(np.abs(op["dead_band_margin"]) <= 10 * h):
        raise _error(
            "rig",
            "rests with a valve closed on its dead band (no leak to balance): the flow law has a kink "
            "there and no derivative; give the rig a valve_leak_fraction > 0",
        )
    residual = rig.derivatives(x, float(u[0]), float(u[1]))
    if np.any(np.abs(residual) > 1e-6 * (STATE_SCALES + 1.0)):
        raise _error("angle_deg", f"gives no rest state at {angle_deg} deg (derivatives {residual})")
    a, b = _plant_jacobians(rig, x, u)
    c = np.zeros((3, 6))
    c[0, 0] = c[1, 2] = c[2, 3] = 1.0
    plant = control.ss(
        a, b, c, np.zeros((3, 2)),
        inputs=["valve_up", "valve_down"], outputs=["angle", "pressure_up", "pressure_down"],
        states=list(STATE_NAMES), name="rig",
    )
    return plant, op


def _markov(loop: Any, readings: FloatArray, dp_bar: float, kick: FloatArray) -> FloatArray:
    """Valve commands (V) of ``loop`` started bumplessly at the operating
    point and primed there by one undisturbed tick (a PID's first tick
    after a reset has no derivative), fed ``readings + kick[k]`` (set-point
    deg, angle deg, pressures bar gauge) at tick ``k``."""
    loop.reset()
    loop.preset_pressure_difference(dp_bar)
    loop.step(*readings)
    out = np.empty((len(kick), 2))
    for k, d in enumerate(kick):
        act = loop.step(*(readings + d))
        out[k] = act.valve_up, act.valve_down
    if loop.fault is not None:
        raise _error("loop", f"latched {loop.fault} while probed at the operating point")
    return out


def _realise_loop(loop: Any, readings: FloatArray, dp_bar: float) -> tuple[FloatArray, ...]:
    """The loop as a discrete LTI system from (set-point deg, angle deg,
    pressures bar) to valve volts, by the Ho-Kalman realisation of its
    impulse responses (deviations from the undisturbed run; exact for a
    linear controller), checked on a random input sequence."""
    k = LOOP_MARKOV
    nominal = _markov(loop, readings, dp_bar, np.zeros((k, 4)))
    y = np.empty((k, 2, 4))
    for j in range(4):
        kick = np.zeros((k, 4))
        kick[0, j] = 1e-3
        y[:, :, j] = (_markov(loop, readings, dp_bar, kick) - nominal) / 1e-3
    m = (k - 1) // 2
    hankel = np.block([[y[1 + i + j] for j in range(m)] for i in range(m)])
    shifted = np.block([[y[2 + i + j] for j in range(m)] for i in range(m)])
    u, s, vt = np.linalg.svd(hankel)
    r = int(np.sum(s > 1e-9 * s[0]))
    w = 1.0 / np.sqrt(s[:r])
    ac = (w[:, None] * (u[:, :r].T @ shifted @ vt[:r].T)) * w[None, :]
    bc = (np.sqrt(s[:r])[:, None] * vt[:r])[:, :4]
    cc = (u[:, :r] * np.sqrt(s[:r]))[:2]
    dc = y[0]
    # the realisation must reproduce the loop on an input it was not built from
    probe = 1e-3 * np.random.default_rng(0).standard_normal((k, 4))
    got = _markov(loop, readings, dp_bar, probe) - nominal
    xc = np.zeros(r)
    want = np.empty((k, 2))
    for i, d in enumerate(probe):
        want[i] = cc @ xc + dc @ d
        xc = ac @ xc + bc @ d
    loop.reset()
    if np.max(np.abs(got - want)) > 1e-7 * max(1e-3, float(np.max(np.abs(got)))):
        raise _error("loop", "does not act as a linear time-invariant controller around this operating point")
    return ac, bc, cc, dc


def linearize(
    rig: _pam.Rig,
    loop: Any = None,
    *,
    angle_deg: float,
    mean_pressure_bar: float | None = None,
    open_loop: bool = False,
) -> control.StateSpace:
    """The rig linearised at rest at ``angle_deg`` (:func:`operating_point`),
    in deviations from it, SI:

    * without ``loop``: the plant as a continuous ``control.StateSpace``,
      inputs ``valve_up``, ``valve_down`` (V), outputs ``angle`` (rad),
      ``pressure_up``, ``pressure_down`` (Pa), states ``STATE_NAMES``; its
      matrices are central differences of the kernel's own
      ``Rig.derivatives`` with steps ``RELATIVE_STEP * STATE_SCALES``;
      ``mean_pressure_bar`` defaults to 3;
    * with ``loop`` (a ``CascadeLoop``): the closed loop at the loop's sample
      time from ``setpoint`` (rad) to ``angle`` (rad), discrete: the plant
      sampled with the command held over a tick (zero-order hold), the loop
      realised from its own ticks, the reading at tick k feeding the command
      of tick k as in ``simulate``; ``mean_pressure_bar`` is the loop's.
      ``open_loop`` gives instead the loop gain at the angle sensor
      (negative-feedback convention, for ``control.stability_margins``).
      ``rig`` and ``loop`` are left as they were (it works on copies).

    The muscles' hysteresis elements count with their pre-sliding
    stiffness (small motions); the model holds while the valve commands
    stay outside the dead band on the side they rest on."""
    control = _control()
    # on copies (fresh objects of the same configuration): the user's rig
    # keeps its hysteresis state and the loop its integrators
    rig = copy.deepcopy(rig)
    loop = copy.deepcopy(loop)
    if loop is None:
        if open_loop:
            raise _error("open_loop", "needs a loop to open")
        plant, _ = _plant(rig, angle_deg, 3.0 if mean_pressure_bar is None else mean_pressure_bar)
        return plant
    if not isinstance(loop, _pam.CascadeLoop):
        raise _error("loop", f"must be a CascadeLoop or None (got {type(loop).__name__})")
    ts = loop.ts
    if mean_pressure_bar is None:
        # eq. (7) with no error: both references at P0
        loop.reset()
        act = loop.step(angle_deg, angle_deg, 0.0, 0.0)
        mean_pressure_bar = 0.5 * (act.pressure_ref_up_bar + act.pressure_ref_down_bar)
    plant, op = _plant(rig, angle_deg, mean_pressure_bar)
    atm = rig.parameters()["atmosphere"]
    x = op["state"]
    readings = np.array([angle_deg, angle_deg, (x[2] - atm) / 1e5, (x[3] - atm) / 1e5])
    ac, bc, cc, dc = _realise_loop(loop, readings, op["dp_bar"])
    # the loop in SI: set-point and angle in rad, pressures in Pa
    si = np.diag([np.degrees(1.0), np.degrees(1.0), 1e-5, 1e-5])
    bc, dc = bc @ si, dc @ si
    sampled = control.sample_system(plant, ts, method="zoh")
    phi, gamma, cp = sampled.A, sampled.B, sampled.C
    r = ac.shape[0]
    # closed loop: x+ = phi x + gamma v, c+ = ac c + bc [s; y], v = cc c + dc [s; y]
    by, dy = bc[:, 1:], dc[:, 1:]
    a_cl = np.block([[phi + gamma @ dy @ cp, gamma @ cc], [by @ cp, ac]])
    if open_loop:
        # the angle the loop reads is an input w; r = 0
        cw = cp.copy()
        cw[0] = 0.0
        a_cl = np.block([[phi + gamma @ dy @ cw, gamma @ cc], [by @ cw, ac]])
        b_cl = np.vstack([gamma @ dc[:, 1:2], bc[:, 1:2]])
        sign, inputs = -1.0, ["angle_read"]
    else:
        b_cl = np.vstack([gamma @ dc[:, :1], bc[:, :1]])
        sign, inputs = 1.0, ["setpoint"]
    c_cl = np.concatenate([cp[0], np.zeros(r)])[None, :]
    return control.ss(
        a_cl, sign * b_cl, c_cl, np.zeros((1, 1)), ts,
        inputs=inputs, outputs=["angle"],
        states=list(STATE_NAMES) + [f"loop_{i}" for i in range(r)], name="rig+loop",
    )
