"""Muscle-path lengths, lengthening speeds and moment arms against OpenSim (PyPI ``opensim`` 4.6).

Every force element with a GeometryPath is compared by name with OpenSim's GeometryPath:
``getLength``, ``getLengtheningSpeed`` and ``computeMomentArm`` (OpenSim's MomentArmSolver), at 50
seeded random poses and speeds within the coordinate ranges, evaluated by OpenSim in a subprocess
(``path_oracle.run_path_oracle``; the two Simbody builds must not share a process). The number of
points of the current (wrapped) path is compared too.

* arm26, both files (format 30000 and 40000): 6 Thelen muscles over WrapCylinder and WrapEllipsoid
  (hybrid), quadrants, a PathWrap range, up to three wraps on one path.
* Variants of arm26 written here: the ellipsoids replaced by WrapSpheres (constrained and not), the
  ellipsoid methods midpoint and axial, other quadrants, an inactive wrap object.
* Regression, no wrapping: gait2392, gait10dof18musc, 2D_gait (muscles under <components>).
* Bad inputs: a PathWrap naming a missing wrap object, unsupported wrap object types.

Set ``NEUROMECH_ERROR_TABLE=path.md`` to append the measured maximum errors as a table.
"""

from __future__ import annotations

import os
import re
import zlib
from pathlib import Path

import numpy as np
import pytest
from path_oracle import run_path_oracle

import neuromech as nm
from neuromech import _core

pytestmark = pytest.mark.opensim

NPOSE = 50
LENGTH_TOL = 1e-9  # m
SPEED_TOL = 1e-9  # m/s
MOMENT_ARM_TOL = 1e-7  # m (or dimensionless for translational coordinates)

ARM26 = ["arm26/arm26.osim", "arm26/arm26_v40000.osim"]
REGRESSION = [
    "gait2392/gait2392_thelen2003muscle.osim",
    "gait10dof18musc/subject01.osim",
    "gait2d/2D_gait.osim",
]

# Max errors measured, by (model, quantity), for the optional table.
ERRORS: dict[tuple[str, str], float] = {}


def _sample(model: nm.Model, seed_text: str, npose: int = NPOSE):
    """Seeded random q (uniform in the coordinate ranges, clipped to +-pi rad and +-1 m) and u."""
    rng = np.random.default_rng(zlib.crc32(seed_text.encode()))
    rot = np.asarray(model.coordinate_is_rotational, dtype=bool)
    limit = np.where(rot, np.pi, 1.0)
    lo = np.maximum(np.asarray(model.range_min), -limit)
    hi = np.minimum(np.asarray(model.range_max), limit)
    bad = lo > hi
    d = np.asarray(model.default_q)
    lo, hi = np.where(bad, d - 0.1, lo), np.where(bad, d + 0.1, hi)
    q = lo + (hi - lo) * rng.random((npose, model.nq))
    u = rng.uniform(-3.0, 3.0, (npose, model.nu))
    return q, u


def _compare(path: Path, label: str) -> dict[str, float]:
    """Compares every path of the model at NPOSE poses; returns the max errors."""
    model = nm.load_model(str(path))
    paths = _core.PathSet(model)
    q, u = _sample(model, label)
    length = np.array([paths.lengths(model, qq) for qq in q])
    speed = np.array([paths.speeds(model, qq, uu) for qq, uu in zip(q, u)])
    moment = np.array([paths.moment_arms(model, qq) for qq in q])
    points = np.array(
        [[len(paths.active_points(model, qq, i)) for i in range(len(paths))] for qq in q]
    )

    ref = run_path_oracle(
        {"model": str(path), "coordinates": list(model.coordinate_names), "q": q, "u": u}
    )
    names = list(paths.names)
    ref_names = [str(n) for n in ref["path_names"]]
    assert sorted(names) == sorted(ref_names), "the paths differ from OpenSim's"
    idx = [ref_names.index(n) for n in names]
    errors = {
        "length": float(np.abs(length - ref["length"][:, idx]).max()),
        "speed": float(np.abs(speed - ref["speed"][:, idx]).max()),
        "moment arm": float(np.abs(moment - ref["moment_arm"][:, idx]).max()),
    }
    for k, v in errors.items():
        ERRORS[(label, k)] = v
    bad_points = [
        (names[i], int(k)) for k, i in zip(*np.nonzero(points != ref["num_points"][:, idx]))
    ]
    assert not bad_points, (
        f"{label}: current-path sizes differ from OpenSim's at (muscle, pose) {bad_points[:5]}"
    )

    def worst(a: np.ndarray, b: np.ndarray) -> str:
        e = np.abs(a - b).reshape(a.shape[0], a.shape[1], -1).max(axis=2)
        k, i = np.unravel_index(int(np.argmax(e)), e.shape)
        return f"{names[i]} at pose {k} (q = {q[k].round(4).tolist()})"

    assert errors["length"] < LENGTH_TOL, (
        f"{label}: length error {errors['length']:.3g} m, worst {worst(length, ref['length'][:, idx])}"
    )
    assert errors["speed"] < SPEED_TOL, (
        f"{label}: speed error {errors['speed']:.3g} m/s, worst {worst(speed, ref['speed'][:, idx])}"
    )
    assert errors["moment arm"] < MOMENT_ARM_TOL, (
        f"{label}: moment-arm error {errors['moment arm']:.3g}, worst "
        f"{worst(moment, ref['moment_arm'][:, idx])}"
    )
    return errors


@pytest.mark.parametrize("rel", ARM26)
def test_arm26_wrapping_matches_opensim(opensim_data: Path, rel: str) -> None:
    path = opensim_data / rel
    model = nm.load_model(str(path))
    paths = _core.PathSet(model)
    assert len(paths) == 6
    _compare(path, rel)
    # The poses exercise every wrap: each wrapping muscle has more points somewhere.
    q, _ = _sample(model, rel)
    base = {"TRIlong": 5, "TRIlat": 5, "TRImed": 5, "BIClong": 9, "BRA": 2}
    for name, n in base.items():
        i = list(paths.names).index(name)
        sizes = {len(paths.active_points(model, qq, i)) for qq in q}
        assert max(sizes) > n, f"{name} never wraps in the sampled poses"


# ---------------------------------------------------------------------------------------------
# Variants of arm26 for the shapes, methods and quadrants the reference model lacks.


def _ellipsoid_to_sphere(text: str, name: str, radius: float, quadrant: str) -> str:
    pat = re.compile(rf'<WrapEllipsoid name="{name}">(.*?)</WrapEllipsoid>', re.S)

    def rep(m: re.Match) -> str:
        body = re.sub(r"<dimensions>.*?</dimensions>", f"<radius>{radius}</radius>", m.group(1))
        body = re.sub(r"<quadrant>.*?</quadrant>", f"<quadrant>{quadrant}</quadrant>", body)
        return f'<WrapSphere name="{name}">{body}</WrapSphere>'

    out, n = pat.subn(rep, text)
    assert n == 1, name
    return out


def _set(text: str, tag: str, name: str, prop: str, value: str) -> str:
    pat = re.compile(rf'(<{tag} name="{name}">.*?<{prop}>)(.*?)(</{prop}>)', re.S)
    out, n = pat.subn(lambda m: m.group(1) + value + m.group(3), text)
    assert n == 1, (tag, name, prop)
    return out


def _variant(src: str, which: str) -> str:
    if which == "spheres":
        src = _ellipsoid_to_sphere(src, "TRIlonghh", 0.02, "z")
        return _ellipsoid_to_sphere(src, "BIClonghh", 0.02, "-y")
    if which == "spheres_unconstrained":
        src = _ellipsoid_to_sphere(src, "TRIlonghh", 0.025, "all")
        return _ellipsoid_to_sphere(src, "BIClonghh", 0.022, "all")
    if which == "midpoint":
        return src.replace("<method>hybrid</method>", "<method>midpoint</method>")
    if which == "axial":
        # With the ellipsoid's quadrant on the axis most parallel to the segment, OpenSim's axial
        # c1 lies on the dividing plane up to round-off and the sign of that round-off picks the
        # start of the tangent iteration (see wrap_ellipsoid.hpp): compare unconstrained.
        src = src.replace("<method>hybrid</method>", "<method>Axial</method>")
        src = _set(src, "WrapEllipsoid", "BIClonghh", "quadrant", "all")
        return _set(src, "WrapEllipsoid", "TRIlonghh", "quadrant", "all")
    if which == "quadrants":
        src = _set(src, "WrapCylinder", "TRI", "quadrant", "-y")
        src = _set(src, "WrapEllipsoid", "BIClonghh", "quadrant", "+x")
        return _set(src, "WrapEllipsoid", "TRIlonghh", "quadrant", "all")
    if which == "quadrants2":
        src = _set(src, "WrapCylinder", "TRI", "quadrant", "+X")
        src = _set(src, "WrapEllipsoid", "BIClonghh", "quadrant", "-z")
        return _set(src, "WrapCylinder", "TRIlongglen", "quadrant", "all")
    if which == "inactive":
        return _set(src, "WrapEllipsoid", "TRIlonghh", "active", "false")
    raise ValueError(which)


VARIANTS = [
    "spheres",
    "spheres_unconstrained",
    "midpoint",
    "axial",
    "quadrants",
    "quadrants2",
    "inactive",
]


@pytest.mark.parametrize("which", VARIANTS)
def test_arm26_variants_match_opensim(opensim_data: Path, tmp_path: Path, which: str) -> None:
    src = (opensim_data / "arm26" / "arm26_v40000.osim").read_text()
    path = tmp_path / f"arm26_{which}.osim"
    path.write_text(_variant(src, which))
    _compare(path, f"arm26 variant '{which}'")


@pytest.mark.parametrize("rel", REGRESSION)
def test_straight_paths_still_match_opensim(opensim_data: Path, rel: str) -> None:
    _compare(opensim_data / rel, rel)


# ---------------------------------------------------------------------------------------------
# Bad inputs: clear ValueErrors naming the muscle and the wrap object.


def _arm26_text(opensim_data: Path) -> str:
    return (opensim_data / "arm26" / "arm26_v40000.osim").read_text()


def _paths_of(text: str) -> _core.PathSet:
    return _core.PathSet(nm.Model(nm.read_osim_string(text, "edited.osim")))


def test_pathwrap_naming_a_missing_wrap_object(opensim_data: Path) -> None:
    text = _arm26_text(opensim_data).replace(
        "<wrap_object>BIClonghh</wrap_object>", "<wrap_object>BIClong_head</wrap_object>"
    )
    with pytest.raises(ValueError, match=r"muscle 'BIClong'.*'BIClong_head'.*no wrap object") as e:
        _paths_of(text)
    assert "TRIlonghh" in str(e.value)  # lists the wrap objects there are


def test_unsupported_wrap_object_types(opensim_data: Path) -> None:
    src = _arm26_text(opensim_data)
    # WrapTorus (parsed, not implemented).
    torus = re.sub(
        r'<WrapCylinder name="TRI">.*?</WrapCylinder>',
        '<WrapTorus name="TRI"><inner_radius>0.01</inner_radius><outer_radius>0.05</outer_radius></WrapTorus>',
        src,
        flags=re.S,
    )
    with pytest.raises(ValueError, match=r"muscle 'TRIlong'.*WrapTorus.*'TRI'.*not supported"):
        _paths_of(torus)
    # An obstacle-set object: read, kept out of the wrap objects, named when a path uses it.
    obst = re.sub(
        r'<WrapCylinder name="TRI">.*?</WrapCylinder>',
        '<WrapDoubleCylinderObst name="TRI"><radiusUcyl>0.02</radiusUcyl></WrapDoubleCylinderObst>',
        src,
        flags=re.S,
    )
    with pytest.raises(
        ValueError, match=r"muscle 'TRIlong'.*WrapDoubleCylinderObst.*'TRI'.*unsupported"
    ):
        _paths_of(obst)


def test_bad_wrap_properties(opensim_data: Path) -> None:
    src = _arm26_text(opensim_data)
    with pytest.raises(ValueError, match=r"'TRI'.*quadrant 'sideways'"):
        _paths_of(_set(src, "WrapCylinder", "TRI", "quadrant", "sideways"))
    with pytest.raises(ValueError, match=r"'BIClonghh'.*dimensions"):
        _paths_of(_set(src, "WrapEllipsoid", "BIClonghh", "dimensions", "0.025 0 0.02"))
    with pytest.raises(ValueError, match=r"muscle 'BIClong'.*method 'shortest'"):
        _paths_of(
            re.sub(
                r"<method>hybrid</method>(\s*<!--[^>]*-->\s*<range>2 3</range>)",
                r"<method>shortest</method>\1",
                src,
            )
        )
    with pytest.raises(ValueError, match=r"muscle 'BIClong'.*range \(2, 30\)"):
        _paths_of(src.replace("<range>2 3</range>", "<range>2 30</range>"))


def teardown_module() -> None:
    table = os.environ.get("NEUROMECH_ERROR_TABLE")
    if not table or not ERRORS:
        return
    models = sorted({m for m, _ in ERRORS})
    lines = ["| model | length [m] | speed [m/s] | moment arm [m] |", "|---|---|---|---|"]
    for m in models:
        cells = [
            f"{ERRORS.get((m, k), float('nan')):.1e}" for k in ("length", "speed", "moment arm")
        ]
        lines.append(f"| {m} | " + " | ".join(cells) + " |")
    with open(table, "a") as f:
        f.write("\n".join(lines) + "\n")
