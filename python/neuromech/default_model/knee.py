"""Sagittal knee kinematics of the default model: the crossed four-bar linkage of the cruciate
ligaments (O'Connor et al. 1989, Proc Inst Mech Eng H 203:223; Menschik 1974).

The anterior and posterior cruciate ligaments are rigid links between attachment centres on the femur
and the tibia (``data/default_model/knee_fourbar.csv``, the project's construction). For a knee angle
phi (rotation of the tibia about the femur's z axis, negative in flexion, as gait2392's knee_angle)
the tibia's translation t(phi) in the femur frame is the one that keeps both link lengths; t(0) = 0,
so the tibia's origin is at the knee centre at full extension. The default model exports t as two
SimmSplines of knee_angle in the knee's CustomJoint (translation along the femur's x and y).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from .parameters import read_table

#: Knots of the exported translation splines [rad]: 5 deg steps over the knee range plus 5 deg.
KNOTS = np.radians(np.arange(-125.0, 15.0 + 1e-9, 5.0))


def fourbar_points() -> dict[str, np.ndarray]:
    """The four ligament attachment centres at the reference stature [m], femur frame relative to the
    knee centre at full extension (x anterior, y up): keys acl_tibia, acl_femur, pcl_tibia, pcl_femur."""
    return {
        r["point"]: np.array([float(r["x_mm"]), float(r["y_mm"])]) / 1000.0
        for r in read_table("knee_fourbar.csv")
    }


def _rot(phi: float) -> np.ndarray:
    c, s = np.cos(phi), np.sin(phi)
    return np.array([[c, -s], [s, c]])


def _links(scale: tuple[float, float]) -> list[tuple[np.ndarray, np.ndarray, float]]:
    pts = {k: v * np.asarray(scale, dtype=float) for k, v in fourbar_points().items()}
    out = []
    for lig in ("acl", "pcl"):
        a, b = pts[f"{lig}_tibia"], pts[f"{lig}_femur"]
        out.append((a, b, float(np.linalg.norm(a - b))))
    return out


def _newton(links, phi: float, t: np.ndarray) -> np.ndarray:
    for _ in range(60):
        rows = [_rot(phi) @ a + t - b for a, b, _ in links]
        F = np.array([r @ r - L**2 for r, (_, _, L) in zip(rows, links)])
        J = 2.0 * np.array(rows)
        if abs(np.linalg.det(J)) < 1e-14:
            raise ValueError(f"knee four-bar singular at {np.degrees(phi):.1f} deg")
        dt = np.linalg.solve(J, -F)
        t = t + dt
        if np.abs(dt).max() < 1e-15:
            break
    return t


#: Continuation grid of the solver [rad] (0.5 deg steps beyond the knee range on both sides).
_GRID = np.radians(np.arange(-130.0, 20.0 + 1e-9, 0.5))


@lru_cache(maxsize=64)
def _grid_solution(scale: tuple[float, float]) -> np.ndarray:
    """t on ``_GRID`` (2 x n), continued outwards from t(0) = 0."""
    links = _links(scale)
    out = np.zeros((2, len(_GRID)))
    i0 = int(np.argmin(np.abs(_GRID)))
    for order in (range(i0, len(_GRID)), range(i0, -1, -1)):
        t = np.zeros(2)
        for i in order:
            t = _newton(links, float(_GRID[i]), t)
            out[:, i] = t
    return out


def knee_translation(angles, scale=(1.0, 1.0)) -> np.ndarray:
    """Tibia translation t(phi) in the femur frame [m], rows (x, y), for knee angles [rad].

    ``scale``: the femur's (sx, sy) geometry scale (the linkage scales with the femur). Solved by
    Newton's method on the two link-length constraints |R(phi) a_t + t - a_f| = |a_t - a_f| (ACL, PCL),
    started from the solution at the nearest point of a 0.5 deg grid that is continued from
    t(0) = 0.

    Raises:
        ValueError: an angle outside [-130, 20] deg, or a singular configuration.
    """
    sc = (float(scale[0]), float(scale[1]))
    angles = np.atleast_1d(np.asarray(angles, dtype=float))
    if np.any(angles < _GRID[0] - 1e-12) or np.any(angles > _GRID[-1] + 1e-12):
        raise ValueError("knee angles must be within [-130, 20] deg")
    grid, links = _grid_solution(sc), _links(sc)
    out = np.zeros((2, len(angles)))
    for i, phi in enumerate(angles):
        k = int(np.argmin(np.abs(_GRID - phi)))
        out[:, i] = 0.0 if phi == 0.0 else _newton(links, float(phi), grid[:, k].copy())
    return out
