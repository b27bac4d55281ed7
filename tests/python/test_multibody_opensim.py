"""Kinematics and dynamics of every reference model against OpenSim (PyPI ``opensim`` 4.6).

For each model, >= 50 seeded random poses, speeds and accelerations within the coordinate ranges
(clipped to +-pi rad and +-1 m) are evaluated by neuromech in this process and by OpenSim in one
batched subprocess (``opensim_oracle.run_oracle``; the two Simbody builds must not share a
process). Compared by name: coordinate and body names and order, marker positions, body origins,
system mass center, mass matrix, b + g and inverse dynamics. The 19-DoF gait2392 (hip rotation and
mtp locked) is compared with the full OpenSim model at those coordinates' defaults, and a synthetic
model written here covers the joint types and frame features that no reference model has.

Set ``NEUROMECH_ERROR_TABLE=path.md`` to write the measured maximum errors as a table.
"""

from __future__ import annotations

import importlib.util
import os
import sys
import zlib
from pathlib import Path

import numpy as np
import pytest
from opensim_oracle import run_oracle

import neuromech as nm

pytestmark = pytest.mark.opensim

MODELS = [
    "gait2392/gait2392_thelen2003muscle.osim",
    "gait2392/subject01_simbody.osim",
    "gait2392/subject01_simbody_adjusted.osim",
    "gait10dof18musc/subject01.osim",
    "arm26/arm26.osim",
    "arm26/arm26_v40000.osim",
    "gait2d/2D_gait.osim",
    "legacy/gait10dof18musc_subject01_v30000.osim",
]
LOCK = ["hip_rotation_r", "hip_rotation_l", "mtp_angle_r", "mtp_angle_l"]
LOCKED_MODELS = ["gait2392/gait2392_thelen2003muscle.osim", "gait2392/subject01_simbody.osim"]

NPOSE = 50
POS_TOL = 1e-9  # m: markers, body origins, mass center
M_TOL = 1e-9  # relative, Frobenius
FORCE_TOL = 1e-8  # relative, 2-norm per pose: b + g and inverse dynamics

# Max errors measured, by (model, quantity), for the optional table.
ERRORS: dict[tuple[str, str], float] = {}


def _sample(model: nm.Model, seed_text: str, npose: int = NPOSE):
    """Seeded random q, u, udot [npose x nu] within the (clipped) coordinate ranges."""
    rng = np.random.default_rng(zlib.crc32(seed_text.encode()))
    rot = np.asarray(model.coordinate_is_rotational, dtype=bool)
    limit = np.where(rot, np.pi, 1.0)
    lo = np.maximum(np.asarray(model.range_min), -limit)
    hi = np.minimum(np.asarray(model.range_max), limit)
    bad = lo > hi  # a range entirely outside the clip: sample near the default instead
    d = np.asarray(model.default_q)
    lo = np.where(bad, d - 0.1, lo)
    hi = np.where(bad, d + 0.1, hi)
    q = lo + (hi - lo) * rng.random((npose, model.nq))
    u = rng.uniform(-3.0, 3.0, (npose, model.nu))
    udot = rng.uniform(-20.0, 20.0, (npose, model.nu))
    return q, u, udot


# ---------------------------------------------------------------------------------------------
# A synthetic 4.x model with every joint type the reader supports and the features no reference
# model has: Free and Ball joints (Euler angles; Simbody keeps an unused q slot), Gimbal,
# Universal, Slider, a reversed PinJoint, offset frames with orientations on both sides, markers
# on joint-owned offset frames, a CustomJoint with an oblique axis, a spline, a polynomial and
# coordinates listed out of transform order, full inertias and an oblique gravity.


def _offset_frame(name: str, parent: str, t: str, o: str) -> str:
    return (
        f'<PhysicalOffsetFrame name="{name}"><socket_parent>{parent}</socket_parent>'
        f"<translation>{t}</translation><orientation>{o}</orientation></PhysicalOffsetFrame>"
    )


def _joint(kind, name, parent, child, pt, po, ct, co, coords, extra=""):
    pp = "/ground" if parent == "ground" else f"/bodyset/{parent}"
    cs = "".join(
        f'<Coordinate name="{n}"><default_value>0</default_value><range>{r}</range></Coordinate>'
        for n, r in coords
    )
    return (
        f'<{kind} name="{name}"><socket_parent_frame>{name}_p</socket_parent_frame>'
        f"<socket_child_frame>{name}_c</socket_child_frame><coordinates>{cs}</coordinates>{extra}"
        f"<frames>{_offset_frame(name + '_p', pp, pt, po)}"
        f"{_offset_frame(name + '_c', '/bodyset/' + child, ct, co)}</frames></{kind}>"
    )


def _synthetic_osim() -> str:
    rot, tra = "-3.14159 3.14159", "-1 1"
    bodies = "".join(
        f'<Body name="b{i}"><mass>{1 + 0.37 * i}</mass>'
        f"<mass_center>{0.01 * i} {-0.05 - 0.01 * i} {0.02 - 0.003 * i}</mass_center>"
        f"<inertia>{0.10 + 0.01 * i} {0.12 + 0.005 * i} {0.08 + 0.007 * i} 0.01 -0.005 "
        f"{0.002 * i}</inertia></Body>"
        for i in range(1, 11)
    )

    def axis(name, coord, ax, fn):
        return (
            f'<TransformAxis name="{name}"><coordinates>{coord}</coordinates><axis>{ax}</axis>'
            f"{fn}</TransformAxis>"
        )

    lin = '<LinearFunction name="function"><coefficients>{}</coefficients></LinearFunction>'
    const = '<Constant name="function"><value>{}</value></Constant>'
    custom = (
        "<SpatialTransform>"
        + axis("rotation1", "cust_a", "0.3 0.4 0.866", lin.format("1 0"))
        + axis("rotation2", "cust_b", "1 0 0", lin.format("0.8 0.1"))
        + axis("rotation3", "", "0 1 0", const.format("0.2"))
        + axis(
            "translation1",
            "cust_a",
            "1 0 0",
            '<SimmSpline name="function"><x>-3.2 -1 0 1 3.2</x>'
            "<y>0.01 0.02 0 -0.01 0.03</y></SimmSpline>",
        )
        + axis("translation2", "", "0 1 0", const.format("-0.3"))
        + axis(
            "translation3",
            "cust_b",
            "0 0 1",
            '<PolynomialFunction name="function"><coefficients>0.01 -0.02 0.03</coefficients>'
            "</PolynomialFunction>",
        )
        + "</SpatialTransform>"
    )
    r3 = lambda p: [(p + a, rot) for a in ("x", "y", "z")]  # noqa: E731
    joints = "".join(
        [
            _joint("FreeJoint", "free", "ground", "b1", "0.1 0.9 -0.2", "0.3 -0.2 0.5",
                   "0.02 0.05 -0.01", "-0.1 0.2 0.05",
                   r3("free_r") + [("free_tx", tra), ("free_ty", tra), ("free_tz", tra)]),
            _joint("BallJoint", "ball", "b1", "b2", "0 -0.2 0.1", "0.1 0.2 -0.3", "0 0.1 0",
                   "0.4 0 0.1", r3("ball_r")),
            _joint("GimbalJoint", "gimbal", "b2", "b3", "0.05 -0.3 0", "-0.2 0.1 0.3",
                   "0.01 0.12 -0.02", "0 -0.3 0.2", r3("gim_")),
            _joint("UniversalJoint", "universal", "b3", "b4", "0 -0.25 0.05", "0.5 0 0",
                   "0 0.1 0", "0 0.2 -0.1", [("uni_x", rot), ("uni_y", rot)]),
            _joint("PinJoint", "pin", "b4", "b5", "0.03 -0.2 0", "0 0.3 0.7", "0 0.08 0.01",
                   "0.2 0 0", [("pin_z", rot)]),
            _joint("SliderJoint", "slider", "b5", "b6", "0 -0.1 0.02", "0.1 0.6 -0.2",
                   "0.01 0 0", "0 0 0.4", [("slide_x", tra)]),
            _joint("PlanarJoint", "planar", "b1", "b7", "0.1 0.1 0.1", "0.2 -0.1 0",
                   "0 -0.05 0", "0 0 0.3", [("pl_rz", rot), ("pl_tx", tra), ("pl_ty", tra)]),
            _joint("WeldJoint", "weld", "b7", "b8", "0 -0.2 0", "0.3 0.2 0.1", "0.05 0.05 0",
                   "-0.2 0 0.1", []),
            _joint("CustomJoint", "custom", "b1", "b9", "-0.1 0.05 0.2", "0 0 0.2", "0 0.1 0",
                   "0.1 0 0", [("cust_b", rot), ("cust_a", rot)], custom),
            # Reversed: b10, the joint's parent in the file, hangs below b5.
            _joint("PinJoint", "rev_pin", "b10", "b5", "0.02 0.15 0", "0.1 0 0.2",
                   "0 -0.12 0.03", "0 0.2 0", [("rev_z", rot)]),
        ]
    )  # fmt: skip
    markers = "".join(
        f'<Marker name="m_{n}"><socket_parent_frame>{f}</socket_parent_frame>'
        f"<location>{loc}</location></Marker>"
        for n, f, loc in [
            ("b2", "/bodyset/b2", "0.1 -0.2 0.05"),
            ("ball_c", "/jointset/ball/ball_c", "0.03 0.04 -0.05"),
            ("gimbal_p", "/jointset/gimbal/gimbal_p", "-0.02 0.01 0.07"),
            ("b6", "/bodyset/b6", "0 0.1 0"),
            ("weld_c", "/jointset/weld/weld_c", "0.05 -0.1 0.02"),
            ("b9", "/bodyset/b9", "0.02 0.02 0.02"),
            ("b10", "/bodyset/b10", "0.01 -0.03 0.04"),
            ("ground", "/ground", "0.5 0 0.5"),
        ]
    )
    return (
        '<?xml version="1.0" encoding="UTF-8" ?>\n<OpenSimDocument Version="40000">'
        '<Model name="all_joints"><gravity>0.3 -9.7 0.1</gravity><Ground name="ground"/>'
        f"<BodySet><objects>{bodies}</objects></BodySet>"
        f"<JointSet><objects>{joints}</objects></JointSet>"
        f"<MarkerSet><objects>{markers}</objects></MarkerSet></Model></OpenSimDocument>\n"
    )


def _neuromech(model: nm.Model, q, u, udot) -> dict[str, np.ndarray]:
    npose = q.shape[0]
    bodies = model.body_names[1:]
    out = {
        "markers": np.zeros((npose, len(model.marker_names), 3)),
        "body_origins": np.zeros((npose, len(bodies), 3)),
        "com": np.zeros((npose, 3)),
        "M": np.zeros((npose, model.nu, model.nu)),
        "bias_gravity": np.zeros((npose, model.nu)),
        "tau": np.zeros((npose, model.nu)),
    }
    for k in range(npose):
        out["markers"][k] = model.marker_positions(q[k])
        for i, b in enumerate(bodies):
            out["body_origins"][k, i] = model.body_transform(q[k], b)[:3, 3]
        out["com"][k] = model.center_of_mass(q[k])
        out["M"][k] = model.mass_matrix(q[k])
        out["bias_gravity"][k] = model.bias(q[k], u[k]) + model.gravity_force(q[k])
        out["tau"][k] = model.inverse_dynamics(q[k], u[k], udot[k])
    return out


class Comparison:
    """neuromech and OpenSim results for one model at the same poses."""

    def __init__(self, label: str, path: Path, lock: list[str] | None = None):
        self.label = label
        self.model = nm.load_model(path, lock=lock or [])
        self.q, self.u, self.udot = _sample(self.model, label)
        self.ours = _neuromech(self.model, self.q, self.u, self.udot)
        self.theirs = run_oracle(
            {
                "model": str(path),
                "coordinates": list(self.model.coordinate_names),
                "q": self.q,
                "u": self.u,
                "udot": self.udot,
            }
        )

    def record(self, quantity: str, err: float) -> float:
        ERRORS[(self.label, quantity)] = float(err)
        return float(err)


@pytest.fixture(scope="module", autouse=True)
def _opensim_installed() -> None:
    """The oracle needs the PyPI opensim package (found without importing it here)."""
    if importlib.util.find_spec("opensim") is None:
        msg = "the opensim package is not installed (pip install opensim==4.6)"
        if os.environ.get("CI"):
            pytest.fail(msg)
        pytest.skip(msg)


def _model_path(opensim_data: Path, rel: str) -> Path:
    p = opensim_data / rel
    if not p.is_file():
        pytest.fail(f"reference model missing: {p}")
    return p


@pytest.fixture(scope="module", params=MODELS, ids=[Path(m).stem for m in MODELS])
def cmp(request: pytest.FixtureRequest, opensim_data: Path) -> Comparison:
    return Comparison(Path(request.param).stem, _model_path(opensim_data, request.param))


@pytest.fixture(scope="module")
def cmp_synthetic(tmp_path_factory: pytest.TempPathFactory) -> Comparison:
    path = tmp_path_factory.mktemp("synthetic") / "all_joints.osim"
    path.write_text(_synthetic_osim())
    return Comparison("all_joints (synthetic)", path)


@pytest.fixture(scope="module", params=LOCKED_MODELS, ids=[Path(m).stem for m in LOCKED_MODELS])
def cmp_locked(request: pytest.FixtureRequest, opensim_data: Path) -> Comparison:
    return Comparison(
        Path(request.param).stem + " (19 DoF)", _model_path(opensim_data, request.param), LOCK
    )


@pytest.fixture(scope="module", autouse=True)
def _error_table():
    yield
    path = os.environ.get("NEUROMECH_ERROR_TABLE")
    if not path or not ERRORS:
        return
    models = list(dict.fromkeys(m for m, _ in ERRORS))
    quantities = list(dict.fromkeys(q for _, q in ERRORS))
    lines = ["| model | " + " | ".join(quantities) + " |", "|---" * (len(quantities) + 1) + "|"]
    for m in models:
        cells = [f"{ERRORS[(m, q)]:.1e}" if (m, q) in ERRORS else "-" for q in quantities]
        lines.append(f"| {m} | " + " | ".join(cells) + " |")
    Path(path).write_text("\n".join(lines) + "\n")


# ---------------------------------------------------------------------------------------------
# Checks shared by the full and the locked models.


def _by_name(ours_names, theirs_names, what: str) -> np.ndarray:
    """Index into OpenSim's arrays for each of our names (asserting equal name sets)."""
    ours_names, theirs_names = list(ours_names), [str(n) for n in theirs_names]
    assert set(ours_names) == set(theirs_names), (
        f"{what} differ: only neuromech {sorted(set(ours_names) - set(theirs_names))}, "
        f"only OpenSim {sorted(set(theirs_names) - set(ours_names))}"
    )
    assert len(ours_names) == len(theirs_names), f"{what}: duplicate names"
    pos = {n: i for i, n in enumerate(theirs_names)}
    return np.array([pos[n] for n in ours_names], dtype=int)


def _check_markers(c: Comparison) -> None:
    idx = _by_name(c.model.marker_names, c.theirs["marker_names"], "marker names")
    if len(idx) == 0:
        c.record("markers [m]", 0.0)
        return
    diff = np.abs(c.ours["markers"] - c.theirs["markers"][:, idx, :])
    err = c.record("markers [m]", diff.max())
    k, i, _ = np.unravel_index(np.argmax(diff), diff.shape)
    assert err <= POS_TOL, (
        f"{c.label}: marker positions differ by up to {err:.3e} m "
        f"(marker '{c.model.marker_names[i]}', pose {k}); tolerance {POS_TOL:g} m"
    )


def _check_bodies(c: Comparison) -> None:
    ours = list(c.model.body_names[1:])
    idx = _by_name(ours, c.theirs["body_names"], "body names")
    diff = np.abs(c.ours["body_origins"] - c.theirs["body_origins"][:, idx, :])
    err = c.record("body origins [m]", diff.max())
    k, i, _ = np.unravel_index(np.argmax(diff), diff.shape)
    assert err <= POS_TOL, (
        f"{c.label}: body origins differ by up to {err:.3e} m (body '{ours[i]}', pose {k}); "
        f"tolerance {POS_TOL:g} m"
    )


def _check_com(c: Comparison) -> None:
    err = c.record("mass center [m]", np.abs(c.ours["com"] - c.theirs["com"]).max())
    assert err <= POS_TOL, f"{c.label}: mass center differs by up to {err:.3e} m"


def _rel(a: np.ndarray, b: np.ndarray, axes) -> np.ndarray:
    return np.linalg.norm(a - b, axis=axes) / np.maximum(np.linalg.norm(b, axis=axes), 1e-300)


def _check_mass_matrix(c: Comparison) -> None:
    rel = _rel(c.ours["M"], c.theirs["M"], (1, 2))
    err = c.record("M (rel)", rel.max())
    k = int(np.argmax(rel))
    d = np.abs(c.ours["M"][k] - c.theirs["M"][k])
    i, j = np.unravel_index(np.argmax(d), d.shape)
    names = c.model.coordinate_names
    assert err <= M_TOL, (
        f"{c.label}: mass matrix relative error {err:.3e} (pose {k}, largest at "
        f"[{names[i]}, {names[j]}]); tolerance {M_TOL:g}"
    )


def _check_force(c: Comparison, key: str, label: str) -> None:
    rel = _rel(c.ours[key], c.theirs[key], 1)
    err = c.record(label, rel.max())
    k = int(np.argmax(rel))
    i = int(np.argmax(np.abs(c.ours[key][k] - c.theirs[key][k])))
    assert err <= FORCE_TOL, (
        f"{c.label}: {label} error {err:.3e} (pose {k}, largest at "
        f"'{c.model.coordinate_names[i]}'); tolerance {FORCE_TOL:g}"
    )


# ---------------------------------------------------------------------------------------------
# Full models.


def test_opensim_stays_out_of_this_process(cmp: Comparison) -> None:
    # Its bundled Simbody 3.9 must not interpose on the Simbody 3.7 that neuromech._core links.
    assert "opensim" not in sys.modules


def test_coordinates_match(cmp: Comparison) -> None:
    ours = list(cmp.model.coordinate_names)
    theirs = [str(n) for n in cmp.theirs["coordinate_names"]]
    assert set(ours) == set(theirs), (
        f"only neuromech {sorted(set(ours) - set(theirs))}, "
        f"only OpenSim {sorted(set(theirs) - set(ours))}"
    )
    assert len(ours) == len(theirs) == cmp.model.nq
    assert ours == theirs, f"coordinate order differs:\n neuromech {ours}\n OpenSim   {theirs}"


def test_bodies_match(cmp: Comparison) -> None:
    ours = list(cmp.model.body_names)
    assert ours[0] == "ground"
    theirs = [str(n) for n in cmp.theirs["body_names"]]
    assert sorted(ours[1:]) == sorted(theirs)
    assert len(ours) - 1 == len(theirs)


def test_marker_positions(cmp: Comparison) -> None:
    _check_markers(cmp)


def test_body_origins(cmp: Comparison) -> None:
    _check_bodies(cmp)


def test_mass_center(cmp: Comparison) -> None:
    _check_com(cmp)


def test_mass_matrix(cmp: Comparison) -> None:
    _check_mass_matrix(cmp)


def test_bias_plus_gravity(cmp: Comparison) -> None:
    _check_force(cmp, "bias_gravity", "b+g (rel)")


def test_inverse_dynamics(cmp: Comparison) -> None:
    _check_force(cmp, "tau", "ID tau (rel)")


# ---------------------------------------------------------------------------------------------
# 19-DoF gait2392: hip rotation and mtp locked at their defaults (0). The locked joints keep their
# mass, so every quantity restricted to the free coordinates equals OpenSim's with the locked
# coordinates at rest at 0.


def test_locked_coordinates_removed(cmp_locked: Comparison) -> None:
    names = list(cmp_locked.model.coordinate_names)
    assert cmp_locked.model.nq == 19
    assert not set(LOCK) & set(names)
    full = [str(n) for n in cmp_locked.theirs["coordinate_names"]]
    assert [n for n in full if n not in LOCK] == names


def test_locked_kinematics(cmp_locked: Comparison) -> None:
    _check_markers(cmp_locked)
    _check_bodies(cmp_locked)
    _check_com(cmp_locked)


def test_locked_mass_matrix(cmp_locked: Comparison) -> None:
    _check_mass_matrix(cmp_locked)


def test_locked_dynamics(cmp_locked: Comparison) -> None:
    _check_force(cmp_locked, "bias_gravity", "b+g (rel)")
    _check_force(cmp_locked, "tau", "ID tau (rel)")


# ---------------------------------------------------------------------------------------------
# The synthetic all-joints model.


def test_synthetic_structure(cmp_synthetic: Comparison) -> None:
    test_coordinates_match(cmp_synthetic)
    test_bodies_match(cmp_synthetic)
    assert cmp_synthetic.model.nq == cmp_synthetic.model.nu == 22


def test_synthetic_kinematics(cmp_synthetic: Comparison) -> None:
    _check_markers(cmp_synthetic)
    _check_bodies(cmp_synthetic)
    _check_com(cmp_synthetic)


def test_synthetic_dynamics(cmp_synthetic: Comparison) -> None:
    _check_mass_matrix(cmp_synthetic)
    _check_force(cmp_synthetic, "bias_gravity", "b+g (rel)")
    _check_force(cmp_synthetic, "tau", "ID tau (rel)")
