"""neuromech's own default musculoskeletal model: a parametric gait2392-family builder.

23 coordinates named as in gait2392 (pelvis 6-DoF free; lumbar 3 DoF; per leg hip 3, knee 1, ankle,
subtalar and mtp 1 each; lock hip rotation and mtp for the 19-DoF configuration), 12 bodies, 92
Thelen2003Muscles named as in Delp et al. 1990 / gait2392, anatomical markers and five contact spheres
per foot. Numbers come from the cited tables in ``data/default_model`` (de Leva 1996 segment inertia
parameters, Delp et al. 1990 muscle parameters, Winter 2009 and Bell et al. 1990 dimensions, Inman
1976 joint axes) and the project's own anatomical construction of the muscle paths.

The builder writes an OpenSim 4.x ``.osim`` document (format 40600) and loads it with the regular
reader, so export and re-import hold by construction::

    import neuromech as nm
    model = nm.default_model.build_model(1.72, 68.0)                 # 23 DoF
    balance = nm.default_model.build_model(1.79, 84.5, lock=nm.default_model.LOCK_19DOF)
    nm.default_model.write_model("subject.osim", 1.72, 68.0)         # open it in OpenSim
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .osim_writer import (
    contact_spheres,
    muscle_table,
    osim_text,
    patella_location,
    standing_pelvis_height,
)
from .parameters import BODIES, DefaultModelParameters, data_dir, default_parameters
from .variations import (
    VARIATIONS,
    redistribute_right_to_left,
    redistribute_upper_to_legs,
    vary_inertias,
    vary_lengths,
    vary_masses,
    vary_pelvis_width,
    vary_thigh_shank,
)

#: Coordinates locked for the 19-DoF (balance) configuration.
LOCK_19DOF = ["hip_rotation_r", "hip_rotation_l", "mtp_angle_r", "mtp_angle_l"]


def make_parameters(
    height: float = 1.80,
    mass: float = 75.0,
    *,
    foot_length: float | None = None,
    overrides: Mapping[str, Any] | None = None,
) -> DefaultModelParameters:
    """The parameters of a default model scaled to a subject.

    Args:
        height: stature [m]; lengths scale with it.
        mass: body mass [kg]; masses scale with it, inertias with mass x length^2.
        foot_length: heel-to-toe length [m] (default: de Leva's 14.82% of stature); sets the foot's
            antero-posterior dimensions and the contact spheres.
        overrides: ``{"body_mass": {body: kg}, "body_inertia": {body: (Ixx, Iyy, Izz)},
            "body_scale": {body: (sx, sy, sz)}, "muscles": {muscle: {property: value}},
            "variations": {name: x}}`` (variations: keys of ``VARIATIONS``, applied in the given
            order after the other overrides).

    Raises:
        ValueError: bad sizes, unknown bodies, muscles, override keys or variations.
    """
    p = default_parameters(height, mass, foot_length)
    overrides = dict(overrides or {})
    known = {"body_mass", "body_inertia", "body_scale", "muscles", "variations"}
    bad = set(overrides) - known
    if bad:
        raise ValueError(f"unknown override keys {sorted(bad)}; expected {sorted(known)}")

    def bodies(key: str) -> Mapping[str, Any]:
        d = overrides.get(key, {})
        unknown = set(d) - set(BODIES)
        if unknown:
            raise ValueError(f"{key}: unknown bodies {sorted(unknown)}; bodies are {BODIES}")
        return d

    for b, m in bodies("body_mass").items():
        if not m > 0:
            raise ValueError(f"body_mass[{b}] must be positive; got {m}")
        p.body_second_moments[b] = p.body_second_moments[b] * (float(m) / p.body_mass[b])
        p.body_mass[b] = float(m)
    for b, inertia in bodies("body_inertia").items():
        p.set_inertia(b, np.asarray(inertia, dtype=float))
    for b, sc in bodies("body_scale").items():
        sc = np.asarray(sc, dtype=float)
        if sc.shape != (3,) or np.any(sc <= 0):
            raise ValueError(f"body_scale[{b}] must be 3 positive factors; got {sc}")
        p.scale[b] = sc
    muscles = overrides.get("muscles", {})
    names = set(muscle_table(p))
    unknown = set(muscles) - names
    if unknown:
        raise ValueError(f"muscles: unknown muscles {sorted(unknown)}")
    for m, props in muscles.items():
        p.muscle_overrides.setdefault(m, {}).update({k: float(v) for k, v in props.items()})
    for name, x in overrides.get("variations", {}).items():
        if name not in VARIATIONS:
            raise ValueError(f"unknown variation {name!r}; known: {sorted(VARIATIONS)}")
        p = VARIATIONS[name](p, x)
    return p


def write_model(
    path: str | os.PathLike,
    height: float | DefaultModelParameters = 1.80,
    mass: float = 75.0,
    *,
    foot_length: float | None = None,
    overrides: Mapping[str, Any] | None = None,
) -> Path:
    """Writes the default model as an OpenSim 4.x ``.osim`` file (format 40600); returns the path.

    ``height`` may be a :class:`DefaultModelParameters` (e.g. from a variation function); otherwise
    the arguments are those of :func:`make_parameters`.
    """
    p = (
        height
        if isinstance(height, DefaultModelParameters)
        else make_parameters(height, mass, foot_length=foot_length, overrides=overrides)
    )
    path = Path(path)
    path.write_text(osim_text(p))
    return path


def build_model(
    height: float | DefaultModelParameters = 1.80,
    mass: float = 75.0,
    *,
    foot_length: float | None = None,
    overrides: Mapping[str, Any] | None = None,
    lock: Sequence[str] = (),
):
    """Builds the default model for a subject and loads it with neuromech's ``.osim`` reader.

    Arguments as :func:`write_model`; ``lock``: coordinates to freeze (e.g. ``LOCK_19DOF``).
    Returns a :class:`neuromech.Model`.
    """
    from ..models import load_model

    with tempfile.TemporaryDirectory(prefix="nm_default_model_") as tmp:
        path = write_model(
            Path(tmp) / "default_model.osim",
            height,
            mass,
            foot_length=foot_length,
            overrides=overrides,
        )
        return load_model(path, lock=lock)


__all__ = [
    "BODIES",
    "LOCK_19DOF",
    "VARIATIONS",
    "DefaultModelParameters",
    "build_model",
    "contact_spheres",
    "data_dir",
    "make_parameters",
    "muscle_table",
    "osim_text",
    "patella_location",
    "redistribute_right_to_left",
    "redistribute_upper_to_legs",
    "standing_pelvis_height",
    "vary_inertias",
    "vary_lengths",
    "vary_masses",
    "vary_pelvis_width",
    "vary_thigh_shank",
    "write_model",
]
