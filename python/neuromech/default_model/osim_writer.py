"""Writes the default model as an OpenSim 4.x ``.osim`` document (format 40600).

Bodies, CustomJoints (gait2392's coordinate names and axis conventions), markers, 92
Thelen2003Muscles (Thelen 2003) with PathPoints and, for the quadriceps, a MovingPathPoint that
follows the patella, and foot contact: five ContactSpheres per foot against a ContactHalfSpace floor
with one HuntCrossleyForce per foot (Hunt & Crossley 1975). Numbers are written with ``repr`` so
that they round-trip exactly.
"""

from __future__ import annotations

import math
from xml.sax.saxutils import escape

import numpy as np

from .knee import KNOTS as KNEE_KNOTS
from .knee import knee_translation
from .parameters import BODIES, DefaultModelParameters, read_table
from .strength import handsfield_forces

#: Coordinate ranges [deg or m] (construction: typical adult ranges of motion; the lumbar joint stands
#: for the thoraco-lumbar spine).
RANGES = {
    "pelvis_tilt": (-90.0, 90.0),
    "pelvis_list": (-90.0, 90.0),
    "pelvis_rotation": (-90.0, 90.0),
    "pelvis_tx": (-5.0, 5.0),
    "pelvis_ty": (-1.0, 2.0),
    "pelvis_tz": (-3.0, 3.0),
    "hip_flexion": (-30.0, 120.0),
    "hip_adduction": (-50.0, 30.0),
    "hip_rotation": (-40.0, 40.0),
    "knee_angle": (-120.0, 10.0),
    "ankle_angle": (-40.0, 30.0),
    "subtalar_angle": (-20.0, 20.0),
    "mtp_angle": (-30.0, 30.0),
    "lumbar_extension": (-90.0, 45.0),
    "lumbar_bending": (-45.0, 45.0),
    "lumbar_rotation": (-45.0, 45.0),
}

#: Thelen 2003 (J Biomech Eng 125:70) parameters shared by all muscles (OpenSim's defaults).
THELEN = {
    "max_contraction_velocity": 10.0,
    "FmaxTendonStrain": 0.04,
    "FmaxMuscleStrain": 0.6,
    "KshapeActive": 0.45,
    "KshapePassive": 5.0,
    "Af": 0.25,
    "Flen": 1.4,
    "activation_time_constant": 0.015,
    "deactivation_time_constant": 0.05,
    "minimum_activation": 0.01,
}

#: Hunt-Crossley contact parameters per foot (construction: soft plantar tissue against a rigid floor).
CONTACT = {
    "stiffness": 2.0e6,
    "dissipation": 1.0,
    "static_friction": 0.8,
    "dynamic_friction": 0.8,
    "viscous_friction": 0.5,
}


def _f(x: float) -> str:
    return repr(float(x))


def _v(a) -> str:
    return " ".join(_f(x) for x in a)


def _mirror_point(p: np.ndarray, side: str) -> np.ndarray:
    p = np.array(p, dtype=float)
    if side == "l":
        p[2] = -p[2]
    return p


def _mirror_axis(a: np.ndarray, side: str) -> np.ndarray:
    a = np.array(a, dtype=float)
    if (
        side == "l"
    ):  # a rotation axis is a pseudovector: mirror z -> -z maps (x, y, z) to (-x, -y, z)
        a[0], a[1] = -a[0], -a[1]
    return a


def _complement(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit axes completing a to a right-handed orthonormal basis (for the locked rotations)."""
    a = a / np.linalg.norm(a)
    e = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    b = np.cross(a, e)
    b /= np.linalg.norm(b)
    return b, np.cross(a, b)


def _coordinate(name: str, default: float = 0.0) -> str:
    lo, hi = RANGES[name.removesuffix("_r").removesuffix("_l")]
    if not name.startswith("pelvis_t"):
        lo, hi = math.radians(lo), math.radians(hi)
    return (
        f'<Coordinate name="{name}"><default_value>{_f(default)}</default_value>'
        f"<default_speed_value>0</default_speed_value><range>{_f(lo)} {_f(hi)}</range>"
        "<clamped>false</clamped><locked>false</locked></Coordinate>"
    )


def _axis(name: str, coord: str | None, axis, function: str | None = None) -> str:
    """A TransformAxis: identity of ``coord`` (or ``function``, an OpenSim function element named
    "function"), or the constant 0 without a coordinate."""
    fn = function or (
        '<LinearFunction name="function"><coefficients>1 0</coefficients></LinearFunction>'
        if coord
        else '<Constant name="function"><value>0</value></Constant>'
    )
    return (
        f'<TransformAxis name="{name}"><coordinates>{coord or ""}</coordinates>'
        f"<axis>{_v(axis)}</axis>{fn}</TransformAxis>"
    )


def _frame(name: str, parent: str, t) -> str:
    return (
        f'<PhysicalOffsetFrame name="{name}"><socket_parent>{parent}</socket_parent>'
        f"<translation>{_v(t)}</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame>"
    )


def _custom_joint(
    name, parent, child, t_parent, t_child, rotations, translations, defaults=None, functions=None
):
    """rotations/translations: lists of (coordinate or None, axis), three each; ``functions``:
    {axis name (e.g. "translation1"): OpenSim function element} replacing the identity."""
    defaults, functions = defaults or {}, functions or {}
    coords = list(dict.fromkeys(c for c, _ in rotations + translations if c))
    pf = "/ground" if parent == "ground" else f"/bodyset/{parent}"
    axes = "".join(
        _axis(f"rotation{i + 1}", c, a, functions.get(f"rotation{i + 1}"))
        for i, (c, a) in enumerate(rotations)
    )
    axes += "".join(
        _axis(f"translation{i + 1}", c, a, functions.get(f"translation{i + 1}"))
        for i, (c, a) in enumerate(translations)
    )
    return (
        f'<CustomJoint name="{name}"><socket_parent_frame>{parent}_offset</socket_parent_frame>'
        f"<socket_child_frame>{child}_offset</socket_child_frame>"
        f"<coordinates>{''.join(_coordinate(c, defaults.get(c, 0.0)) for c in coords)}</coordinates>"
        f"<frames>{_frame(parent + '_offset', pf, t_parent)}"
        f"{_frame(child + '_offset', '/bodyset/' + child, t_child)}</frames>"
        f"<SpatialTransform>{axes}</SpatialTransform></CustomJoint>"
    )


def _rotation_joint(name, parent, child, t_parent, t_child, coord, axis):
    b, c = _complement(axis)
    e = np.eye(3)
    return _custom_joint(
        name,
        parent,
        child,
        t_parent,
        t_child,
        [(coord, axis), (None, b), (None, c)],
        [(None, e[0]), (None, e[1]), (None, e[2])],
    )


def standing_pelvis_height(p: DefaultModelParameters) -> float:
    """Height of the pelvis origin (mid hip joint centres) above the floor with all joints at zero."""
    r = p.ref
    return float(
        -r["knee"][1] * p.scale["femur_r"][1]
        - r["ankle"][1] * p.scale["tibia_r"][1]
        + r["ankle_height"] * p.scale["calcn_r"][1]
    )


def _knee_joint(p: DefaultModelParameters, side: str) -> str:
    """The knee: rotation about the femur's z axis; with ``p.knee == "fourbar"`` plus the four-bar
    tibia translation in the femur frame (``knee.knee_translation``) as SimmSplines of the knee
    angle along x and y."""
    e = np.eye(3)
    coord = f"knee_angle_{side}"
    sc = p.scale[f"femur_{side}"]
    if p.knee == "hinge":
        return _rotation_joint(
            f"knee_{side}",
            f"femur_{side}",
            f"tibia_{side}",
            p.ref["knee"] * sc,
            np.zeros(3),
            coord,
            e[2],
        )
    t = knee_translation(KNEE_KNOTS, sc[:2])
    b, c = _complement(e[2])
    return _custom_joint(
        f"knee_{side}",
        f"femur_{side}",
        f"tibia_{side}",
        p.ref["knee"] * sc,
        np.zeros(3),
        [(coord, e[2]), (None, b), (None, c)],
        [(coord, e[0]), (coord, e[1]), (None, e[2])],
        functions={
            "translation1": _spline(KNEE_KNOTS, t[0], 'name="function"'),
            "translation2": _spline(KNEE_KNOTS, t[1], 'name="function"'),
        },
    )


def _joints(p: DefaultModelParameters) -> str:
    r, s = p.ref, p.scale
    e = np.eye(3)
    out = [
        _custom_joint(
            "ground_pelvis",
            "ground",
            "pelvis",
            np.zeros(3),
            np.zeros(3),
            [("pelvis_tilt", e[2]), ("pelvis_list", e[0]), ("pelvis_rotation", e[1])],
            [("pelvis_tx", e[0]), ("pelvis_ty", e[1]), ("pelvis_tz", e[2])],
            {"pelvis_ty": standing_pelvis_height(p)},
        )
    ]
    for side in ("r", "l"):
        sg = 1.0 if side == "r" else -1.0
        hip = _mirror_point(r["hip_r"], side) * s["pelvis"]
        out.append(
            _custom_joint(
                f"hip_{side}",
                "pelvis",
                f"femur_{side}",
                hip,
                np.zeros(3),
                [
                    (f"hip_flexion_{side}", e[2]),
                    (f"hip_adduction_{side}", sg * e[0]),
                    (f"hip_rotation_{side}", sg * e[1]),
                ],
                [(None, e[0]), (None, e[1]), (None, e[2])],
            )
        )
        out.append(_knee_joint(p, side))
        out.append(
            _rotation_joint(
                f"ankle_{side}",
                f"tibia_{side}",
                f"talus_{side}",
                r["ankle"] * s[f"tibia_{side}"],
                np.zeros(3),
                f"ankle_angle_{side}",
                _mirror_axis(r["ankle_axis"], side),
            )
        )
        out.append(
            _rotation_joint(
                f"subtalar_{side}",
                f"talus_{side}",
                f"calcn_{side}",
                _mirror_point(r["subtalar_in_talus"], side) * s[f"talus_{side}"],
                _mirror_point(r["subtalar_in_calcn"], side) * s[f"calcn_{side}"],
                f"subtalar_angle_{side}",
                _mirror_axis(r["subtalar_axis"], side),
            )
        )
        out.append(
            _rotation_joint(
                f"mtp_{side}",
                f"calcn_{side}",
                f"toes_{side}",
                _mirror_point(r["mtp_in_calcn"], side) * s[f"calcn_{side}"],
                np.zeros(3),
                f"mtp_angle_{side}",
                _mirror_axis(r["mtp_axis"], side),
            )
        )
    out.append(
        _custom_joint(
            "back",
            "pelvis",
            "torso",
            r["lumbar"] * s["pelvis"],
            np.zeros(3),
            [("lumbar_extension", e[2]), ("lumbar_bending", e[0]), ("lumbar_rotation", e[1])],
            [(None, e[0]), (None, e[1]), (None, e[2])],
        )
    )
    return "".join(out)


def _bodies(p: DefaultModelParameters) -> str:
    out = []
    for b in BODIES:
        com = p.body_com[b] * p.scale[b]
        inertia = p.inertia(b)
        out.append(
            f'<Body name="{b}"><mass>{_f(p.body_mass[b])}</mass><mass_center>{_v(com)}</mass_center>'
            f"<inertia>{_v(inertia)} 0 0 0</inertia></Body>"
        )
    return "".join(out)


def _body_of(base: str, side: str) -> str:
    return base if base in ("pelvis", "torso") else f"{base}_{side}"


def _markers(p: DefaultModelParameters) -> str:
    out = []
    for row in read_table("markers.csv"):
        loc = np.array([float(row[k]) for k in "xyz"])
        names = [(row["marker"], "r", loc)]
        if row["body"] not in ("pelvis", "torso"):
            names.append(("L." + row["marker"][2:], "l", _mirror_point(loc, "l")))
        for name, side, pt in names:
            body = _body_of(row["body"], side)
            out.append(
                f'<Marker name="{name}"><socket_parent_frame>/bodyset/{body}</socket_parent_frame>'
                f"<location>{_v(pt * p.scale[body])}</location><fixed>true</fixed></Marker>"
            )
    return "".join(out)


def patella_location(p: DefaultModelParameters, side: str, knee_angle: np.ndarray) -> np.ndarray:
    """The patella point in the tibia frame [m] at knee angles [rad] (rows x, y, z): on its path
    about the knee centre in the femur frame, moved into the tibia frame through the knee's rotation
    and (four-bar knee) translation."""
    knee_angle = np.asarray(knee_angle, dtype=float)
    sc = p.scale[f"femur_{side}"]
    r = p.patella_radius * sc[0]
    phi = p.patella_angle0 + p.patella_rate * knee_angle
    t = (
        knee_translation(knee_angle, sc[:2])
        if p.knee == "fourbar"
        else np.zeros((2, knee_angle.size))
    )
    # Femur frame, relative to the knee centre, minus the tibia's translation.
    x_f, y_f = r * np.cos(phi) - t[0], r * np.sin(phi) - t[1]
    c, s = np.cos(knee_angle), np.sin(knee_angle)
    return np.vstack([c * x_f + s * y_f, -s * x_f + c * y_f, np.zeros_like(knee_angle)])


def _spline(x, y, attrs: str = "") -> str:
    head = f"<SimmSpline {attrs}>" if attrs else "<SimmSpline>"
    return f"{head}<x>{_v(x)}</x><y>{_v(y)}</y></SimmSpline>"


def _path_points(p: DefaultModelParameters, muscle: str, rows: list[dict], side: str) -> str:
    out = []
    for row in rows:
        body = _body_of(row["body"], side)
        pname = f"{muscle}-P{row['point']}"
        if row["type"] == "patella":
            coord = f"/jointset/knee_{side}/knee_angle_{side}"
            knots = np.linspace(math.radians(-125.0), math.radians(15.0), 29)
            loc = patella_location(p, side, knots)
            out.append(
                f'<MovingPathPoint name="{pname}"><socket_parent_frame>/bodyset/{body}</socket_parent_frame>'
                f"<socket_x_coordinate>{coord}</socket_x_coordinate>"
                f"<socket_y_coordinate>{coord}</socket_y_coordinate>"
                f"<socket_z_coordinate>{coord}</socket_z_coordinate>"
                f"<x_location>{_spline(knots, loc[0])}</x_location>"
                f"<y_location>{_spline(knots, loc[1])}</y_location>"
                f"<z_location>{_spline(knots[[0, -1]], [0.0, 0.0])}</z_location></MovingPathPoint>"
            )
        else:
            loc = _mirror_point(np.array([float(row[k]) for k in "xyz"]), side) * p.scale[body]
            out.append(
                f'<PathPoint name="{pname}"><socket_parent_frame>/bodyset/{body}</socket_parent_frame>'
                f"<location>{_v(loc)}</location></PathPoint>"
            )
    return "".join(out)


def muscle_table(p: DefaultModelParameters) -> dict[str, dict[str, float]]:
    """Muscle name (with side) -> Thelen2003Muscle properties, after scaling and overrides.

    Optimal fiber and tendon slack lengths scale with stature; the maximal isometric force is
    Delp 1990's, or with ``p.strength == "handsfield2014"`` sigma V / l0 for the muscles that
    :func:`neuromech.default_model.strength.handsfield_forces` covers."""
    from .parameters import _dimensions

    ls = p.height / _dimensions()["muscle_table_stature"]
    rows = read_table("muscles_delp1990.csv")
    f0 = {r["muscle"]: float(r["max_isometric_force"]) for r in rows}
    l0 = {r["muscle"]: float(r["optimal_fiber_length_cm"]) / 100.0 * ls for r in rows}
    if p.strength == "handsfield2014":
        delp = {m: {"max_isometric_force": f0[m], "optimal_fiber_length": l0[m]} for m in f0}
        f0.update(handsfield_forces(p.height, p.mass, p.specific_tension, delp))
    out = {}
    for row in rows:
        for side in ("r", "l"):
            name = f"{row['muscle']}_{side}"
            props = {
                "max_isometric_force": f0[row["muscle"]],
                "optimal_fiber_length": l0[row["muscle"]],
                "tendon_slack_length": float(row["tendon_slack_length_cm"]) / 100.0 * ls,
                "pennation_angle_at_optimal": math.radians(float(row["pennation_deg"])),
            }
            props.update(p.muscle_overrides.get(name, {}))
            out[name] = props
    return out


def _muscles(p: DefaultModelParameters) -> str:
    paths: dict[str, list[dict]] = {}
    for row in read_table("muscle_paths.csv"):
        paths.setdefault(row["muscle"], []).append(row)
    table = muscle_table(p)
    order = [r["muscle"] for r in read_table("muscles_delp1990.csv")]
    legs = [m for m in order if paths[m][0]["body"] != "torso" and paths[m][-1]["body"] != "torso"]
    trunk = [m for m in order if m not in legs]
    names = [(m, s) for s in ("r", "l") for m in legs] + [(m, s) for m in trunk for s in ("r", "l")]
    out = []
    for m, side in names:
        name = f"{m}_{side}"
        props = {**table[name], **THELEN}
        body = "".join(f"<{k}>{_f(v)}</{k}>" for k, v in props.items())
        out.append(
            f'<Thelen2003Muscle name="{name}"><appliesForce>true</appliesForce>'
            f'<GeometryPath name="path"><PathPointSet><objects>'
            f"{_path_points(p, name, paths[m], side)}</objects></PathPointSet>"
            "<PathWrapSet><objects></objects></PathWrapSet></GeometryPath>"
            f"<optimal_force>1</optimal_force>{body}</Thelen2003Muscle>"
        )
    return "".join(out)


def contact_spheres(p: DefaultModelParameters) -> list[tuple[str, str, np.ndarray, float]]:
    """(name, body, centre in the body frame [m], radius [m]) of the ten foot contact spheres.

    Placed from the foot length Lf and width Wf (construction): heel at 0.12 Lf from the heel, lateral
    midfoot at 0.45 Lf, fifth and first metatarsal heads at 0.66 Lf and 0.72 Lf, hallux at 0.88 Lf,
    each sphere touching the floor in the neutral pose.
    """
    r = p.ref
    out = []
    for side in ("r", "l"):
        sc = p.scale[f"calcn_{side}"]
        lf = r["foot_length"] * sc[0]
        wf = r["foot_width"] * sc[2]
        rh = r["contact_heel_radius"] * sc[0]
        rf = r["contact_front_radius"] * sc[0]
        mtp = _mirror_point(r["mtp_in_calcn"], side) * sc
        sg = 1.0 if side == "r" else -1.0
        calcn = [
            ("heel", np.array([0.12 * lf, rh, 0.0]), rh),
            ("midfoot_lat", np.array([0.45 * lf, rf, sg * 0.30 * wf]), rf),
            ("met5", np.array([0.66 * lf, rf, sg * 0.35 * wf]), rf),
            ("met1", np.array([0.72 * lf, rf, -sg * 0.30 * wf]), rf),
        ]
        for n, c, rad in calcn:
            out.append((f"{n}_{side}", f"calcn_{side}", c, rad))
        hallux = np.array([0.88 * lf, rf, -sg * 0.25 * wf]) - mtp
        out.append((f"hallux_{side}", f"toes_{side}", hallux, rf))
    return out


def _contact(p: DefaultModelParameters) -> tuple[str, str]:
    geom = [
        '<ContactHalfSpace name="floor"><socket_frame>/ground</socket_frame><location>0 0 0</location>'
        f"<orientation>0 0 {_f(-math.pi / 2)}</orientation></ContactHalfSpace>"
    ]
    by_side: dict[str, list[str]] = {"r": [], "l": []}
    for name, body, c, rad in contact_spheres(p):
        geom.append(
            f'<ContactSphere name="{name}"><socket_frame>/bodyset/{body}</socket_frame>'
            f"<location>{_v(c)}</location><orientation>0 0 0</orientation>"
            f"<radius>{_f(rad)}</radius></ContactSphere>"
        )
        by_side[name[-1]].append(name)
    forces = []
    for side, spheres in by_side.items():
        params = "".join(f"<{k}>{_f(v)}</{k}>" for k, v in CONTACT.items())
        forces.append(
            f'<HuntCrossleyForce name="foot_contact_{side}"><HuntCrossleyForce::ContactParametersSet '
            f'name="contact_parameters"><objects><HuntCrossleyForce::ContactParameters>'
            f"<geometry>floor {' '.join(spheres)}</geometry>{params}"
            f"</HuntCrossleyForce::ContactParameters></objects></HuntCrossleyForce::ContactParametersSet>"
            f"<transition_velocity>0.2</transition_velocity></HuntCrossleyForce>"
        )
    return "".join(geom), "".join(forces)


def osim_text(p: DefaultModelParameters, name: str = "neuromech_default") -> str:
    """The model as an OpenSim 4.x document (format 40600)."""
    geom, contact_forces = _contact(p)
    table = {
        "deleva1996": "de Leva 1996",
        "dumas2007": "Dumas et al. 2007 males",
        "dumas2007_female": "Dumas et al. 2007 females",
    }.get(p.segment_table, p.segment_table)
    note = (
        f"neuromech default model for stature {p.height:g} m, mass {p.mass:g} kg; built from "
        f"data/default_model ({table}, Delp et al. 1990, Winter 2009, Bell et al. 1990, Inman 1976)"
    )
    return (
        '<?xml version="1.0" encoding="UTF-8" ?>\n<OpenSimDocument Version="40600">\n'
        f'<Model name="{escape(name)}"><credits>{escape(note)}</credits>'
        "<gravity>0 -9.8066499999999994 0</gravity>"
        '<Ground name="ground"/>'
        f"<BodySet><objects>{_bodies(p)}</objects></BodySet>"
        f"<JointSet><objects>{_joints(p)}</objects></JointSet>"
        f"<ForceSet><objects>{_muscles(p)}{contact_forces}</objects></ForceSet>"
        f"<MarkerSet><objects>{_markers(p)}</objects></MarkerSet>"
        f"<ContactGeometrySet><objects>{geom}</objects></ContactGeometrySet>"
        "</Model>\n</OpenSimDocument>\n"
    )
