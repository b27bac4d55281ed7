"""Loading models and building poses by coordinate name."""

from __future__ import annotations

import os
import warnings
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from ._core import Model, read_osim


def load_model(
    path: str | os.PathLike,
    *,
    strict: bool = True,
    lock: Sequence[str] = (),
    lock_values: Sequence[float] = (),
) -> Model:
    """Reads an OpenSim ``.osim`` file and builds an immutable :class:`Model`.

    Args:
        path: the model file (format 30000 or 40000-40600).
        strict: unknown elements are errors (True) or warnings kept in ``model.spec.warnings``.
            Every warning of the file (also a force element or controller that neuromech does
            not apply, e.g. a PointToPointSpring, which OpenSim does) is also issued as a
            ``UserWarning`` naming the file and line.
        lock: coordinate names to remove from the model, frozen at ``lock_values`` (radians or
            meters) or at their default values (e.g. hip rotation and mtp for the 19-DoF model).

    Raises:
        ValueError: the file is malformed; the message names file, line and element.
        FileNotFoundError: the file does not exist.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"model file not found: {path}")
    spec = read_osim(str(path), strict=strict)
    for w in spec.warnings:
        warnings.warn(w, UserWarning, stacklevel=2)
    if lock:
        spec = spec.lock_coordinates(list(lock), list(lock_values))
    return Model(spec)


def pose_from_dict(
    model: Model, values: Mapping[str, float], *, degrees: bool = False
) -> np.ndarray:
    """Returns q: the model's default pose with the named coordinates set.

    Args:
        values: coordinate name -> value (radians or meters; degrees for rotational ones when
            ``degrees`` is True).

    Raises:
        IndexError: a name is not a coordinate of the model (the message lists the names).
    """
    q = np.array(model.default_q, dtype=float)
    rot = model.coordinate_is_rotational
    for name, v in values.items():
        i = model.coordinate_index(name)
        q[i] = np.deg2rad(v) if (degrees and rot[i]) else float(v)
    return q


def shared_data_dir() -> Path:
    """The reference data folder: ``$NEUROMECH_SHARED_DATA`` or ``../shared/data`` beside the repo."""
    env = os.environ.get("NEUROMECH_SHARED_DATA")
    if env:
        return Path(env)
    here = Path(__file__).resolve()
    for parent in [Path.cwd(), *here.parents]:
        cand = parent.parent / "shared" / "data"
        if cand.is_dir():
            return cand
    return Path.cwd().parent / "shared" / "data"
