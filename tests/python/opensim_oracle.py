"""OpenSim as an oracle, run in a subprocess.

The PyPI ``opensim`` package bundles its own Simbody (3.9) while ``neuromech._core`` links
Debian's Simbody 3.7; loading both into one process risks symbol interposition and silently
wrong numbers. :func:`run_oracle` therefore runs this file as a script with ``sys.executable``:
the request goes in as JSON, the answer comes back as an ``.npz``.

A request names the model and a batch of poses, each given by coordinate name (the columns of
``q``, ``u``, ``udot`` follow ``coordinates``; OpenSim's Simbody state is ordered breadth-first
over the tree and differs from neuromech's q order, the file's CoordinateSet order). Coordinates
of the model that the request does not name stay at their default value with zero speed and
acceleration (used for the locked-coordinate models). For every pose the oracle returns, in
OpenSim's own conventions:

=================  ==============================  ==========================================
key                shape                           what
=================  ==============================  ==========================================
coordinate_names   (nc,)                           CoordinateSet order
body_names         (nb,)                           BodySet order (without ground)
marker_names       (nm,)                           MarkerSet order
markers            (npose, nm, 3)                  marker locations in ground [m]
body_origins       (npose, nb, 3)                  body frame origins in ground [m]
com                (npose, 3)                      system mass center [m]
M                  (npose, n, n)                   mass matrix, rows/cols in request order
bias               (npose, n)                      b(q,u): residual at udot=0, no forces
bias_gravity       (npose, n)                      b + g: residual at udot=0, gravity only
tau                (npose, n)                      M udot + b + g: residual with udot
=================  ==============================  ==========================================

A request with ``"kind": "forward"`` runs OpenSim's ForwardTool instead
(:func:`run_forward_oracle`) on a setup written in the subprocess: a ControlSetController reading
the request's controls file, the initial state from a states ``.sto`` or, without one, the
model's default state with given coordinate values and activations and, if asked,
``equilibrateMuscles`` (written to a states file), and the given integrator accuracy and step
limits. It returns ForwardTool's states output (every integrator step): ``time``, ``labels``
(4.x state names) and ``data``, and the wall time of each ``tool.run()`` (``wall_s``).

A request with ``"kind": "manager"`` (:func:`run_manager_oracle`) runs OpenSim's forward
simulation with a Manager from (q0, u0) instead. A request with ``"kind": "contact"`` (see
:func:`run_contact_oracle`) keeps the model's forces and returns, per pose, the record values of
every HuntCrossleyForce and SmoothSphereHalfSpaceForce (``contact_labels`` (nl,),
``contact_values`` (npose, nl)): body forces (force; torque about the body origin) in ground, as
OpenSim's force reporter writes them.

A request with ``"kind": "muscle_derivative"`` (:func:`run_muscle_derivative_oracle`) keeps the
model's muscles (and its coordinates' <locked> flags; every other force switched off), drives every muscle with a constant
excitation (PrescribedController), sets whole states by 4.x state name and returns, per state,
OpenSim's state derivatives ``derivatives`` (nstate, ns) in the order of the request's
``state_names`` and the muscles' tendon forces ``tendon_forces`` (nstate, nm) in the order of
``muscles``.

Three kinds run OpenSim's tools on files and write their usual outputs where told
(:func:`run_inverse_kinematics_tool`, :func:`run_inverse_dynamics_tool`,
:func:`run_static_optimization_tool`; ``"kind"`` ``ik_tool``, ``id_tool``, ``so_tool``); they
return the wall time of ``tool.run()`` (``wall_s``) and fail when it returns false.

Other scripts (tests/python/path_oracle.py, test_muscle_models_opensim.py, bench/) run their own
subprocess side through :func:`call_script`, the one runner.

Generalized forces follow ``M udot + b + g = tau`` (OpenSim's InverseDynamicsSolver sign). All
forces of the ForceSet (muscles, contact, actuators) are disabled so that gravity is the only
applied force; coordinates are unlocked, unclamped and not prescribed, and values are set
without assembling the constraints.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

#: Per-call wall-clock limit of the subprocess [s].
TIMEOUT = 300.0


def call_script(
    script: Path,
    payload: dict[str, Any],
    what: str,
    timeout: float | None,
    prefix: str = "nm_oracle_",
    env: dict[str, str] | None = None,
    args: tuple[str, ...] = (),
) -> dict[str, np.ndarray]:
    """Runs ``script *args REQUEST.json ANSWER.npz`` with ``sys.executable`` in a temporary
    folder (the request is ``payload`` as JSON) and returns the arrays of the answer
    (``timeout`` [s], None: no limit; ``env``: the child's environment, None: this one's).
    Raises RuntimeError naming ``what`` and the model, with the child's stderr, when it fails."""
    with tempfile.TemporaryDirectory(prefix=prefix) as tmp:
        req_path = Path(tmp) / "request.json"
        out_path = Path(tmp) / "answer.npz"
        req_path.write_text(json.dumps(payload))
        proc = subprocess.run(
            [sys.executable, str(Path(script).resolve()), *args, str(req_path), str(out_path)],
            capture_output=True,
            text=True,
            timeout=timeout,
            env=env,
            cwd=tmp,
        )
        if proc.returncode != 0 or not out_path.is_file():
            raise RuntimeError(
                f"{what} failed (exit {proc.returncode}) on {payload.get('model')}:\n"
                f"{proc.stderr[-4000:]}"
            )
        with np.load(out_path, allow_pickle=False) as z:
            return {k: z[k] for k in z.files}


def run_oracle(request: dict[str, Any], timeout: float = TIMEOUT) -> dict[str, np.ndarray]:
    """Evaluates a request (see the module doc) with OpenSim in a subprocess.

    Args:
        request: ``model`` (path), ``coordinates`` (names, length n), ``q``, ``u``, ``udot``
            (arrays of shape (npose, n); ``u`` and ``udot`` default to zeros).

    Returns:
        The arrays listed in the module doc, as plain numpy arrays.

    Raises:
        RuntimeError: the subprocess failed; the message holds its stderr.
    """
    coords = [str(c) for c in request["coordinates"]]
    q = np.atleast_2d(np.asarray(request["q"], dtype=float))
    u = np.atleast_2d(np.asarray(request.get("u", np.zeros_like(q)), dtype=float))
    udot = np.atleast_2d(np.asarray(request.get("udot", np.zeros_like(q)), dtype=float))
    for name, a in (("q", q), ("u", u), ("udot", udot)):
        if a.shape != (q.shape[0], len(coords)):
            raise ValueError(f"{name} has shape {a.shape}; expected ({q.shape[0]}, {len(coords)})")
    payload = {
        "model": str(Path(request["model"]).resolve()),
        "coordinates": coords,
        "q": q.tolist(),  # float repr round-trips exactly through JSON
        "u": u.tolist(),
        "udot": udot.tolist(),
    }
    return call_script(Path(__file__), payload, "OpenSim oracle", timeout, prefix="nm_oracle_")


def run_forward_oracle(request: dict[str, Any], timeout: float = TIMEOUT) -> dict[str, np.ndarray]:
    """Runs OpenSim's ForwardTool (muscle-driven, open loop) in a subprocess.

    Args:
        request: ``model`` (path), ``controls`` (ControlSet .xml path), ``t_final`` [s], and
            optionally ``initial_states`` (.sto path), ``coordinates`` (name -> value, when there
            is no states file), ``activations`` (muscle -> value), ``equilibrate`` (bool),
            ``accuracy`` (integrator_error_tolerance, default 1e-5), ``min_step`` (1e-8),
            ``max_step`` (1.0), ``repeats`` (1; for timing), ``muscles_only`` (drop every force
            element that is not a muscle, e.g. contact, before simulating).

    Returns:
        ``time`` (nt,), ``labels`` (ns,), ``data`` (nt, ns), ``wall_s`` (repeats,).
    """
    payload = dict(request)
    payload["kind"] = "forward"
    for key in ("model", "controls", "initial_states"):
        if payload.get(key):
            payload[key] = str(Path(payload[key]).resolve())
    return call_script(
        Path(__file__), payload, "OpenSim forward oracle", timeout, prefix="nm_oracle_fwd_"
    )


def run_muscle_timing_oracle(
    request: dict[str, Any], timeout: float = TIMEOUT
) -> dict[str, np.ndarray]:
    """Times OpenSim's muscle lengths, moment-arm matrix and tendon forces at one state.

    Args:
        request: ``model`` (path), ``coordinates`` (name -> value; others at default),
            ``activation`` (all muscles, default 0.2), ``repeats``.

    Returns:
        ``wall_s`` (repeats,): seconds per evaluation (set q, realizeDynamics, then
        ``getLength``, ``computeMomentArm`` for every coordinate and ``getTendonForce`` of
        every muscle); ``lengths`` (nm,), ``moment_arms`` (nm, nc), ``tendon_forces`` (nm,),
        ``muscle_names``, ``coordinate_names``; ``state`` (4.x state names -> values) as
        ``state_labels``/``state_values``.
    """
    payload = dict(request)
    payload["kind"] = "muscle_timing"
    payload["model"] = str(Path(payload["model"]).resolve())
    return call_script(
        Path(__file__), payload, "OpenSim muscle timing", timeout, prefix="nm_oracle_mt_"
    )


def run_contact_oracle(
    model: str | Path,
    coordinates: list[str],
    q: np.ndarray,
    u: np.ndarray,
    timeout: float = TIMEOUT,
) -> dict[str, np.ndarray]:
    """OpenSim's contact forces (HuntCrossleyForce, SmoothSphereHalfSpaceForce) at poses q, u.

    Returns ``contact_labels`` (nl,) and ``contact_values`` (npose, nl), in OpenSim's record
    order: for SmoothSphereHalfSpaceForce ``<name>.Sphere.force.X`` .. ``.torque.Z`` then
    ``.HalfSpace.``; for HuntCrossleyForce ``<name>.<frame>.force.X`` .. per geometry.
    """
    return _run(
        {"kind": "contact", "model": model, "coordinates": coordinates, "q": q, "u": u}, timeout
    )


def run_manager_oracle(
    model: str | Path,
    coordinates: list[str],
    q0: np.ndarray,
    u0: np.ndarray,
    times: np.ndarray,
    accuracy: float = 1e-9,
    contact: dict[str, Any] | None = None,
    timeout: float = TIMEOUT,
) -> dict[str, np.ndarray]:
    """OpenSim's forward simulation (Manager, Runge-Kutta-Merson at ``accuracy``) of ``model``
    with all its forces, from (q0, u0) at t = 0 through ``times``; returns ``q`` and ``u``
    (len(times), n) in the order of ``coordinates`` and ``com`` (len(times), 3).

    ``contact`` (optional) replaces the ForceSet by spheres on a ground plane y = 0:
    ``{"spheres": [{"name", "body", "location", "radius"}], "material": {"stiffness",
    "dissipation", "static_friction", "dynamic_friction", "viscous_friction",
    "transition_velocity"}, "lock": [coordinate names to lock]}``, one HuntCrossleyForce per
    sphere with the same material on both surfaces."""
    return _run(
        {
            "kind": "manager",
            "model": model,
            "coordinates": coordinates,
            "q": np.atleast_2d(q0),
            "u": np.atleast_2d(u0),
            "times": [float(t) for t in times],
            "accuracy": float(accuracy),
            "contact": contact,
        },
        timeout,
    )


def _run(request: dict[str, Any], timeout: float) -> dict[str, np.ndarray]:
    coords = [str(c) for c in request["coordinates"]]
    q = np.atleast_2d(np.asarray(request["q"], dtype=float))
    u = np.atleast_2d(np.asarray(request.get("u", np.zeros_like(q)), dtype=float))
    payload = {
        "kind": request.get("kind", "dynamics"),
        "model": str(Path(request["model"]).resolve()),
        "coordinates": coords,
        "q": q.tolist(),
        "u": u.tolist(),
        "udot": np.zeros_like(q).tolist(),
        "times": request.get("times", []),
        "accuracy": request.get("accuracy", 1e-9),
        "contact": request.get("contact"),
    }
    return call_script(Path(__file__), payload, "OpenSim oracle", timeout, prefix="nm_oracle_")


def _run_tool(
    kind: str, what: str, timeout: float, paths: dict[str, Any], values: dict[str, Any]
) -> dict[str, np.ndarray]:
    """One tool request: ``paths`` made absolute (empty or None: ``""``), ``values`` as given."""
    payload = {"kind": kind, **values}
    payload.update({k: str(Path(v).resolve()) if v else "" for k, v in paths.items()})
    return call_script(Path(__file__), payload, what, timeout, prefix=f"nm_oracle_{kind}_")


def run_inverse_kinematics_tool(
    model: str | Path,
    setup: str | Path,
    trc: str | Path,
    t0: float,
    t1: float,
    out_mot: str | Path,
    timeout: float = 600.0,
) -> dict[str, np.ndarray]:
    """OpenSim's InverseKinematicsTool on ``setup`` (its tasks and coordinate file) with the
    given model, marker file and time range; writes the motion to ``out_mot`` (errors not
    reported). Returns ``wall_s`` (1,): the wall time of ``tool.run()``."""
    paths = {"model": model, "setup": setup, "trc": trc, "out": out_mot}
    return _run_tool(
        "ik_tool", "OpenSim IK tool", timeout, paths, {"t0": float(t0), "t1": float(t1)}
    )


def run_inverse_dynamics_tool(
    model: str | Path,
    coordinates: str | Path,
    loads: str | Path,
    lowpass: float,
    t0: float,
    t1: float,
    out_dir: str | Path,
    timeout: float = 300.0,
) -> dict[str, np.ndarray]:
    """OpenSim's InverseDynamicsTool (muscles excluded) on a coordinates file with external
    loads and OpenSim's low-pass cutoff ``lowpass`` [Hz] (-1: none); writes ``out_dir/id.sto``.
    Returns ``wall_s`` (1,): the wall time of ``tool.run()`` (model loading excluded)."""
    paths = {"model": model, "coordinates": coordinates, "loads": loads, "out_dir": out_dir}
    values = {"lowpass": float(lowpass), "t0": float(t0), "t1": float(t1)}
    return _run_tool("id_tool", "OpenSim ID tool", timeout, paths, values)


def run_static_optimization_tool(
    model: str | Path,
    coordinates: str | Path,
    out_dir: str | Path,
    *,
    t0: float,
    t1: float,
    actuators: str | Path | None = None,
    loads: str | Path | None = None,
    lowpass: float = -1.0,
    physiology: bool = True,
    step_interval: int = 1,
    in_degrees: bool | None = None,
    tolerance: float | None = None,
    max_iterations: int | None = None,
    timeout: float = 900.0,
) -> dict[str, np.ndarray]:
    """OpenSim's StaticOptimization (AnalyzeTool ``so``, activation exponent 2, the model's force
    set plus ``actuators``) on a coordinates file; writes ``out_dir/so_StaticOptimization_*.sto``.
    ``in_degrees``, ``tolerance`` (optimizer_convergence_criterion) and ``max_iterations`` are
    written only when given (else OpenSim's defaults). Returns ``wall_s`` (1,): the wall time of
    ``tool.run()`` (timed after the AnalyzeTool constructor)."""
    paths = {
        "model": model,
        "coordinates": coordinates,
        "out_dir": out_dir,
        "actuators": actuators,
        "loads": loads,
    }
    values = {
        "t0": float(t0),
        "t1": float(t1),
        "lowpass": float(lowpass),
        "physiology": bool(physiology),
        "step_interval": int(step_interval),
        "in_degrees": in_degrees,
        "tolerance": tolerance,
        "max_iterations": max_iterations,
    }
    return _run_tool("so_tool", "OpenSim SO tool", timeout, paths, values)


# --------------------------------------------------------------------------------------------
# The subprocess side: imports opensim, never neuromech.


def _names(array) -> list[str]:
    """An OpenSim ArrayStr as a list."""
    return [array.get(i) for i in range(array.getSize())]


def _muscle_timing(payload: dict[str, Any]) -> dict[str, np.ndarray]:
    import time

    import opensim as osim

    osim.Logger.setLevelString("error")
    model = osim.Model(payload["model"])
    state = model.initSystem()
    cset = model.getCoordinateSet()
    for name, value in payload.get("coordinates", {}).items():
        cset.get(name).setValue(state, float(value), False)
    muscles = [model.getMuscles().get(i) for i in range(model.getMuscles().getSize())]
    for m in muscles:
        m.setActivation(state, float(payload.get("activation", 0.2)))
    model.equilibrateMuscles(state)
    coords = [cset.get(i) for i in range(cset.getSize())]
    c0, v0 = coords[0], coords[0].getValue(state)
    walls = []
    for _ in range(int(payload.get("repeats", 5))):
        t = time.perf_counter()
        c0.setValue(state, v0, False)  # invalidates the position stage: nothing cached
        model.realizeDynamics(state)
        lengths = [m.getLength(state) for m in muscles]
        arms = [[m.computeMomentArm(state, c) for c in coords] for m in muscles]
        forces = [m.getTendonForce(state) for m in muscles]
        walls.append(time.perf_counter() - t)
    names = _names(model.getStateVariableNames())
    return {
        "wall_s": np.array(walls),
        "lengths": np.array(lengths),
        "moment_arms": np.array(arms),
        "tendon_forces": np.array(forces),
        "muscle_names": np.array([m.getName() for m in muscles], dtype=str),
        "coordinate_names": np.array([c.getName() for c in coords], dtype=str),
        "state_labels": np.array(names, dtype=str),
        "state_values": np.array([model.getStateVariableValue(state, n) for n in names]),
    }


_FORWARD_SETUP = """<?xml version="1.0" encoding="UTF-8"?>
<OpenSimDocument Version="40000">
  <ForwardTool name="nm_forward">
    <model_file>{model}</model_file>
    <replace_force_set>false</replace_force_set>
    <force_set_files></force_set_files>
    <results_directory>{results}</results_directory>
    <output_precision>17</output_precision>
    <initial_time>0</initial_time>
    <final_time>{t_final!r}</final_time>
    <solve_for_equilibrium_for_auxiliary_states>false</solve_for_equilibrium_for_auxiliary_states>
    <maximum_number_of_integrator_steps>10000000</maximum_number_of_integrator_steps>
    <maximum_integrator_step_size>{max_step!r}</maximum_integrator_step_size>
    <minimum_integrator_step_size>{min_step!r}</minimum_integrator_step_size>
    <integrator_error_tolerance>{accuracy!r}</integrator_error_tolerance>
    <AnalysisSet name="Analyses"><objects/><groups/></AnalysisSet>
    <ControllerSet name="Controllers">
      <objects>
        <ControlSetController name="ControlSetController">
          <controls_file>{controls}</controls_file>
        </ControlSetController>
      </objects>
      <groups/>
    </ControllerSet>
    <external_loads_file></external_loads_file>
    <states_file>{states}</states_file>
    <use_specified_dt>false</use_specified_dt>
  </ForwardTool>
</OpenSimDocument>
"""


def _forward(payload: dict[str, Any]) -> dict[str, np.ndarray]:
    """OpenSim's ForwardTool on a setup written here (ControlSetController, states file)."""
    import time

    import opensim as osim

    osim.Logger.setLevelString("error")
    if payload.get("muscles_only"):
        # Only the muscles apply forces (as in neuromech's muscle-driven dynamics): switch the
        # other force elements (contact, actuators; ForceSet or <components>) off and simulate
        # that copy of the model.
        model = osim.Model(payload["model"])
        for comp in model.getComponentsList():
            force = osim.Force.safeDownCast(comp)
            if force is not None and osim.Muscle.safeDownCast(comp) is None:
                force.set_appliesForce(False)
        stripped = Path.cwd() / "model_muscles_only.osim"
        model.printToXML(str(stripped))
        payload = {**payload, "model": str(stripped)}
    states = payload.get("initial_states")
    if not states:
        # The initial state as a states file: default state, given pose and activations, and
        # (if asked) the muscles at equilibrium.
        model = osim.Model(payload["model"])
        state = model.initSystem()
        cset = model.getCoordinateSet()
        for name, value in payload.get("coordinates", {}).items():
            cset.get(name).setValue(state, float(value), False)
        muscles = {}
        for comp in model.getComponentsList():  # ForceSet and <components>
            mus = osim.Muscle.safeDownCast(comp)
            if mus is not None:
                muscles[mus.getName()] = mus
        for name, value in payload.get("activations", {}).items():
            muscles[name].setActivation(state, float(value))
        if payload.get("equilibrate"):
            model.equilibrateMuscles(state)
        names = _names(model.getStateVariableNames())
        values = [model.getStateVariableValue(state, n) for n in names]
        states = str(Path.cwd() / "initial_states.sto")
        Path(states).write_text(
            f"initial_states\nversion=1\nnRows=1\nnColumns={len(names) + 1}\ninDegrees=no\nendheader\n"
            + "\t".join(["time", *names])
            + "\n"
            + "\t".join(repr(float(v)) for v in [0.0, *values])
            + "\n"
        )
    walls = []
    results = Path.cwd() / "results"
    for k in range(int(payload.get("repeats", 1))):
        setup = Path.cwd() / f"setup_forward_{k}.xml"
        setup.write_text(
            _FORWARD_SETUP.format(
                model=payload["model"],
                results=results,
                t_final=float(payload["t_final"]),
                max_step=float(payload.get("max_step", 1.0)),
                min_step=float(payload.get("min_step", 1e-8)),
                accuracy=float(payload.get("accuracy", 1e-5)),
                controls=payload["controls"],
                states=states,
            )
        )
        tool = osim.ForwardTool(str(setup))
        t = time.perf_counter()
        tool.run()
        walls.append(time.perf_counter() - t)
    sto = osim.Storage(str(results / "nm_forward_states.sto"))
    cl = sto.getColumnLabels()
    labels = [cl.get(i) for i in range(1, cl.getSize())]
    times, rows = [], []
    for i in range(sto.getSize()):
        sv = sto.getStateVector(i)
        times.append(sv.getTime())
        data = sv.getData()
        rows.append([data.get(j) for j in range(data.getSize())])
    return {
        "time": np.array(times, dtype=float),
        "labels": np.array(labels, dtype=str),
        "data": np.array(rows, dtype=float),
        "wall_s": np.array(walls),
    }


# Passive coordinate forces added to gait10dof18musc, with limits inside its walking trial's range
# so that both the transitions and the full springs act (knee -69..5 deg, hip -30..20 deg,
# pelvis_tx 0.58..0.63 m); the lumbar one is disabled.
GAIT10DOF_PASSIVE_FORCES = """
<CoordinateLimitForce name="knee_limit"><coordinate>knee_angle_r</coordinate>
 <upper_stiffness>20</upper_stiffness><upper_limit>0</upper_limit>
 <lower_stiffness>10</lower_stiffness><lower_limit>-50</lower_limit>
 <damping>0.5</damping><transition>5</transition></CoordinateLimitForce>
<CoordinateLimitForce name="hip_limit"><coordinate>hip_flexion_r</coordinate>
 <upper_stiffness>5</upper_stiffness><upper_limit>15</upper_limit>
 <lower_stiffness>5</lower_stiffness><lower_limit>-25</lower_limit>
 <damping>0.1</damping><transition>3</transition></CoordinateLimitForce>
<CoordinateLimitForce name="pelvis_stop"><coordinate>pelvis_tx</coordinate>
 <upper_stiffness>2000</upper_stiffness><upper_limit>0.6</upper_limit>
 <lower_stiffness>2000</lower_stiffness><lower_limit>0</lower_limit>
 <damping>50</damping><transition>0.01</transition></CoordinateLimitForce>
<SpringGeneralizedForce name="ankle_spring"><coordinate>ankle_angle_r</coordinate>
 <stiffness>50</stiffness><rest_length>0.1</rest_length><viscosity>0.5</viscosity>
</SpringGeneralizedForce>
<CoordinateLimitForce name="lumbar_off"><appliesForce>false</appliesForce>
 <coordinate>lumbar_extension</coordinate><upper_stiffness>100</upper_stiffness>
 <upper_limit>-20</upper_limit></CoordinateLimitForce>
"""

# ExpressionBasedCoordinateForces for the same model's left leg: Lepton's precedence and
# associativity (-q^2 is -(q^2), 2^2^q is 2^(2^q)) and several of its functions.
GAIT10DOF_EXPRESSION_FORCES = """
<ExpressionBasedCoordinateForce name="knee_l_expr"><coordinate>knee_angle_l</coordinate>
 <expression>-2*exp(5*(q+1.2)) + 3*exp(-5*(q-0.1)) - 0.5*qdot</expression>
</ExpressionBasedCoordinateForce>
<ExpressionBasedCoordinateForce name="hip_l_expr"><coordinate>hip_flexion_l</coordinate>
 <expression>-q^2*5 - 10*q^3 + 2^-q - min(qdot, 0.5)*0.3 + 1.5*step(q) - delta(q)</expression>
</ExpressionBasedCoordinateForce>
<ExpressionBasedCoordinateForce name="ankle_l_expr"><coordinate>ankle_angle_l</coordinate>
 <expression>-20*sin(q)*cosh(qdot/10) + atan(q) - abs(qdot)*0.1 + 2^2^q + erf(q)</expression>
</ExpressionBasedCoordinateForce>
"""


def with_force_elements(model: str | Path, elements: str, out: str | Path) -> Path:
    """Writes to ``out`` a copy of the .osim file ``model`` with the XML ``elements`` added at the
    start of its ForceSet (test side; the file is otherwise unchanged)."""
    text = Path(model).read_text()
    i = text.index("<objects>", text.index("<ForceSet")) + len("<objects>")
    Path(out).write_text(text[:i] + elements + text[i:])
    return Path(out)


def add_contact_spheres(
    model, spheres: list[dict[str, Any]], material: dict[str, float], floor: str = "nm_floor"
) -> None:
    """Adds to an OpenSim ``model`` (subprocess side) a ContactHalfSpace ``floor`` on ground (the
    plane y = 0, normal +y) and, per sphere ``{"name", "body", "location", "radius"}``, a
    ContactSphere and a HuntCrossleyForce ``hc_<name>`` between it and the floor with the same
    ``material`` (``stiffness``, ``dissipation``, ``static_friction``, ``dynamic_friction``,
    ``viscous_friction``, ``transition_velocity``) on both surfaces."""
    import opensim as osim

    model.addContactGeometry(
        osim.ContactHalfSpace(osim.Vec3(0), osim.Vec3(0, 0, -np.pi / 2), model.getGround(), floor)
    )
    m = material
    for sph in spheres:
        body = model.getBodySet().get(sph["body"])
        g = osim.ContactSphere(sph["radius"], osim.Vec3(*sph["location"]), body, sph["name"])
        model.addContactGeometry(g)
        f = osim.HuntCrossleyForce()
        f.setName("hc_" + sph["name"])
        f.addGeometry(sph["name"])
        f.addGeometry(floor)
        f.setStiffness(m["stiffness"])
        f.setDissipation(m["dissipation"])
        f.setStaticFriction(m["static_friction"])
        f.setDynamicFriction(m["dynamic_friction"])
        f.setViscousFriction(m["viscous_friction"])
        f.setTransitionVelocity(m["transition_velocity"])
        model.addForce(f)


def _evaluate_manager(payload: dict[str, Any]) -> dict[str, np.ndarray]:
    import opensim as osim

    osim.Logger.setLevelString("error")
    model = osim.Model(payload["model"])
    cset = model.getCoordinateSet()
    extra = payload.get("contact")
    if extra is not None:
        # Replace the ForceSet by spheres with one HuntCrossleyForce each on a ground plane.
        model.updForceSet().clearAndDestroy()
        model.updControllerSet().clearAndDestroy()
        add_contact_spheres(model, extra["spheres"], extra["material"])
        for name in extra.get("lock", []):
            cset.get(name).setDefaultLocked(True)
    state = model.initSystem()
    names = payload["coordinates"]
    for j, name in enumerate(names):
        cset.get(name).setValue(state, float(payload["q"][0][j]), False)
        cset.get(name).setSpeedValue(state, float(payload["u"][0][j]))
    state.setTime(0.0)
    manager = osim.Manager(model)
    manager.setIntegratorAccuracy(payload["accuracy"])
    manager.initialize(state)
    times = payload["times"]
    q = np.zeros((len(times), len(names)))
    u = np.zeros_like(q)
    com = np.zeros((len(times), 3))
    for k, t in enumerate(times):
        s = manager.integrate(t) if t > 0 else state
        model.realizePosition(s)
        com[k] = model.calcMassCenterPosition(s).to_numpy()
        for j, name in enumerate(names):
            q[k, j] = cset.get(name).getValue(s)
            u[k, j] = cset.get(name).getSpeedValue(s)
    return {"q": q, "u": u, "com": com}


def run_muscle_derivative_oracle(
    model: str | Path,
    state_names: list[str],
    states: np.ndarray,
    excitations: dict[str, float],
    timeout: float = TIMEOUT,
) -> dict[str, np.ndarray]:
    """OpenSim's derivative of whole muscle-driven states (see the module doc): ``states``
    (nstate, ns) by 4.x ``state_names`` (/jointset/J/C/value, /speed, /forceset/M/activation,
    /fiber_length), ``excitations`` muscle -> constant excitation. Returns ``derivatives``
    (nstate, ns) and ``tendon_forces`` (nstate, nm) in the order of ``muscles`` (nm,)."""
    payload = {
        "kind": "muscle_derivative",
        "model": str(Path(model).resolve()),
        "state_names": list(state_names),
        "states": np.atleast_2d(np.asarray(states, dtype=float)).tolist(),
        "excitations": {k: float(v) for k, v in excitations.items()},
    }
    return call_script(
        Path(__file__), payload, "OpenSim muscle derivative", timeout, prefix="nm_oracle_md_"
    )


def muscles_only_with_constant_excitations(model, excitations: dict[str, float]):
    """Switches off every force of an OpenSim ``model`` but its muscles and adds a
    PrescribedController holding ``excitations`` (muscle name -> value); returns the muscle set."""
    import opensim as osim

    for comp in model.getComponentsList():
        force = osim.Force.safeDownCast(comp)
        if force is not None and osim.Muscle.safeDownCast(comp) is None:
            force.set_appliesForce(False)
    ctrl = osim.PrescribedController()
    ctrl.setName("held_excitations")
    muscles = model.getMuscles()
    for name, e in excitations.items():
        ctrl.addActuator(muscles.get(name))
        ctrl.prescribeControlForActuator(name, osim.Constant(float(e)))
    model.addController(ctrl)
    return muscles


def init_state_at_rest(model, q: dict[str, float], locked=()):
    """Locks the coordinates ``locked``, initializes the OpenSim ``model`` and sets each named
    coordinate to ``q[name]`` at zero speed; returns (state, coordinate set)."""
    cset = model.getCoordinateSet()
    for c in locked:
        cset.get(c).setDefaultLocked(True)
    state = model.initSystem()
    for name, v in q.items():
        cset.get(name).setValue(state, v, False)
        cset.get(name).setSpeedValue(state, 0.0)
    return state, cset


def bench_main_arguments(description: str, duration: float):
    """The common command line of the benchmarks that time OpenSim in a worker process:
    --duration, --repeats, --no-opensim, and the hidden --opensim-worker REQUEST ANSWER."""
    import argparse

    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("--duration", type=float, default=duration)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--no-opensim", action="store_true")
    ap.add_argument("--opensim-worker", nargs=2, help=argparse.SUPPRESS)
    return ap


def serve_bench_worker(args, worker) -> bool:
    """If ``args`` ask for the OpenSim worker (``call_script(..., args=("--opensim-worker",))``),
    runs ``worker(request)`` on the request file and writes its answer; returns whether it did."""
    if not args.opensim_worker:
        return False
    request = json.loads(Path(args.opensim_worker[0]).read_text())
    np.savez(args.opensim_worker[1], **worker(request))
    return True


def ask_bench_worker(script: Path, request: dict, label: str, prefix: str):
    """Runs ``script``'s OpenSim worker (``serve_bench_worker``) on ``request``; returns its
    answer, or None after printing why it failed to stderr."""
    import sys

    try:
        return call_script(script, request, label, None, prefix=prefix, args=("--opensim-worker",))
    except RuntimeError as e:
        print(e, file=sys.stderr)
        return None


def save_bench_results(bench_dir: Path, name: str, out: dict) -> Path:
    """Writes a benchmark's results to ``bench_dir/results/<name>-<time>.json``."""
    import time

    res = Path(bench_dir) / "results"
    res.mkdir(exist_ok=True)
    path = res / f"{name}-{time.strftime('%Y%m%d-%H%M%S')}.json"
    path.write_text(json.dumps(out, indent=1))
    return path


def _muscle_derivative(payload: dict[str, Any]) -> dict[str, np.ndarray]:
    import opensim as osim

    osim.Logger.setLevelString("error")
    model = osim.Model(payload["model"])
    # Only the muscles apply forces (as neuromech's muscle-driven dynamics without its hook).
    muscles = muscles_only_with_constant_excitations(model, payload["excitations"])
    state = model.initSystem()
    names = payload["state_names"]
    mnames = [muscles.get(i).getName() for i in range(muscles.getSize())]
    derivs, forces = [], []
    for row in payload["states"]:
        for n, v in zip(names, row, strict=True):
            model.setStateVariableValue(state, n, float(v))
        model.realizeAcceleration(state)
        derivs.append([model.getStateVariableDerivativeValue(state, n) for n in names])
        forces.append([muscles.get(m).getTendonForce(state) for m in mnames])
    return {
        "derivatives": np.array(derivs),
        "tendon_forces": np.array(forces),
        "muscles": np.array(mnames),
    }


def _evaluate_contact(payload: dict[str, Any]) -> dict[str, np.ndarray]:
    import opensim as osim

    osim.Logger.setLevelString("error")
    model = osim.Model(payload["model"])
    state = model.initSystem()
    cset = model.getCoordinateSet()
    forces = []
    for comp in model.getComponentsList():
        for kind in (osim.SmoothSphereHalfSpaceForce, osim.HuntCrossleyForce):
            f = kind.safeDownCast(comp)
            if f is not None:
                forces.append(f)
    labels: list[str] = []
    for f in forces:
        lab = f.getRecordLabels()
        labels += [lab.get(i) for i in range(lab.getSize())]
    q_all = np.asarray(payload["q"], dtype=float)
    u_all = np.asarray(payload["u"], dtype=float)
    values = np.zeros((q_all.shape[0], len(labels)))
    for k in range(q_all.shape[0]):
        s = osim.State(state)
        for i in range(cset.getSize()):
            c = cset.get(i)
            c.setValue(s, c.getDefaultValue(), False)
            c.setSpeedValue(s, 0.0)
        for j, name in enumerate(payload["coordinates"]):
            c = cset.get(name)
            c.setValue(s, float(q_all[k, j]), False)
            c.setSpeedValue(s, float(u_all[k, j]))
        model.realizeDynamics(s)
        row: list[float] = []
        for f in forces:
            v = f.getRecordValues(s)
            row += [v.get(i) for i in range(v.getSize())]
        values[k] = row
    return {"contact_labels": np.array(labels, dtype=str), "contact_values": values}


def _evaluate(payload: dict[str, Any]) -> dict[str, np.ndarray]:
    import opensim as osim

    osim.Logger.setLevelString("error")
    model = osim.Model(payload["model"])
    # Gravity is the only applied force: drop the ForceSet (muscles, contact, actuators; this also
    # spares their property checks, e.g. 3.x Thelen2003Muscle minimum_activation < 0.01 that 4.6
    # rejects) and the controllers that drive it; switch off any force kept elsewhere.
    model.updForceSet().clearAndDestroy()
    model.updControllerSet().clearAndDestroy()
    cset = model.getCoordinateSet()
    for i in range(cset.getSize()):
        c = cset.get(i)
        c.setDefaultLocked(False)
        c.setDefaultClamped(False)
        c.setDefaultIsPrescribed(False)
    state = model.initSystem()
    for comp in model.getComponentsList():
        force = osim.Force.safeDownCast(comp)
        if force is not None:
            force.setAppliesForce(state, False)
    matter = model.getMatterSubsystem()

    os_coords = [cset.get(i).getName() for i in range(cset.getSize())]
    bodies = model.getBodySet()
    body_names = [bodies.get(i).getName() for i in range(bodies.getSize())]
    mset = model.getMarkerSet()
    marker_names = [mset.get(i).getName() for i in range(mset.getSize())]
    nq, nu = state.getNQ(), state.getNU()
    # Ball and Free joints use Euler angles, but Simbody keeps their unused 4th quaternion slot:
    # nq may exceed the number of coordinates; nu may not.
    if nu != len(os_coords) or nq < nu:
        raise RuntimeError(f"{len(os_coords)} coordinates but nq = {nq}, nu = {nu}")

    # Name -> Q index and U index, found by probing: distinct values per coordinate.
    probe = osim.State(state)
    for i, name in enumerate(os_coords):
        cset.get(name).setValue(probe, 0.001 * (i + 1), False)
        cset.get(name).setSpeedValue(probe, 0.001 * (i + 1))
    qv, uv = probe.getQ().to_numpy(), probe.getU().to_numpy()
    q_index, u_index = {}, {}
    for i, name in enumerate(os_coords):
        q_index[name] = int(np.flatnonzero(np.isclose(qv, 0.001 * (i + 1), rtol=0, atol=1e-12))[0])
        u_index[name] = int(np.flatnonzero(np.isclose(uv, 0.001 * (i + 1), rtol=0, atol=1e-12))[0])
    if len(set(q_index.values())) != nu or sorted(u_index.values()) != list(range(nu)):
        raise RuntimeError("the coordinates do not map one-to-one onto the state's q and u")

    req = list(payload["coordinates"])
    unknown = [c for c in req if c not in q_index]
    if unknown:
        raise RuntimeError(f"coordinates not in the OpenSim model: {unknown}")
    cols = np.array([u_index[c] for c in req], dtype=int)
    q_all = np.asarray(payload["q"], dtype=float)
    u_all = np.asarray(payload["u"], dtype=float)
    ud_all = np.asarray(payload["udot"], dtype=float)
    npose, n = q_all.shape

    markers = np.zeros((npose, len(marker_names), 3))
    origins = np.zeros((npose, len(body_names), 3))
    com = np.zeros((npose, 3))
    mass = np.zeros((npose, n, n))
    bias = np.zeros((npose, n))
    bias_gravity = np.zeros((npose, n))
    tau = np.zeros((npose, n))

    solver = osim.InverseDynamicsSolver(model)
    nb = bodies.getSize() + 1  # mobilized bodies: ground and one per body
    zero_bf = osim.VectorOfSpatialVec(nb, osim.SpatialVec(osim.Vec3(0), osim.Vec3(0)))
    zero_mf = osim.Vector(nu, 0.0)
    Msb = osim.Matrix()
    for k in range(npose):
        s = osim.State(state)
        for name in os_coords:  # unnamed coordinates: default value, at rest
            c = cset.get(name)
            c.setValue(s, c.getDefaultValue(), False)
            c.setSpeedValue(s, 0.0)
        for j, name in enumerate(req):
            c = cset.get(name)
            c.setValue(s, float(q_all[k, j]), False)
            c.setSpeedValue(s, float(u_all[k, j]))
        qs, us = s.getQ().to_numpy(), s.getU().to_numpy()
        for j, name in enumerate(req):
            if qs[q_index[name]] != q_all[k, j] or us[u_index[name]] != u_all[k, j]:
                raise RuntimeError(f"pose {k}: OpenSim did not take the value of {name}")
        model.realizeVelocity(s)
        for i in range(len(marker_names)):
            markers[k, i] = mset.get(i).getLocationInGround(s).to_numpy()
        for i in range(len(body_names)):
            origins[k, i] = bodies.get(i).getPositionInGround(s).to_numpy()
        com[k] = model.calcMassCenterPosition(s).to_numpy()
        matter.calcM(s, Msb)
        mass[k] = Msb.to_numpy()[np.ix_(cols, cols)]
        res = osim.Vector(nu, 0.0)
        matter.calcResidualForceIgnoringConstraints(s, zero_mf, zero_bf, osim.Vector(nu, 0.0), res)
        bias[k] = res.to_numpy()[cols]
        # OpenSim's own inverse dynamics: residual with the system's applied forces (gravity).
        model.realizeDynamics(s)
        udot = osim.Vector(nu, 0.0)
        bias_gravity[k] = solver.solve(s, udot).to_numpy()[cols]
        for j in range(n):
            udot.set(int(cols[j]), float(ud_all[k, j]))
        tau[k] = solver.solve(s, udot).to_numpy()[cols]

    return {
        "coordinate_names": np.array(os_coords, dtype=str),
        "body_names": np.array(body_names, dtype=str),
        "marker_names": np.array(marker_names, dtype=str),
        "markers": markers,
        "body_origins": origins,
        "com": com,
        "M": mass,
        "bias": bias,
        "bias_gravity": bias_gravity,
        "tau": tau,
    }


def _timed_run(tool, what: str) -> dict[str, np.ndarray]:
    """Runs an OpenSim tool: ``wall_s`` (1,), the wall time of ``tool.run()``; raises
    RuntimeError when it returns false."""
    import time

    t = time.perf_counter()
    if not tool.run():
        raise RuntimeError(f"{what}.run() returned false")
    return {"wall_s": np.array([time.perf_counter() - t])}


def _ik_tool(payload: dict[str, Any]) -> dict[str, np.ndarray]:
    import opensim as osim

    osim.Logger.setLevelString("error")
    model = osim.Model(payload["model"])
    tool = osim.InverseKinematicsTool(payload["setup"])
    tool.setModel(model)
    tool.setMarkerDataFileName(payload["trc"])
    tool.setStartTime(payload["t0"])
    tool.setEndTime(payload["t1"])
    tool.setResultsDir(str(Path(payload["out"]).parent))
    tool.setOutputMotionFileName(payload["out"])
    tool.set_report_errors(False)
    return _timed_run(tool, "InverseKinematicsTool")


def _id_tool(payload: dict[str, Any]) -> dict[str, np.ndarray]:
    import opensim as osim

    osim.Logger.setLevelString("error")
    model = osim.Model(payload["model"])
    model.initSystem()
    tool = osim.InverseDynamicsTool()
    tool.setModel(model)
    tool.setCoordinatesFileName(payload["coordinates"])
    tool.setExternalLoadsFileName(payload["loads"])
    tool.setLowpassCutoffFrequency(payload["lowpass"])
    tool.setStartTime(payload["t0"])
    tool.setEndTime(payload["t1"])
    excluded = osim.ArrayStr()
    excluded.append("Muscles")
    tool.setExcludedForces(excluded)
    tool.setResultsDir(payload["out_dir"])
    tool.setOutputGenForceFileName("id.sto")
    return _timed_run(tool, "InverseDynamicsTool")


def _so_tool(payload: dict[str, Any]) -> dict[str, np.ndarray]:
    import opensim as osim

    osim.Logger.setLevelString("error")
    a = payload
    t0, t1 = a["t0"], a["t1"]
    options = ""
    if a.get("in_degrees") is not None:
        options += f"<in_degrees>{'true' if a['in_degrees'] else 'false'}</in_degrees>"
    if a.get("tolerance") is not None:
        options += (
            f"<optimizer_convergence_criterion>{a['tolerance']}</optimizer_convergence_criterion>"
        )
    if a.get("max_iterations") is not None:
        options += f"<optimizer_max_iterations>{a['max_iterations']}</optimizer_max_iterations>"
    setup = f"""<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000"><AnalyzeTool name="so">
 <model_file>{a["model"]}</model_file>
 <replace_force_set>false</replace_force_set>
 <force_set_files>{a["actuators"]}</force_set_files>
 <results_directory>{a["out_dir"]}</results_directory>
 <initial_time>{t0}</initial_time><final_time>{t1}</final_time>
 <AnalysisSet name="Analyses"><objects>
  <StaticOptimization name="StaticOptimization">
   <on>true</on><start_time>{t0}</start_time><end_time>{t1}</end_time>
   <step_interval>{a["step_interval"]}</step_interval>{options}
   <use_model_force_set>true</use_model_force_set>
   <activation_exponent>2</activation_exponent>
   <use_muscle_physiology>{"true" if a["physiology"] else "false"}</use_muscle_physiology>
  </StaticOptimization>
 </objects></AnalysisSet>
 <external_loads_file>{a["loads"]}</external_loads_file>
 <coordinates_file>{a["coordinates"]}</coordinates_file>
 <lowpass_cutoff_frequency_for_coordinates>{a["lowpass"]}</lowpass_cutoff_frequency_for_coordinates>
</AnalyzeTool></OpenSimDocument>
"""
    path = Path(a["out_dir"]) / "setup_so.xml"
    path.write_text(setup)
    tool = osim.AnalyzeTool(str(path))
    return _timed_run(tool, "AnalyzeTool")


def _main(argv: list[str]) -> int:
    if len(argv) != 3:
        print(f"usage: {argv[0]} REQUEST.json ANSWER.npz", file=sys.stderr)
        return 2
    payload = json.loads(Path(argv[1]).read_text())
    kinds = {
        "forward": _forward,
        "muscle_timing": _muscle_timing,
        "manager": _evaluate_manager,
        "contact": _evaluate_contact,
        "muscle_derivative": _muscle_derivative,
        "ik_tool": _ik_tool,
        "id_tool": _id_tool,
        "so_tool": _so_tool,
    }
    out = kinds.get(payload.get("kind"), _evaluate)(payload)
    np.savez(argv[2], **out)
    return 0


if __name__ == "__main__":
    sys.exit(_main(sys.argv))
