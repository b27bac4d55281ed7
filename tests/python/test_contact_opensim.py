"""Contact forces against OpenSim (subprocess oracle): HuntCrossleyForce and
SmoothSphereHalfSpaceForce on a sphere-on-plane model at seeded poses and speeds, and the
2D_gait model's foot contacts, within 1e-9 relative."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from opensim_oracle import run_contact_oracle, run_forward_oracle

import neuromech as nm

REL = 1e-9


def _frame(name: str, parent: str, t: str = "0 0 0", o: str = "0 0 0") -> str:
    return (
        f'<PhysicalOffsetFrame name="{name}"><socket_parent>{parent}</socket_parent>'
        f"<translation>{t}</translation><orientation>{o}</orientation></PhysicalOffsetFrame>"
    )


def _coords(names: list[str]) -> str:
    return "".join(
        f'<Coordinate name="{n}"><default_value>0</default_value><range>-10 10</range></Coordinate>'
        for n in names
    )


def _hc(name: str, geometry: str, k: float, c: float, us: float, ud: float, uv: float) -> str:
    return (
        f'<HuntCrossleyForce name="{name}"><contact_parameters>'
        "<HuntCrossleyForce::ContactParametersSet><objects><HuntCrossleyForce::ContactParameters>"
        f"<geometry>{geometry}</geometry><stiffness>{k!r}</stiffness>"
        f"<dissipation>{c!r}</dissipation><static_friction>{us!r}</static_friction>"
        f"<dynamic_friction>{ud!r}</dynamic_friction><viscous_friction>{uv!r}</viscous_friction>"
        "</HuntCrossleyForce::ContactParameters></objects></HuntCrossleyForce::ContactParametersSet>"
        "</contact_parameters><transition_velocity>0.05</transition_velocity></HuntCrossleyForce>"
    )


def _smooth(name: str, sphere: str, k: float, c: float) -> str:
    return (
        f'<SmoothSphereHalfSpaceForce name="{name}">'
        f"<socket_sphere>/contactgeometryset/{sphere}</socket_sphere>"
        "<socket_half_space>/contactgeometryset/floor</socket_half_space>"
        f"<stiffness>{k!r}</stiffness><dissipation>{c!r}</dissipation>"
        "<static_friction>0.9</static_friction><dynamic_friction>0.7</dynamic_friction>"
        "<viscous_friction>0.3</viscous_friction><transition_velocity>0.1</transition_velocity>"
        "</SmoothSphereHalfSpaceForce>"
    )


def sphere_plane_osim() -> str:
    """A body on a PlanarJoint carrying a body on a GimbalJoint (3D motion of its points) with
    three spheres: Hunt-Crossley, smoothed, and a tilted plane offset from ground."""
    bodies = "".join(
        f'<Body name="{b}"><mass>{m}</mass><mass_center>0 0 0</mass_center>'
        f"<inertia>0.01 0.02 0.015 0 0 0</inertia></Body>"
        for b, m in (("carrier", 3.0), ("ball", 2.0))
    )
    planar = (
        '<PlanarJoint name="planar"><socket_parent_frame>g</socket_parent_frame>'
        f"<socket_child_frame>c</socket_child_frame><coordinates>{_coords(['rz', 'tx', 'ty'])}"
        f"</coordinates><frames>{_frame('g', '/ground')}{_frame('c', '/bodyset/carrier')}</frames>"
        "</PlanarJoint>"
    )
    gimbal = (
        '<GimbalJoint name="gimbal"><socket_parent_frame>p</socket_parent_frame>'
        f"<socket_child_frame>k</socket_child_frame><coordinates>{_coords(['g1', 'g2', 'g3'])}"
        f"</coordinates><frames>{_frame('p', '/bodyset/carrier', '0.05 -0.1 0.02', '0.1 0 0.2')}"
        f"{_frame('k', '/bodyset/ball', '0 0.02 0', '0 0.3 0')}</frames></GimbalJoint>"
    )
    spheres = (
        '<ContactSphere name="s_hc"><socket_frame>/bodyset/ball</socket_frame><radius>0.05</radius>'
        "<location>0.03 -0.02 0.01</location></ContactSphere>"
        '<ContactSphere name="s_smooth"><socket_frame>/bodyset/ball</socket_frame>'
        "<radius>0.03</radius><location>-0.04 -0.03 0.02</location></ContactSphere>"
        '<ContactSphere name="s_tilt"><socket_frame>/bodyset/carrier</socket_frame>'
        "<radius>0.04</radius><location>0.1 -0.05 -0.03</location></ContactSphere>"
        '<ContactHalfSpace name="floor"><socket_frame>/ground</socket_frame>'
        "<location>0 0 0</location><orientation>0 0 -1.5707963267948966</orientation>"
        "</ContactHalfSpace>"
        '<ContactHalfSpace name="ramp"><socket_frame>/ground</socket_frame>'
        "<location>0.02 0.01 -0.01</location><orientation>0.1 -0.05 -1.45</orientation>"
        "</ContactHalfSpace>"
    )
    forces = (
        _hc("hc", "s_hc floor", 2.0e6, 1.5, 0.8, 0.6, 0.2)
        + _smooth("smooth", "s_smooth", 3.0e6, 2.0)
        + _hc("hc_tilt", "s_tilt ramp", 1.0e6, 0.8, 0.9, 0.5, 0.1)
    )
    return (
        '<?xml version="1.0"?><OpenSimDocument Version="40000"><Model name="sphere_plane">'
        f"<gravity>0 -9.80665 0</gravity><BodySet><objects>{bodies}</objects></BodySet>"
        f"<JointSet><objects>{planar}{gimbal}</objects></JointSet>"
        f"<ForceSet><objects>{forces}</objects></ForceSet>"
        f"<ContactGeometrySet><objects>{spheres}</objects></ContactGeometrySet>"
        "</Model></OpenSimDocument>"
    )


def _sphere_body_forces(model: nm.Model, contact: nm.ContactSet, q, u) -> np.ndarray:
    """(nforce, 6): force on the sphere body (force; torque about its origin), in ground."""
    out = contact.compute(model, q, u)
    rows = []
    for i in range(contact.num_forces):
        origin = np.asarray(model.body_transform(q, contact.sphere_body(i)))[:3, 3]
        f = out["force"][i]
        rows.append(np.concatenate([f, np.cross(out["point"][i] - origin, f)]))
    return np.array(rows)


def _compare(model, contact, q_all, u_all, answer, label_of) -> float:
    labels = list(answer["contact_labels"])
    worst = 0.0
    for k in range(q_all.shape[0]):
        ours = _sphere_body_forces(model, contact, q_all[k], u_all[k])
        for i, name in enumerate(contact.force_names):
            prefix = label_of(name, i)
            cols = [labels.index(f"{prefix}.{w}.{a}") for w in ("force", "torque") for a in "XYZ"]
            ref = answer["contact_values"][k, cols]
            for part in (slice(0, 3), slice(3, 6)):
                scale = max(np.linalg.norm(ref[part]), 1e-6)
                err = np.linalg.norm(ours[i, part] - ref[part]) / scale
                worst = max(worst, err)
                assert err <= REL, (name, k, ours[i], ref)
    return worst


def test_sphere_plane_matches_opensim(tmp_path: Path) -> None:
    path = tmp_path / "sphere_plane.osim"
    path.write_text(sphere_plane_osim())
    model = nm.Model(nm.read_osim(str(path)))
    contact = nm.ContactSet(model, nm.read_contact_spec(model.spec))
    assert contact.force_names == ["hc", "smooth", "hc_tilt"]
    rng = np.random.default_rng(7)
    n = 24
    q = np.zeros((n, model.nq))
    q[:, 0] = rng.uniform(-0.3, 0.3, n)  # rz
    q[:, 1] = rng.uniform(-0.2, 0.2, n)  # tx
    q[:, 3:] = rng.uniform(-0.4, 0.4, (n, 3))
    u = rng.uniform(-0.8, 0.8, (n, model.nu))
    u[:4] *= 0.0  # some poses at rest (no friction)
    # Height: one sphere per pose (in turn) between 3 mm above and 6 mm into its plane.
    for k in range(n):
        q[k, 2] = 0.2
        target = rng.uniform(-0.003, 0.006)
        for _ in range(3):  # the ramp's normal is not vertical: a few secant steps
            depth = contact.compute(model, q[k], u[k])["depth"][k % 3]
            q[k, 2] += (depth - target) / (0.99 if k % 3 == 2 else 1.0)
    depths = np.array([contact.compute(model, q[k], u[k])["depth"] for k in range(n)])
    assert ((depths > 0).sum(axis=0) >= 4).all(), depths
    answer = run_contact_oracle(path, model.coordinate_names, q, u)
    body = {0: "ball", 1: "Sphere", 2: "carrier"}
    worst = _compare(model, contact, q, u, answer, lambda name, i: f"{name}.{body[i]}")
    print(f"sphere-plane: worst relative error {worst:.2e}")


def test_gait2d_contacts_match_opensim(opensim_data: Path) -> None:
    path = opensim_data / "gait2d" / "2D_gait.osim"
    model = nm.load_model(path)
    contact = nm.ContactSet(model, nm.read_contact_spec(model.spec))
    assert contact.group_names == ["calcn_r", "calcn_l"]
    rng = np.random.default_rng(11)
    n = 16
    names = list(model.coordinate_names)
    ty = names.index("pelvis_ty")
    q = np.tile(np.asarray(model.default_q), (n, 1))
    for j, c in enumerate(names):
        if c.startswith(("hip", "knee", "ankle", "lumbar")):
            q[:, j] += rng.uniform(-0.3, 0.3, n)
    q[:, names.index("knee_angle_r")] = -np.abs(q[:, names.index("knee_angle_r")])
    q[:, names.index("knee_angle_l")] = -np.abs(q[:, names.index("knee_angle_l")])
    q[:, names.index("pelvis_tilt")] = rng.uniform(-0.1, 0.1, n)
    u = rng.uniform(-1.0, 1.0, (n, model.nu))
    for k in range(n):
        depth = contact.compute(model, q[k], u[k])["depth"]
        q[k, ty] += depth.max() - rng.uniform(-0.002, 0.01)
    answer = run_contact_oracle(path, names, q, u)
    worst = _compare(model, contact, q, u, answer, lambda name, i: f"{name}.Sphere")
    print(f"2D_gait: worst relative error {worst:.2e}")
    # Per-foot outputs: the group force is the sum of its spheres' forces.
    out = contact.compute(model, q[0], u[0])
    np.testing.assert_allclose(out["group_force"][0], out["force"][0] + out["force"][2], rtol=1e-14)


def test_bad_contact_inputs(tmp_path: Path) -> None:
    path = tmp_path / "m.osim"
    path.write_text(sphere_plane_osim())
    model = nm.Model(nm.read_osim(str(path)))
    spec = nm.read_contact_spec(model.spec)
    spheres = spec.spheres  # a copy: edit, then assign back
    spheres[0].body = "no_such_body"
    spec.spheres = spheres
    with pytest.raises(ValueError, match="no_such_body"):
        nm.ContactSet(model, spec)
    spec = nm.read_contact_spec(model.spec)
    forces = spec.forces
    forces[1].smooth.stiffness = -3.0
    spec.forces = forces
    with pytest.raises(ValueError, match="stiffness must be finite and >= 0, got -3"):
        nm.ContactSet(model, spec)


def test_ball_drop_matches_opensim_forward(tmp_path: Path) -> None:
    """A sphere dropped on the plane with Hunt-Crossley dissipation and friction, sliding and
    spinning: neuromech's closed-loop run (no controller) against OpenSim's Manager."""
    osim = sphere_plane_osim().replace(
        '<ContactSphere name="s_smooth">', '<ContactSphere name="s_unused">'
    )
    osim = osim.replace(_smooth("smooth", "s_smooth", 3.0e6, 2.0), "")
    path = tmp_path / "drop.osim"
    path.write_text(osim)
    model = nm.Model(nm.read_osim(str(path)))
    names = list(model.coordinate_names)
    q0 = np.array([0.1, 0.0, 0.35, 0.2, -0.1, 0.3])
    u0 = np.array([1.0, 0.8, 0.0, 0.5, -0.5, 0.2])
    contact = nm.ContactSet(model, nm.read_contact_spec(model.spec))
    r = nm.simulate(
        model,
        None,
        duration=0.6,
        q0=q0,
        u0=u0,
        contact=contact,
        control_rate=500.0,
        accuracy=1e-10,
        absolute_tolerance=1e-12,
    )
    assert r.completed, r.message
    times = r.data.time.to_numpy()[::10]
    ref = run_forward_oracle(path, names, q0, u0, times, accuracy=1e-10)
    ours = r.data[names].to_numpy()[::10]
    # It bounced: the carrier came within contact and the ball hit the floor.
    depth = np.array(
        [contact.compute(model, q, np.zeros(6))["depth"] for q in r.data[names].to_numpy()]
    )
    assert (depth[:, 0] > 0).any()
    err = np.abs(ours - ref["q"]).max()
    print(f"ball drop: max |q - q_OpenSim| = {err:.2e} over {len(times)} times")
    assert err < 1e-7
