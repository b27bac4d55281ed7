"""OpenSim's muscle-path numbers, computed in a subprocess (see ``opensim_oracle.py`` for why).

:func:`run_path_oracle` runs this file as a script with ``sys.executable``; the request goes in as
JSON, the answer comes back as an ``.npz``. For every GeometryPath of the model (muscles in the
ForceSet and under ``<components>``, path actuators, ligaments), named by its owner, and every pose
(``q``, ``u`` by coordinate name; unnamed coordinates at their default value, at rest):

=================  ==============================  ==========================================
key                shape                           what
=================  ==============================  ==========================================
path_names         (npath,)                        owner (muscle) names, model order
coordinate_names   (nc,)                           CoordinateSet order
length             (npose, npath)                  GeometryPath.getLength [m]
speed              (npose, npath)                  GeometryPath.getLengtheningSpeed [m/s]
moment_arm         (npose, npath, n)               GeometryPath.computeMomentArm for the
                                                   requested coordinates, in request order
num_points         (npose, npath)                  points of the current (wrapped) path
=================  ==============================  ==========================================

Coordinates are unlocked, unclamped and not prescribed; values are set without assembling. For
3.x files, Thelen2003Muscle properties that 4.6 rejects (minimum_activation < 0.01 and a min_control
below it) are raised: they do not change the path.
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path
from typing import Any

import numpy as np
from opensim_oracle import call_script

#: Per-call wall-clock limit of the subprocess [s].
TIMEOUT = 900.0


def run_path_oracle(request: dict[str, Any], timeout: float = TIMEOUT) -> dict[str, np.ndarray]:
    """Evaluates a request with OpenSim in a subprocess.

    Args:
        request: ``model`` (path), ``coordinates`` (names, length n), ``q`` and ``u`` (arrays of
            shape (npose, n); ``u`` defaults to zeros), ``moment_arms`` (bool, default True).

    Returns:
        The arrays listed in the module doc.

    Raises:
        RuntimeError: the subprocess failed; the message holds its stderr.
    """
    coords = [str(c) for c in request["coordinates"]]
    q = np.atleast_2d(np.asarray(request["q"], dtype=float))
    u = np.atleast_2d(np.asarray(request.get("u", np.zeros_like(q)), dtype=float))
    for name, a in (("q", q), ("u", u)):
        if a.shape != (q.shape[0], len(coords)):
            raise ValueError(f"{name} has shape {a.shape}; expected ({q.shape[0]}, {len(coords)})")
    payload = {
        "model": str(Path(request["model"]).resolve()),
        "coordinates": coords,
        "q": q.tolist(),
        "u": u.tolist(),
        "moment_arms": bool(request.get("moment_arms", True)),
    }
    env = dict(os.environ)
    env.pop("PYTHONPATH", None)  # the child must not see neuromech's build tree
    return call_script(
        Path(__file__), payload, "OpenSim path oracle", timeout, prefix="nm_path_oracle_", env=env
    )


# --------------------------------------------------------------------------------------------
# The subprocess side: imports opensim, never neuromech.


def _evaluate(payload: dict[str, Any]) -> dict[str, np.ndarray]:
    import opensim as osim

    osim.Logger.setLevelString("off")
    model = osim.Model(payload["model"])
    forces = model.updForceSet()  # (the component tree is not ready before initSystem)
    for i in range(forces.getSize()):
        thelen = osim.Thelen2003Muscle.safeDownCast(forces.get(i))
        if thelen is not None and thelen.get_minimum_activation() < 0.01:
            thelen.set_minimum_activation(0.01)
            thelen.setMinControl(max(thelen.getMinControl(), 0.01))
    cset = model.getCoordinateSet()
    for i in range(cset.getSize()):
        c = cset.get(i)
        c.setDefaultLocked(False)
        c.setDefaultClamped(False)
        c.setDefaultIsPrescribed(False)
    state = model.initSystem()

    paths, names = [], []
    for comp in model.getComponentsList():
        gp = osim.GeometryPath.safeDownCast(comp)
        if gp is not None:
            paths.append(gp)
            names.append(gp.getOwner().getName())
    os_coords = [cset.get(i).getName() for i in range(cset.getSize())]
    req = list(payload["coordinates"])
    unknown = [c for c in req if c not in os_coords]
    if unknown:
        raise RuntimeError(f"coordinates not in the OpenSim model: {unknown}")
    q_all = np.asarray(payload["q"], dtype=float)
    u_all = np.asarray(payload["u"], dtype=float)
    npose, n = q_all.shape
    npath = len(paths)
    length = np.zeros((npose, npath))
    speed = np.zeros((npose, npath))
    moment = np.zeros((npose, npath, n))
    npts = np.zeros((npose, npath), dtype=int)
    for k in range(npose):
        s = osim.State(state)
        for name in os_coords:
            c = cset.get(name)
            c.setValue(s, c.getDefaultValue(), False)
            c.setSpeedValue(s, 0.0)
        for j, name in enumerate(req):
            c = cset.get(name)
            c.setValue(s, float(q_all[k, j]), False)
            c.setSpeedValue(s, float(u_all[k, j]))
        model.realizeVelocity(s)
        for i, gp in enumerate(paths):
            length[k, i] = gp.getLength(s)
            speed[k, i] = gp.getLengtheningSpeed(s)
            npts[k, i] = gp.getCurrentPath(s).getSize()
        if payload["moment_arms"]:
            for i, gp in enumerate(paths):
                for j, name in enumerate(req):
                    moment[k, i, j] = gp.computeMomentArm(s, cset.get(name))
    return {
        "path_names": np.array(names, dtype=str),
        "coordinate_names": np.array(os_coords, dtype=str),
        "length": length,
        "speed": speed,
        "moment_arm": moment,
        "num_points": npts,
    }


def _main(argv: list[str]) -> int:
    if len(argv) != 3:
        print(f"usage: {argv[0]} REQUEST.json ANSWER.npz", file=sys.stderr)
        return 2
    payload = json.loads(Path(argv[1]).read_text())
    out = _evaluate(payload)
    np.savez(argv[2], **out)
    return 0


if __name__ == "__main__":
    sys.exit(_main(sys.argv))
