"""Python API of the model core: loading, errors as Python exceptions, poses by name, CLI."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import neuromech as nm

PENDULUM = """<?xml version="1.0" encoding="UTF-8"?>
<OpenSimDocument Version="40000"><Model name="pendulum">
 <gravity>0 -9.81 0</gravity>
 <BodySet><objects>
  <Body name="link"><mass>2</mass><mass_center>0 -0.5 0</mass_center>
   <inertia>0.1 0.1 0.1 0 0 0</inertia></Body>
 </objects></BodySet>
 <JointSet><objects>
  <PinJoint name="hinge">
   <socket_parent_frame>ground_offset</socket_parent_frame>
   <socket_child_frame>link_offset</socket_child_frame>
   <coordinates><Coordinate name="theta"><default_value>0.3</default_value></Coordinate></coordinates>
   <frames>
    <PhysicalOffsetFrame name="ground_offset"><socket_parent>/ground</socket_parent>
     <translation>0 0 0</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame>
    <PhysicalOffsetFrame name="link_offset"><socket_parent>/bodyset/link</socket_parent>
     <translation>0 0 0</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame>
   </frames>
  </PinJoint>
 </objects></JointSet>
 <MarkerSet><objects>
  <Marker name="tip"><socket_parent_frame>/bodyset/link</socket_parent_frame>
   <location>0 -1 0</location></Marker>
 </objects></MarkerSet>
</Model></OpenSimDocument>
"""


@pytest.fixture()
def pendulum() -> nm.Model:
    return nm.Model(nm.read_osim_string(PENDULUM, "pendulum.osim"))


def test_pendulum_closed_form(pendulum: nm.Model) -> None:
    # Pin about z through the origin; mass center 0.5 m below: I_O = I_c + m r^2.
    m, r, ic, g = 2.0, 0.5, 0.1, 9.81
    th = 0.7
    q = np.array([th])
    assert pendulum.mass_matrix(q)[0, 0] == pytest.approx(ic + m * r * r, rel=1e-14)
    # Potential V = -m g r cos(th): generalized gravity g(q) = dV/dq = m g r sin(th).
    assert pendulum.gravity_force(q)[0] == pytest.approx(m * g * r * np.sin(th), rel=1e-14)
    tip = pendulum.marker_positions(q)[0]
    np.testing.assert_allclose(tip, [np.sin(th), -np.cos(th), 0.0], atol=1e-15)
    np.testing.assert_allclose(pendulum.center_of_mass(q), 0.5 * tip, atol=1e-15)
    assert pendulum.default_q[0] == pytest.approx(0.3)


def test_errors_become_python_exceptions(pendulum: nm.Model) -> None:
    with pytest.raises(ValueError, match=r"q has size 2 but the model expects 1"):
        pendulum.mass_matrix(np.zeros(2))
    with pytest.raises(ValueError, match=r"theta.*not finite"):
        pendulum.mass_matrix(np.array([np.nan]))
    with pytest.raises(IndexError, match=r"no coordinate named 'phi'.*theta"):
        pendulum.coordinate_index("phi")
    with pytest.raises(IndexError, match=r"no body named 'femur'"):
        pendulum.station_position(np.zeros(1), "femur", np.zeros(3))
    bad = PENDULUM.replace("<mass>2</mass>", "<mass>-1</mass>")
    with pytest.raises(ValueError, match=r"pendulum.osim:\d+: body 'link' has mass -1"):
        nm.Model(nm.read_osim_string(bad, "pendulum.osim"))
    with pytest.raises(ValueError, match=r"bad.osim:1: XML parse error"):
        nm.read_osim_string("<OpenSimDocument Version='40000'><Model>", "bad.osim")
    with pytest.raises(FileNotFoundError):
        nm.load_model("/nonexistent/model.osim")


def test_pose_from_dict_degrees(pendulum: nm.Model) -> None:
    q = nm.pose_from_dict(pendulum, {"theta": 90.0}, degrees=True)
    assert q[0] == pytest.approx(np.pi / 2)
    with pytest.raises(IndexError):
        nm.pose_from_dict(pendulum, {"nope": 1.0})


def test_inverse_forward_dynamics_round_trip(pendulum: nm.Model) -> None:
    q, u, qdd = np.array([0.4]), np.array([1.3]), np.array([-2.0])
    tau = pendulum.inverse_dynamics(q, u, qdd)
    np.testing.assert_allclose(pendulum.forward_dynamics(q, u, tau), qdd, rtol=1e-12)
    # A horizontal force at the tip, expressed as body forces at the body origin.
    f = np.zeros((pendulum.num_bodies, 6))
    f[1, 3] = 5.0  # force +x at the link origin (on the axis): no moment
    np.testing.assert_allclose(pendulum.inverse_dynamics(q, u, qdd, f), tau, atol=1e-12)
    f[1, 2] = 1.5  # torque about z
    np.testing.assert_allclose(pendulum.inverse_dynamics(q, u, qdd, f), tau - 1.5, atol=1e-12)
    with pytest.raises(ValueError, match=r"body_forces has shape"):
        pendulum.inverse_dynamics(q, u, qdd, np.zeros((1, 6)))


def test_passive_coordinate_forces_enter_the_dynamics(tmp_path) -> None:
    """A CoordinateLimitForce beyond its transition is -K (q - q_up) - c qdot (K and c per degree
    in the file), and inverse / forward dynamics apply it; a bad name is an IndexError."""
    path = tmp_path / "limited.osim"
    force = """ <ForceSet><objects>
  <CoordinateLimitForce name="limit"><coordinate>theta</coordinate>
   <upper_stiffness>2</upper_stiffness><upper_limit>45</upper_limit>
   <lower_stiffness>2</lower_stiffness><lower_limit>-45</lower_limit>
   <damping>0.1</damping><transition>5</transition></CoordinateLimitForce>
 </objects></ForceSet>
</Model>"""
    path.write_text(PENDULUM.replace("</Model>", force))
    model = nm.load_model(path)
    (tmp_path / "plain.osim").write_text(PENDULUM)
    plain = nm.load_model(tmp_path / "plain.osim")
    assert model.coordinate_force_names == ["limit"] and plain.coordinate_force_names == []
    q, u, qdd = np.radians([60.0]), np.array([0.5]), np.array([1.0])
    per_rad = 180.0 / np.pi
    want = -2.0 * per_rad * (q[0] - np.radians(45.0)) - 0.1 * per_rad * u[0]
    assert model.coordinate_forces(q, u)[0] == pytest.approx(want, rel=1e-12)
    assert model.coordinate_forces(q, u, ["limit"])[0] == pytest.approx(want, rel=1e-12)
    assert model.coordinate_forces(np.radians([10.0]), u)[0] == 0.0  # within the limits
    tau = model.inverse_dynamics(q, u, qdd)
    assert tau[0] == pytest.approx(plain.inverse_dynamics(q, u, qdd)[0] - want, rel=1e-12)
    assert model.forward_dynamics(q, u, tau)[0] == pytest.approx(qdd[0], rel=1e-10)
    with pytest.raises(IndexError, match="coordinate force 'knee' is not one of the model's 1"):
        model.coordinate_forces(q, u, ["knee"])
    with pytest.raises(ValueError, match="q"):
        model.coordinate_forces(np.zeros(2), u)


def test_load_model_warns_of_a_force_it_does_not_apply(tmp_path) -> None:
    """A PointToPointSpring (which OpenSim applies and neuromech does not) loads, with a
    UserWarning naming file, line and element; ``neuromech info`` prints it once."""
    path = tmp_path / "limited.osim"
    force = """ <ForceSet><objects>
  <PointToPointSpring name="limit"><socket_body1>/ground</socket_body1>
   <socket_body2>/bodyset/link</socket_body2><stiffness>5</stiffness></PointToPointSpring>
 </objects></ForceSet>
</Model>"""
    text = PENDULUM.replace("</Model>", force)
    path.write_text(text)
    line = text[: text.index("<PointToPointSpring")].count("\n") + 1
    want = f"{path}:{line}: <PointToPointSpring> 'limit' is kept but not applied"
    with pytest.warns(UserWarning) as record:
        model = nm.load_model(path)
    assert [str(w.message) for w in record if want in str(w.message)], [
        str(w.message) for w in record
    ]
    assert model.spec.warnings[0].startswith(want) and len(model.spec.warnings) == 1
    out = subprocess.run(
        [sys.executable, "-m", "neuromech", "info", str(path)], capture_output=True, text=True
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.count(want) == 1 and want not in out.stderr


def test_cli_info_and_demo(tmp_path) -> None:
    path = tmp_path / "pendulum.osim"
    path.write_text(PENDULUM)
    out = subprocess.run(
        [sys.executable, "-m", "neuromech", "info", str(path)], capture_output=True, text=True
    )
    assert out.returncode == 0, out.stderr
    assert "coordinates (q): 1" in out.stdout and "theta" in out.stdout
    out = subprocess.run(
        [sys.executable, "-m", "neuromech", "demo", str(path), "--poses", "3"],
        capture_output=True,
        text=True,
    )
    assert out.returncode == 0, out.stderr
    assert "[3/3] done: 3 poses" in out.stdout
    bad = tmp_path / "bad.osim"
    bad.write_text("<Model")
    out = subprocess.run(
        [sys.executable, "-m", "neuromech", "info", str(bad)], capture_output=True, text=True
    )
    assert out.returncode == 2
    assert "bad.osim:1: XML parse error" in out.stderr
