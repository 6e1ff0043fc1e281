"""``pam.Chain`` against the plain-numpy reference (``reference_chain.py``)
on random chains and states (Hypothesis), batch shapes, the URDF path and
bad input.

Tolerances: kinematics and the mass matrix 1e-10 (relative to the
quantity's scale, plus that absolutely); everything that goes through the
reference's finite-difference Coriolis term or Jacobian bias 1e-6 relative
(central differences with h = 1e-6); forward dynamics 1e-6 relative.
"""

from __future__ import annotations

import math
import pathlib
import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pam
from reference_chain import ChainRef, rodrigues

ROOT = pathlib.Path(__file__).resolve().parents[1]
MODELS = pathlib.Path(pam.__file__).resolve().parent / "models"

unit = st.floats(-1.0, 1.0, allow_nan=False)


def close(a, b, rtol, what=""):
    a, b = np.asarray(a, float), np.asarray(b, float)
    scale = 1.0 + np.max(np.abs(b))
    err = np.max(np.abs(a - b)) if a.size else 0.0
    assert a.shape == b.shape, (what, a.shape, b.shape)
    assert err <= rtol * scale, f"{what}: max error {err:.3e} vs scale {scale:.3e}\n{a}\n{b}"


@st.composite
def joints(draw, n=None):
    """A random table: axes, placements (as a 4x4 origin or as URDF
    xyz/rpy), masses 0.2..4.2 kg, offset centres of mass, full consistent
    inertia tensors; one joint in four prismatic."""
    n = draw(st.integers(1, 8)) if n is None else n
    table = []
    for _ in range(n):
        v = draw(st.lists(unit, min_size=20, max_size=20))
        axis = np.array(v[0:3])
        if np.linalg.norm(axis) < 0.1:
            axis[2] += 0.5
        rpy = np.array(v[3:6]) * math.pi
        xyz = np.array(v[6:9]) * 0.3
        mass = 2.2 + 2.0 * v[9]
        com = np.array(v[10:13]) * 0.2
        s = (0.026 + 0.025 * np.array(v[13:16])) * mass
        r = rodrigues(np.array(v[16:19]) + [0, 0, 1e-3], math.pi * v[19])
        inertia = r @ np.diag([s[1] + s[2], s[0] + s[2], s[0] + s[1]]) @ r.T
        row = dict(kind="prismatic" if v[0] > 0.5 else "revolute", axis=axis, mass=mass, com=com, inertia=inertia)
        if v[1] > 0:
            row.update(xyz=xyz, rpy=rpy)
        else:
            origin = np.eye(4)
            origin[:3, :3] = pam.urdf.rpy_matrix(rpy)
            origin[:3, 3] = xyz
            row["origin"] = origin
        table.append(row)
    return table


def with_origin(table):
    """The table with every placement as a 4x4 origin (for the reference)."""
    out = []
    for row in table:
        row = dict(row)
        if "origin" not in row:
            origin = np.eye(4)
            origin[:3, :3] = pam.urdf.rpy_matrix(row.pop("rpy"))
            origin[:3, 3] = row.pop("xyz")
            row["origin"] = origin
        out.append(row)
    return out


def states(n, draw):
    v = np.array(draw(st.lists(unit, min_size=3 * n, max_size=3 * n)))
    return v[:n] * math.pi, v[n : 2 * n] * 2.0, v[2 * n :] * 5.0


GRAVITY = np.array([0.3, -1.2, -9.81])


@settings(max_examples=60)
@given(table=joints(), data=st.data())
def test_chain_matches_the_numpy_reference(table, data):
    chain = pam.Chain(table, gravity=GRAVITY)
    ref = ChainRef(with_origin(table), gravity=GRAVITY)
    n = chain.dof
    q, qd, qdd = states(n, data.draw)
    link = data.draw(st.integers(-n, n - 1))
    point = np.array(data.draw(st.lists(unit, min_size=3, max_size=3))) * 0.3
    fk = chain.forward_kinematics(q)
    close(fk, np.stack(ref.poses(q)), 1e-10, "forward_kinematics")
    close(chain.point_position(q, link, point), ref.point(q, link % n, point), 1e-10, "point_position")
    close(chain.jacobian(q, link, point), ref.jacobian(q, link % n, point), 1e-10, "jacobian")
    close(chain.jacobian_bias(q, qd, link, point), ref.jacobian_bias(q, qd, link % n, point), 1e-6, "jacobian_bias")
    m = chain.mass_matrix(q)
    close(m, ref.mass_matrix(q), 1e-10, "mass_matrix")
    close(chain.gravity_torques(q), ref.gravity_torques(q), 1e-10, "gravity_torques")
    close(chain.coriolis_torques(q, qd), ref.coriolis_torques(q, qd), 1e-6, "coriolis_torques")
    wrench = dict(link=link, point=point, force=np.array([3.0, -7.0, 12.0]), moment=np.array([0.5, 1.5, -2.0]))
    for w in (None, wrench):
        tau = chain.inverse_dynamics(q, qd, qdd, wrench=w)
        close(tau, ref.inverse_dynamics(q, qd, qdd, w), 1e-6, "inverse_dynamics")
        # forward dynamics: compare accelerations scaled by M (the residual),
        # which does not depend on M's conditioning.
        acc = chain.forward_dynamics(q, qd, tau, wrench=w)
        close(m @ acc, m @ ref.forward_dynamics(q, qd, tau, w), 1e-6, "forward_dynamics")
    assert math.isclose(chain.kinetic_energy(q, qd), ref.kinetic_energy(q, qd), rel_tol=1e-10, abs_tol=1e-12)
    assert math.isclose(chain.potential_energy(q), ref.potential_energy(q), rel_tol=1e-10, abs_tol=1e-10)
    # Seed 004 task-space terms against their definitions.
    jsq = np.eye(n)
    rows = min(n, 6)
    jsq[:rows] = ref.jacobian(q, n - 1, point)[:rows]
    # regular and not vanishing: a 1 x 1 Jacobian of 1e-303 has condition 1
    if np.linalg.cond(jsq) < 1e8 and np.linalg.svd(jsq, compute_uv=False).min() > 1e-8:
        inv = np.linalg.inv(jsq)
        close(chain.task_space_inertia(q, jsq), inv.T @ ref.mass_matrix(q) @ inv, 1e-6, "task_space_inertia")
        close(chain.task_space_gravity(q, jsq), inv.T @ ref.gravity_torques(q), 1e-6, "task_space_gravity")


@settings(max_examples=20)
@given(table=joints(), data=st.data(), batch=st.integers(1, 4))
def test_batches_equal_per_row_calls(table, data, batch):
    chain = pam.Chain(table)
    n = chain.dof
    rows = [states(n, data.draw) for _ in range(batch)]
    q, qd, qdd = (np.stack([r[k] for r in rows]) for k in range(3))
    jsq = np.stack([np.eye(n) + 0.1 * np.outer(np.arange(n), np.ones(n)) / n for _ in range(batch)])
    cases = [
        ("forward_kinematics", (q,), (batch, n, 4, 4)),
        ("point_position", (q,), (batch, 3)),
        ("jacobian", (q,), (batch, 6, n)),
        ("jacobian_bias", (q, qd), (batch, 6)),
        ("inverse_dynamics", (q, qd, qdd), (batch, n)),
        ("forward_dynamics", (q, qd, qdd), (batch, n)),
        ("gravity_torques", (q,), (batch, n)),
        ("coriolis_torques", (q, qd), (batch, n)),
        ("mass_matrix", (q,), (batch, n, n)),
        ("kinetic_energy", (q, qd), (batch,)),
        ("potential_energy", (q,), (batch,)),
        ("task_space_inertia", (q, jsq), (batch, n, n)),
        ("task_space_gravity", (q, jsq), (batch, n)),
    ]
    for name, args, shape in cases:
        method = getattr(chain, name)
        out = method(*args)
        assert out.shape == shape, (name, out.shape)
        for k in range(batch):
            one = method(*(a[k] for a in args))
            assert np.shape(one) == shape[1:], (name, np.shape(one))
            np.testing.assert_array_equal(out[k], one, err_msg=name)


def test_parameters_round_trip():
    table = [
        dict(kind="revolute", axis=[0, 0, 2], xyz=[0, 0, 0.1], rpy=[0.1, 0.2, 0.3], mass=1.0, com=[0.1, 0, 0], inertia=np.diag([0.01, 0.02, 0.02])),
        dict(kind="prismatic", axis=[1, 1, 0], xyz=[0.3, 0, 0], mass=0.5, com=[0, 0, 0.05], inertia=np.diag([0.001, 0.001, 0.001])),
    ]
    chain = pam.Chain(table, gravity=(0, -9.81, 0))
    p = chain.parameters()
    assert [r["kind"] for r in p] == ["revolute", "prismatic"]
    np.testing.assert_allclose(p[0]["axis"], [0, 0, 1])
    np.testing.assert_allclose(p[1]["axis"], [2**-0.5, 2**-0.5, 0])
    np.testing.assert_allclose(p[0]["origin"][:3, :3], pam.urdf.rpy_matrix(np.array([0.1, 0.2, 0.3])), atol=1e-15)
    again = pam.Chain(p, gravity=chain.gravity)
    q = np.array([0.4, -0.2])
    np.testing.assert_array_equal(again.mass_matrix(q), chain.mass_matrix(q))
    np.testing.assert_array_equal(chain.gravity, [0, -9.81, 0])
    assert chain.dof == 2 and repr(chain).startswith("Chain(joints=[{")


# ---------------------------------------------------------------------------
# Denavit-Hartenberg

def test_from_dh_planar_2r():
    rows = [dict(kind="revolute", a=0.4), dict(kind="revolute", a=0.3)]
    links = [dict(mass=2.0, com=[0, 0, 0], inertia=np.zeros((3, 3))), dict(mass=1.5, com=[0, 0, 0], inertia=np.zeros((3, 3)))]
    chain = pam.Chain.from_dh(rows, convention="standard", links=links, gravity=(0, -9.81, 0))
    q = np.array([0.4, 0.9])
    # Standard DH: the links' point masses sit at DH frames 1 and 2 (the far ends).
    c1 = 0.4 * np.array([math.cos(q[0]), math.sin(q[0])])
    c2 = c1 + 0.3 * np.array([math.cos(q[0] + q[1]), math.sin(q[0] + q[1])])
    np.testing.assert_allclose(chain.gravity_torques(q), 9.81 * np.array([2.0 * c1[0] + 1.5 * c2[0], 1.5 * (c2[0] - c1[0])]), atol=1e-12)
    np.testing.assert_allclose(chain.point_position(q, 1, (0.3, 0, 0))[:2], c2, atol=1e-15)
    modified = pam.Chain.from_dh([dict(kind="revolute"), dict(kind="revolute", a=0.4)], convention="modified", links=links)
    np.testing.assert_allclose(modified.point_position(q, 1, (0.3, 0, 0))[:2], c2, atol=1e-15)


# ---------------------------------------------------------------------------
# URDF

def test_seed003_urdf_matches_the_kernel_preset_and_the_design_targets():
    chain = pam.Chain.from_urdf(MODELS / "seed003_7axis.urdf")
    rust = pam.Chain.seed003()
    rng = np.random.default_rng(3)
    for _ in range(5):
        q, qd, qdd = rng.uniform(-2, 2, (3, 7))
        np.testing.assert_allclose(chain.inverse_dynamics(q, qd, qdd), rust.inverse_dynamics(q, qd, qdd), rtol=0, atol=1e-12)
        np.testing.assert_allclose(chain.mass_matrix(q), rust.mass_matrix(q), rtol=0, atol=1e-14)
    params = chain.parameters()
    total = sum(p["mass"] for p in params)
    assert 8.0 <= total <= 10.0, total
    # Reach: shoulder (joint 2) to the tool point, stretched.
    q0 = np.zeros(7)
    shoulder = chain.forward_kinematics(q0)[1][:3, 3]
    tool = chain.point_position(q0, -1, (0, 0, 0.05))
    assert abs(np.linalg.norm(tool - shoulder) - 0.80) < 1e-12
    # Worst-case gravity torque on joint 2 below 25 N m (joint 2 swept, the
    # others over a grid).
    grid = np.array([[0, a, b, c, d, e, 0] for a in np.linspace(-math.pi, math.pi, 73) for b in (0, 1.0, 2.0) for c in (0, 0.5, -0.5) for d in (0, 1.5) for e in (0, 0.7, -0.7)])
    worst = np.max(np.abs(chain.gravity_torques(grid)[:, 1]))
    assert 20.0 < worst < 25.0, worst
    limits = pam.urdf.joint_limits(MODELS / "seed003_7axis.urdf")
    assert [lim["name"] for lim in limits] == [f"joint{i}" for i in range(1, 8)]
    assert all(lim["lower"] < 0 < lim["upper"] and lim["effort"] > 0 for lim in limits)
    for p in params:
        assert np.count_nonzero(p["inertia"] - np.diag(np.diag(p["inertia"]))) == 6, "full inertia tensors"
        assert np.linalg.norm(p["com"][:2]) > 0, "offset centres of mass"


def test_seed001_urdf_matches_the_joint001_link():
    chain = pam.Chain.from_urdf(MODELS / "seed001_2link.urdf")
    assert chain.dof == 2
    q = np.zeros(2)
    m = chain.mass_matrix(q)
    # Link 3: 1.5 kg, 0.3 m, 0.05 kg m^2 about its joint (joint001.rs).
    assert math.isclose(m[1, 1], 0.05, rel_tol=1e-12)
    # Horizontal at q = 0: holding torques m g x_com.
    np.testing.assert_allclose(chain.gravity_torques(q), 9.81 * np.array([2.0 * 0.2 + 1.5 * 0.55, 1.5 * 0.15]), rtol=1e-12)
    # A positive angle raises the links (axes -y, z up).
    assert chain.forward_kinematics(np.array([0.3, 0.0]))[1][2, 3] > 0
    # Vertical plane: the links never leave y = 0.
    assert np.all(np.abs(chain.forward_kinematics(np.array([0.7, -0.4]))[:, 1, 3]) < 1e-15)
    np.testing.assert_allclose(chain.point_position(np.zeros(2), -1, (0.3, 0, 0)), [0.7, 0, 0], atol=1e-15)


FIXED_URDF = """<robot name="fixed_test">
  <link name="base"/>
  <joint name="j1" type="continuous"><parent link="base"/><child link="a"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/></joint>
  <link name="a"><inertial><origin xyz="0.1 0 0"/><mass value="1.0"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/></inertial></link>
  <joint name="bracket" type="fixed"><parent link="a"/><child link="b"/>
    <origin xyz="0.2 0 0" rpy="0 0 1.5707963267948966"/></joint>
  <link name="b"><inertial><origin xyz="0 0.05 0"/><mass value="0.5"/>
    <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/></inertial></link>
  <joint name="j2" type="prismatic"><parent link="b"/><child link="c"/>
    <origin xyz="0 0.1 0"/><axis xyz="1 0 0"/><limit lower="0" upper="0.2" effort="10" velocity="1"/></joint>
  <link name="c"><inertial><mass value="0.3"/>
    <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/></inertial></link>
  <joint name="tool" type="fixed"><parent link="c"/><child link="tip"/><origin xyz="0 0 0.2"/></joint>
  <link name="tip"><inertial><mass value="0.2"/>
    <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
</robot>"""


def test_urdf_fixed_joints_are_merged():
    chain = pam.Chain.from_urdf(FIXED_URDF)
    assert chain.dof == 2
    p = chain.parameters()
    # Link a carries b: b's centre of mass at (0.2, 0, 0) + Rz(90 deg) (0, 0.05, 0) = (0.15, 0, 0).
    assert math.isclose(p[0]["mass"], 1.5)
    np.testing.assert_allclose(p[0]["com"], [(1.0 * 0.1 + 0.5 * 0.15) / 1.5, 0, 0], atol=1e-15)
    # Parallel axes: izz = 0.002 + 0.0001 + 1.0 d1^2 + 0.5 d2^2.
    c = p[0]["com"][0]
    assert math.isclose(p[0]["inertia"][2, 2], 0.0021 + 1.0 * (0.1 - c) ** 2 + 0.5 * (0.15 - c) ** 2, rel_tol=1e-12)
    # j2's origin through the bracket: (0.2, 0, 0) + Rz(90 deg) (0, 0.1, 0), axis rotated too.
    np.testing.assert_allclose(p[1]["origin"][:3, 3], [0.1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(p[1]["origin"][:3, :3] @ p[1]["axis"], [0, 1, 0], atol=1e-15)
    # The tool's 0.2 kg joins link c, 0.2 m up.
    assert math.isclose(p[1]["mass"], 0.5)
    np.testing.assert_allclose(p[1]["com"], [0, 0, 0.08], atol=1e-15)
    # An explicit tip cuts the chain there.
    short = pam.Chain.from_urdf(FIXED_URDF, tip="c")
    assert math.isclose(short.parameters()[1]["mass"], 0.3)
    only_first = pam.Chain.from_urdf(FIXED_URDF, tip="b")
    assert only_first.dof == 1 and math.isclose(only_first.parameters()[0]["mass"], 1.5)


def raises_named(parameter, fn, *args, **kwargs):
    with pytest.raises(pam.PamError) as info:
        fn(*args, **kwargs)
    assert info.value.parameter == parameter, (info.value.parameter, str(info.value))
    return info.value


def test_urdf_refusals_name_the_element():
    branching = FIXED_URDF.replace(
        "</robot>",
        '<joint name="j3" type="revolute"><parent link="a"/><child link="d"/><axis xyz="0 1 0"/></joint><link name="d"/></robot>',
    )
    err = raises_named("link", pam.Chain.from_urdf, branching)
    assert "'a'" in str(err) and "j3" in str(err)
    # A tip on one branch is fine; a movable branch off the path is not.
    raises_named("link", pam.Chain.from_urdf, branching, tip="c")
    floating = FIXED_URDF.replace('type="continuous"', 'type="floating"')
    assert "j1" in str(raises_named("joint", pam.Chain.from_urdf, floating))
    raises_named("path_or_xml", pam.Chain.from_urdf, "<robot><link name='x'/>")
    raises_named("path_or_xml", pam.Chain.from_urdf, ROOT / "does-not-exist.urdf")
    raises_named("tip", pam.Chain.from_urdf, FIXED_URDF, tip="nowhere")
    bad_mass = FIXED_URDF.replace('<mass value="0.3"/>', '<mass value="-0.3"/>')
    raises_named("mass", pam.Chain.from_urdf, bad_mass)
    bad_number = FIXED_URDF.replace('xyz="0 0 0.1"', 'xyz="0 zero 0.1"')
    assert "j1" in str(raises_named("joint", pam.Chain.from_urdf, bad_number))


# ---------------------------------------------------------------------------
# Bad input

GOOD = dict(kind="revolute", axis=[0, 0, 1], xyz=[0, 0, 0.1], mass=1.0, com=[0.1, 0, 0], inertia=np.diag([0.01, 0.02, 0.02]))


def test_bad_tables_raise_named_errors():
    def table(**change):
        row = dict(GOOD)
        row.update(change)
        return [GOOD, row]

    raises_named("joints", pam.Chain, [])
    raises_named("joints", pam.Chain, [GOOD] * 9)
    raises_named("joints", pam.Chain, table(colour="red"))
    raises_named("kind", pam.Chain, table(kind="helical"))
    raises_named("axis", pam.Chain, table(axis=[0, 0, 0]))
    raises_named("axis", pam.Chain, table(axis=[0, 0]))
    raises_named("mass", pam.Chain, table(mass=-1.0))
    raises_named("mass", pam.Chain, table(mass=math.nan))
    raises_named("com", pam.Chain, table(com=[0, math.inf, 0]))
    raises_named("inertia", pam.Chain, table(inertia=np.diag([0.01, 0.01, 0.03])))
    raises_named("inertia", pam.Chain, table(inertia=[[0.01, 0.001, 0], [0, 0.01, 0], [0, 0, 0.01]]))
    err = raises_named("inertia", pam.Chain, table(inertia=np.diag([-0.01, 0.02, 0.02])))
    assert "joint 1" in str(err)
    raises_named("origin", pam.Chain, table(origin=np.diag([1.0, 1.0, 2.0, 1.0])))
    raises_named("origin", pam.Chain, table(origin=np.eye(4)))  # with xyz as well
    raises_named("rpy", pam.Chain, table(rpy=[0, math.nan, 0]))
    raises_named("gravity", pam.Chain, [GOOD], gravity=(0, 0, math.nan))
    raises_named("gravity", pam.Chain, [GOOD], gravity=(0, 0))
    raises_named("convention", pam.Chain.from_dh, [dict(kind="revolute")], convention="craig", links=[dict(mass=1.0)])
    raises_named("links", pam.Chain.from_dh, [dict(kind="revolute")], links=[])
    # A joint that moves no inertia has no forward dynamics.
    massless = pam.Chain([GOOD, dict(GOOD, mass=0.0, inertia=np.zeros((3, 3)))])
    raises_named("inertia", massless.forward_dynamics, np.zeros(2), np.zeros(2), np.zeros(2))


def test_bad_states_raise_named_errors():
    chain = pam.Chain.from_urdf(MODELS / "seed003_7axis.urdf")
    q = np.zeros(7)
    raises_named("q", chain.mass_matrix, np.zeros(6))
    raises_named("q", chain.mass_matrix, np.zeros((2, 3, 7)))
    raises_named("q", chain.gravity_torques, np.array([0, 0, math.nan, 0, 0, 0, 0]))
    raises_named("qd", chain.coriolis_torques, q, np.full(7, math.inf))
    raises_named("qd", chain.inverse_dynamics, q, np.zeros((2, 7)), q)
    raises_named("qdd", chain.inverse_dynamics, q, q, np.zeros(8))
    raises_named("tau", chain.forward_dynamics, q, q, [math.nan] * 7)
    raises_named("link", chain.jacobian, q, link=7)
    raises_named("link", chain.point_position, q, link=-8)
    raises_named("point", chain.jacobian, q, point=(0, 0))
    raises_named("wrench", chain.inverse_dynamics, q, q, q, wrench=dict(link=9, force=(1, 0, 0)))
    raises_named("wrench", chain.inverse_dynamics, q, q, q, wrench=dict(force=(1, 0, 0)))
    raises_named("wrench", chain.inverse_dynamics, q, q, q, wrench=dict(link=0, force=(1, math.nan, 0)))
    raises_named("wrench", chain.forward_dynamics, q, q, q, wrench=dict(link=0, torque=(1, 0, 0)))
    raises_named("jacobian", chain.task_space_inertia, q, np.zeros((7, 7)))
    raises_named("jacobian", chain.task_space_gravity, q, np.eye(6))
    raises_named("jacobian", chain.task_space_gravity, np.zeros((2, 7)), np.stack([np.eye(7)] * 3))
    raises_named("jacobian", chain.task_space_gravity, q, np.full((7, 7), math.nan))


@settings(max_examples=200)
@given(values=st.lists(st.floats(allow_nan=True, allow_infinity=True, width=64), min_size=7, max_size=7))
def test_arbitrary_floats_give_a_result_or_a_pam_error(values):
    chain = pam.Chain.from_urdf(MODELS / "seed003_7axis.urdf")
    x = np.array(values)
    for call in (
        lambda: chain.mass_matrix(x),
        lambda: chain.inverse_dynamics(x, x, x),
        lambda: chain.forward_dynamics(x, x, x),
        lambda: chain.jacobian(x),
        lambda: chain.jacobian_bias(x, x),
        lambda: chain.kinetic_energy(x, x),
        lambda: chain.task_space_inertia(np.zeros(7), np.diag(x)),
    ):
        try:
            call()
        except pam.PamError as e:
            assert e.parameter in {"q", "qd", "qdd", "tau", "jacobian", "inertia"}
