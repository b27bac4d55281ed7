#!/usr/bin/env python
"""Multibody benchmark: neuromech against OpenSim's Python API on the same poses.

Usage::

    .venv/bin/python bench/bench_multibody.py [--model PATH] [--repeats N] [--poses P] [--seed S]
                                              [--rounds R] [--station-body NAME] [--no-opensim]

For six quantities (mass matrix, all marker positions, CoM Jacobian, one station Jacobian,
inverse dynamics, forward dynamics) at P seeded random poses/speeds/accelerations, it prints the
median time per call and its interquartile range in three columns:

  (a) the neuromech C++ kernel, timed in a tight C++ loop (``_core._bench_multibody``),
  (b) the neuromech Python call (the ``Model`` methods),
  (c) OpenSim's Python calls for the same quantity,

and the ratios OpenSim/neuromech for (a) and (b). Every timed call, in every column, sets the
state (q, or q and u) before computing -- neuromech runs its own forward kinematics on its
rigid-body tree, OpenSim realizes Simbody's stages -- so nothing is reused from a previous call. OpenSim (which bundles Simbody 3.9) and neuromech._core (Debian's Simbody 3.7) are
never imported in one process: the OpenSim side runs in a subprocess of the same interpreter
(this file with ``--opensim-worker``, kept alive for the run), which returns its timings and
results as JSON lines. The N sweeps over the poses are split into R rounds, each running (c), (a),
(b) in turn, so that the machine's speed changes hit all columns alike; the ratios are taken per
round. The results of both tools are compared at every pose, and everything is written to
``bench/results/bench_multibody-<time>.json``.
"""

from __future__ import annotations

import argparse
import gc
import json
import os
import platform
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
REPLY = "@@bench_multibody@@ "  # prefix of the worker's replies on its stdout
ROOT = HERE.parent

# (key, label) in table order.
QUANTITIES = [
    ("mass_matrix", "mass matrix M"),
    ("marker_positions", "all marker positions"),
    ("com_jacobian", "CoM Jacobian"),
    ("station_jacobian", "station Jacobian"),
    ("inverse_dynamics", "inverse dynamics"),
    ("forward_dynamics", "forward dynamics (tau=0)"),
]


# --------------------------------------------------------------------------------------------
# Timing shared by the neuromech side and the OpenSim worker.


def _noop(*args):
    return None


def time_interleaved(calls: dict, repeats: int) -> dict:
    """Times each call once per pose, `repeats` sweeps over the poses after one warm-up sweep.

    ``calls`` maps a name to (function, [args for pose 0, args for pose 1, ...]). One sample is
    one call (perf_counter_ns around it); the kernels are interleaved per sweep so that machine
    noise spreads evenly over them. The garbage collector is off while timing (as in timeit).
    Returns name -> list of samples [ns].
    """
    pc = time.perf_counter_ns
    for fn, args in calls.values():
        for a in args:
            fn(*a)
    out = {name: [] for name in calls}
    gc_was_enabled = gc.isenabled()
    gc.disable()
    try:
        for _ in range(repeats):
            for name, (fn, args) in calls.items():
                app = out[name].append
                for a in args:
                    t0 = pc()
                    fn(*a)
                    t1 = pc()
                    app(t1 - t0)
    finally:
        if gc_was_enabled:
            gc.enable()
    return out


def stats(samples_ns) -> dict:
    s = np.asarray(samples_ns, dtype=float)
    q25, med, q75 = np.percentile(s, [25, 50, 75])
    return {
        "median_ns": float(med),
        "q25_ns": float(q25),
        "q75_ns": float(q75),
        "min_ns": float(s.min()),
        "count": int(s.size),
    }


# --------------------------------------------------------------------------------------------
# OpenSim side (subprocess): never imports neuromech.


def _reply(obj) -> None:
    sys.stdout.write(REPLY + json.dumps(obj) + "\n")
    sys.stdout.flush()


def opensim_worker(in_path: str) -> int:
    """Sets up OpenSim, replies with its results at every pose, then answers ``time N`` lines
    on stdin with N timing sweeps (raw samples) until ``quit``."""
    import opensim as osim

    osim.Logger.setLevelString("Off")
    job = json.loads(Path(in_path).read_text())
    names = job["coordinate_names"]
    Q, U, A = (np.asarray(job[k], dtype=float) for k in ("q", "u", "qdd"))
    P = Q.shape[0]

    t = time.perf_counter()
    model = osim.Model(job["model"])
    notes = []
    # neuromech has no muscles or other force elements yet: empty the ForceSet so that both tools
    # compute the same thing (gravity is kept: it is the Model's own Simbody force, not in the set).
    nforces = model.getForceSet().getSize()
    model.updForceSet().clearAndDestroy()
    notes.append(f"ForceSet emptied ({nforces} elements removed); gravity kept")
    cs = model.getCoordinateSet()
    for i in range(cs.getSize()):
        if cs.get(i).get_locked():
            cs.get(i).set_locked(False)
            notes.append(f"coordinate {cs.get(i).getName()} unlocked")
    s = model.initSystem()
    load_s = time.perf_counter() - t
    matter = model.getMatterSubsystem()
    nq, nu = s.getNQ(), s.getNU()
    if nq != len(names) or nu != len(names):
        raise SystemExit(f"OpenSim has nq={nq}, nu={nu}; neuromech has {len(names)} coordinates")

    # Map neuromech's q order to OpenSim's State order: write 0..n-1 into Q and U and read each
    # coordinate back by name.
    s.setQ(osim.Vector.createFromMat(np.arange(nq, dtype=float)))
    s.setU(osim.Vector.createFromMat(np.arange(nu, dtype=float)))
    qpos = np.array([int(round(cs.get(n).getValue(s))) for n in names])
    upos = np.array([int(round(cs.get(n).getSpeedValue(s))) for n in names])
    if sorted(qpos) != list(range(nq)) or sorted(upos) != list(range(nu)):
        raise SystemExit("could not map coordinates to OpenSim's state")

    def to_os(x, pos):
        y = np.empty_like(x)
        y[pos] = x
        return y

    Qo = [np.ascontiguousarray(to_os(Q[k], qpos)) for k in range(P)]
    Uo = [np.ascontiguousarray(to_os(U[k], upos)) for k in range(P)]
    Ao = [np.ascontiguousarray(to_os(A[k], upos)) for k in range(P)]

    Vector = osim.Vector
    realize_position = model.realizePosition
    realize_velocity = model.realizeVelocity
    set_q, set_u = s.setQ, s.setU

    M = osim.Matrix()

    def mass_matrix(q):
        set_q(Vector.createFromMat(q))
        realize_position(s)
        matter.calcM(s, M)
        return M

    ms = model.getMarkerSet()
    markers = [ms.get(i) for i in range(ms.getSize())]
    marker_names = [mk.getName() for mk in markers]

    def marker_positions(q):
        set_q(Vector.createFromMat(q))
        realize_position(s)
        return [mk.getLocationInGround(s) for mk in markers]

    bs = model.getBodySet()
    bodies = osim.SimTKArrayMobilizedBodyIndex()
    stations = osim.SimTKArrayVec3()
    masses = []
    for i in range(bs.getSize()):
        b = bs.get(i)
        if b.getMass() == 0:
            continue
        bodies.push_back(b.getMobilizedBodyIndex())
        stations.push_back(b.getMassCenter())
        masses.append(b.getMass())
    w = np.asarray(masses) / np.sum(masses)
    nbm = len(masses)
    JS = osim.Matrix()

    def com_jacobian(q):
        set_q(Vector.createFromMat(q))
        realize_position(s)
        matter.calcStationJacobian(s, bodies, stations, JS)
        return (w @ JS.to_numpy().reshape(nbm, 3 * nu)).reshape(3, nu)

    sb = bs.get(job["station_body"])
    sb_index, sb_station = sb.getMobilizedBodyIndex(), sb.getMassCenter()
    J = osim.Matrix()

    def station_jacobian(q):
        set_q(Vector.createFromMat(q))
        realize_position(s)
        matter.calcStationJacobian(s, sb_index, sb_station, J)
        return J

    ids = osim.InverseDynamicsSolver(model)

    def inverse_dynamics(q, u, a):
        set_q(Vector.createFromMat(q))
        set_u(Vector.createFromMat(u))
        return ids.solve(s, Vector.createFromMat(a))  # realizes Dynamics itself

    realize_acceleration = model.realizeAcceleration

    def forward_dynamics(q, u):
        # No forces but gravity (the ForceSet is empty): udot = M^-1 (-b - g).
        set_q(Vector.createFromMat(q))
        set_u(Vector.createFromMat(u))
        realize_acceleration(s)
        return s.getUDot()

    def set_position(q):
        set_q(Vector.createFromMat(q))
        realize_position(s)

    def set_state(q, u):
        set_q(Vector.createFromMat(q))
        set_u(Vector.createFromMat(u))
        realize_velocity(s)

    # Results at every pose, in neuromech's order, for the comparison (not timed).
    ix = np.ix_(upos, upos)
    res = {k: [] for k, _ in QUANTITIES}
    for k in range(P):
        res["mass_matrix"].append(mass_matrix(Qo[k]).to_numpy()[ix].tolist())
        res["marker_positions"].append([[p[0], p[1], p[2]] for p in marker_positions(Qo[k])])
        res["com_jacobian"].append(com_jacobian(Qo[k])[:, upos].tolist())
        res["station_jacobian"].append(station_jacobian(Qo[k]).to_numpy()[:, upos].tolist())
        res["inverse_dynamics"].append(
            inverse_dynamics(Qo[k], Uo[k], Ao[k]).to_numpy()[upos].tolist()
        )
        res["forward_dynamics"].append(forward_dynamics(Qo[k], Uo[k]).to_numpy()[upos].tolist())

    qa = [(q,) for q in Qo]
    calls = {
        "timer_overhead": (_noop, qa),
        "set_position": (set_position, qa),
        "set_state": (set_state, list(zip(Qo, Uo))),
        "mass_matrix": (mass_matrix, qa),
        "marker_positions": (marker_positions, qa),
        "com_jacobian": (com_jacobian, qa),
        "station_jacobian": (station_jacobian, qa),
        "inverse_dynamics": (inverse_dynamics, list(zip(Qo, Uo, Ao))),
        "forward_dynamics": (forward_dynamics, list(zip(Qo, Uo))),
    }
    simbody = sorted(p.name for p in Path(osim.__file__).parent.glob("libSimTKsimbody.so.*"))
    _reply(
        {
            "results": res,
            "marker_names": marker_names,
            "versions": {
                "opensim": getattr(osim, "__version__", "?"),
                "opensim_build": osim.GetVersionAndDate(),
                "opensim_compiler": osim.GetCompilerVersion(),
                "opensim_simbody": simbody[-1].replace("libSimTKsimbody.so.", "")
                if simbody
                else "?",
            },
            "notes": notes,
            "load_s": load_s,
        }
    )
    for line in sys.stdin:
        cmd = line.split()
        if not cmd or cmd[0] == "quit":
            break
        if cmd[0] == "time":
            _reply({"samples": time_interleaved(calls, int(cmd[1]))})
    return 0


class OpenSimWorker:
    """The OpenSim side in a subprocess of the same interpreter, kept alive between rounds."""

    def __init__(self, job: dict, tmp: Path):
        jin = tmp / "job.json"
        jin.write_text(json.dumps(job))
        self.err = open(tmp / "stderr.txt", "w+")
        self.proc = subprocess.Popen(
            [sys.executable, str(Path(__file__).resolve()), "--opensim-worker", str(jin)],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=self.err,
            text=True,
            bufsize=1,
        )
        self.setup = self._read()

    def _read(self) -> dict:
        for line in self.proc.stdout:
            if line.startswith(REPLY):
                return json.loads(line[len(REPLY) :])
        self.err.seek(0)
        raise RuntimeError("the OpenSim worker failed:\n" + self.err.read()[-3000:])

    def time(self, sweeps: int) -> dict:
        self.proc.stdin.write(f"time {sweeps}\n")
        self.proc.stdin.flush()
        return self._read()["samples"]

    def close(self) -> None:
        try:
            self.proc.stdin.write("quit\n")
            self.proc.stdin.close()
        except OSError:
            pass
        self.proc.wait(timeout=30)
        self.err.close()


# --------------------------------------------------------------------------------------------
# Main (neuromech side).

INCLUDES = {
    "mass_matrix": (
        "setPosition(q) [forward kinematics of neuromech's rigid-body tree: body transforms, "
        "motion subspaces, inertias in ground] + computeMassMatrix (composite-rigid-body "
        "algorithm)",
        "Model.mass_matrix(q): numpy->Eigen, the same kernel, a new (nu,nu) numpy array",
        "State.setQ(Vector.createFromMat(q)); Model.realizePosition(s); matter.calcM(s, M) "
        "into a reused Matrix",
    ),
    "marker_positions": (
        "setPosition(q) + computeMarkerPositions (p_B + R_B r per marker)",
        "Model.marker_positions(q) -> (num_markers, 3) numpy array",
        "setQ; realizePosition; marker.getLocationInGround(s) for every marker (a list of Vec3)",
    ),
    "com_jacobian": (
        "setPosition(q) + computeCenterOfMass (CoM position and its 3 x nu Jacobian)",
        "Model.center_of_mass_jacobian(q) -> (3, nu) numpy array",
        "setQ; realizePosition; matter.calcStationJacobian(s, all bodies, their mass centers, JS) "
        "[3 nb x nu]; JS.to_numpy(); mass-weighted sum with numpy -> (3, nu)",
    ),
    "station_jacobian": (
        "setPosition(q) + calcStationJacobian(body, its mass center) -> 3 x nu",
        "Model.station_jacobian(q, body index, mass center) -> (3, nu) numpy array",
        "setQ; realizePosition; matter.calcStationJacobian(s, mobod, mass center, J) "
        "into a reused Matrix",
    ),
    "inverse_dynamics": (
        "setState(q, u) [forward kinematics, body velocities and bias accelerations] + "
        "computeInverseDynamics(qdd) (recursive Newton-Euler with gravity)",
        "Model.inverse_dynamics(q, u, qdd) -> (nu,) numpy array",
        "setQ; setU; InverseDynamicsSolver.solve(s, Vector(qdd)) (realizes Dynamics, gravity only, "
        "calcResidualForceIgnoringConstraints)",
    ),
    "forward_dynamics": (
        "setState(q, u) + computeForwardDynamics(tau = 0) (one RNEA for b + g, mass matrix by "
        "the CRBA, its sparse L^T D L factorization and solve)",
        "Model.forward_dynamics(q, u, zeros) -> (nu,) numpy array",
        "setQ; setU; Model.realizeAcceleration(s) (Simbody's O(n) articulated-body forward "
        "dynamics, gravity only); s.getUDot()",
    ),
}


def machine_info() -> dict:
    cpu = platform.processor() or "?"
    physical = None
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name") and cpu in ("?", "", platform.machine()):
                cpu = line.split(":", 1)[1].strip()
            if line.startswith("cpu cores") and physical is None:
                physical = int(line.split(":", 1)[1])
    except OSError:
        pass
    info = {
        "cpu": cpu,
        "logical_cpus": os.cpu_count(),
        "cores_per_socket": physical,
        "usable_cpus": len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None,
        "platform": platform.platform(),
        "python": platform.python_version(),
    }
    return info


def debian_simbody() -> str:
    try:
        r = subprocess.run(
            ["dpkg-query", "-W", "-f=${Version}", "libsimbody-dev"],
            capture_output=True,
            text=True,
            timeout=10,
        )
        return r.stdout.strip() or "?"
    except (OSError, subprocess.SubprocessError):
        return "?"


def random_states(model, poses: int, seed: int):
    """Poses uniformly within the coordinate ranges (clipped to [-pi, pi] for angles and to
    [-1, 1] m for translations), speeds ~ N(0, 1), accelerations ~ N(0, 10^2)."""
    rng = np.random.default_rng(seed)
    rot = np.asarray(model.coordinate_is_rotational)
    lim = np.where(rot, np.pi, 1.0)
    lo = np.maximum(np.asarray(model.range_min), -lim)
    hi = np.minimum(np.asarray(model.range_max), lim)
    Q = lo + (hi - lo) * rng.random((poses, model.nq))
    U = rng.standard_normal((poses, model.nu))
    A = 10.0 * rng.standard_normal((poses, model.nu))
    return Q, U, A


def fmt_us(st: dict | None) -> str:
    """'median [q25..q75]' in microseconds, or '' when there is no measurement."""
    if st is None:
        return ""

    def f(ns):
        if ns < 1e3:
            return f"{ns / 1e3:.3f}"
        return f"{ns / 1e3:.3g}" if ns < 1e5 else f"{ns / 1e3:.0f}"

    return f"{f(st['median_ns'])} [{f(st['q25_ns'])}..{f(st['q75_ns'])}]"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument(
        "--model",
        help="an .osim file (default: gait2392 subject01_simbody.osim in the shared data)",
    )
    p.add_argument(
        "--repeats", type=int, default=50, help="sweeps over the poses per quantity (default 50)"
    )
    p.add_argument("--poses", type=int, default=100, help="number of random poses (default 100)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument(
        "--station-body", default="calcn_r", help="body whose mass center is the station"
    )
    p.add_argument("--no-opensim", action="store_true", help="skip column (c)")
    p.add_argument(
        "--out", help="JSON output path (default bench/results/bench_multibody-<time>.json)"
    )
    p.add_argument(
        "--rounds",
        type=int,
        default=25,
        help="split the sweeps into this many rounds alternating the three columns (default 25)",
    )
    p.add_argument("--opensim-worker", metavar="JOB", help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.opensim_worker:
        return opensim_worker(args.opensim_worker)
    if args.repeats < 1 or args.poses < 1 or args.rounds < 1:
        p.error("--repeats, --poses and --rounds must be >= 1")

    import neuromech as nm
    from neuromech import _core

    t_start = time.perf_counter()
    load_start = os.getloadavg()
    model_path = (
        Path(args.model)
        if args.model
        else (nm.shared_data_dir() / "opensim" / "gait2392" / "subject01_simbody.osim")
    )
    if not model_path.is_file():
        print(
            f"bench_multibody: model not found: {model_path} "
            "(use --model or set NEUROMECH_SHARED_DATA)",
            file=sys.stderr,
        )
        return 2
    model = nm.load_model(model_path, strict=False)
    body = args.station_body
    station = model.body_mass_center(body)
    Q, U, A = random_states(model, args.poses, args.seed)
    P = args.poses

    machine = machine_info()
    print(f"neuromech multibody benchmark: {model_path}")
    print(
        f"  model '{model.name}': {model.nq} DoF, {model.num_bodies - 1} bodies, "
        f"{len(model.marker_names)} markers; {P} random poses (seed {args.seed}), "
        f"{args.repeats} sweeps in {min(args.rounds, args.repeats)} rounds "
        f"-> {P * args.repeats} calls per cell"
    )
    print(
        f"  machine: {machine['cpu']}, {machine['logical_cpus']} logical CPUs "
        f"({machine['usable_cpus']} usable), {machine['platform']}"
    )
    print(
        f"  load average at start: {load_start[0]:.2f} {load_start[1]:.2f} {load_start[2]:.2f}",
        flush=True,
    )

    # (b) neuromech Python calls (the Model methods, bound once).
    qa = [(Q[k].copy(),) for k in range(P)]
    bi = model.body_index(body)
    calls = {
        "timer_overhead": (_noop, qa),
        "mass_matrix": (model.mass_matrix, qa),
        "marker_positions": (model.marker_positions, qa),
        "com_jacobian": (model.center_of_mass_jacobian, qa),
        "station_jacobian": (
            model.station_jacobian,
            [(Q[k].copy(), bi, station) for k in range(P)],
        ),
        "inverse_dynamics": (
            model.inverse_dynamics,
            [(Q[k].copy(), U[k].copy(), A[k].copy()) for k in range(P)],
        ),
        "forward_dynamics": (
            model.forward_dynamics,
            [(Q[k].copy(), U[k].copy(), np.zeros(model.nu)) for k in range(P)],
        ),
    }

    # The three columns are timed in alternating rounds, (c) (a) (b), so that a busy spell of the
    # machine affects all of them alike; samples are pooled over the rounds.
    rounds = min(args.rounds, args.repeats)
    sweeps = [
        args.repeats // rounds + (1 if r < args.repeats % rounds else 0) for r in range(rounds)
    ]
    sa, sb, sc = {}, {}, {}
    ra, rb, rc = {}, {}, {}  # per-round medians, for paired ratios
    cpp = None
    os_out = None
    with tempfile.TemporaryDirectory(prefix="nm_bench_") as tmp:
        worker = None
        if not args.no_opensim:
            try:
                worker = OpenSimWorker(
                    {
                        "model": str(model_path),
                        "coordinate_names": list(model.coordinate_names),
                        "q": Q.tolist(),
                        "u": U.tolist(),
                        "qdd": A.tolist(),
                        "station_body": body,
                    },
                    Path(tmp),
                )
            except RuntimeError as e:
                print(f"bench_multibody: {e}", file=sys.stderr)
                return 1
            os_out = worker.setup
        try:
            for n in sweeps:
                if worker:
                    for k, v in worker.time(n).items():
                        sc.setdefault(k, []).extend(v)
                        rc.setdefault(k, []).append(float(np.median(v)))
                cpp = _core._bench_multibody(model, Q, U, n, A, body, keep_samples=True)
                for k, v in cpp["kernels"].items():
                    sa.setdefault(k, []).extend(v["samples_ns"])
                    ra.setdefault(k, []).append(v["median_ns"])
                for k, v in time_interleaved(calls, n).items():
                    sb.setdefault(k, []).extend(v)
                    rb.setdefault(k, []).append(float(np.median(v)))
        finally:
            if worker:
                worker.close()
    a = {k: stats(v) for k, v in sa.items()}
    b = {k: stats(v) for k, v in sb.items()}
    c = {k: stats(v) for k, v in sc.items()}

    # Same numbers? neuromech (Python calls) against OpenSim at every pose.
    diffs = {}
    if os_out is not None:
        res = os_out["results"]
        mk_index = [os_out["marker_names"].index(n) for n in model.marker_names]
        for k in range(P):
            q, u, qdd = Q[k], U[k], A[k]
            ours = {
                "mass_matrix": model.mass_matrix(q),
                "marker_positions": model.marker_positions(q),
                "com_jacobian": model.center_of_mass_jacobian(q),
                "station_jacobian": model.station_jacobian(q, body, station),
                "inverse_dynamics": model.inverse_dynamics(q, u, qdd),
                "forward_dynamics": model.forward_dynamics(q, u, np.zeros(model.nu)),
            }
            # Forward dynamics is ill-conditioned at extreme poses (cond(M) up to ~1e9 here): the
            # two tools' qdd differ by about eps cond(M) |qdd|; both solve M qdd + b + g = 0 to
            # rounding, which the residuals of the equations of motion (neuromech's ID) show.
            ev = np.linalg.eigvalsh(model.mass_matrix(q))
            fd_os = np.asarray(res["forward_dynamics"][k])
            fdr = diffs.setdefault("_fd_residual", {"neuromech": 0.0, "opensim": 0.0, "cond": 0.0})
            fdr["neuromech"] = max(
                fdr["neuromech"],
                float(np.max(np.abs(model.inverse_dynamics(q, u, ours["forward_dynamics"])))),
            )
            fdr["opensim"] = max(
                fdr["opensim"], float(np.max(np.abs(model.inverse_dynamics(q, u, fd_os))))
            )
            fdr["cond"] = max(fdr["cond"], float(ev.max() / ev.min()))
            for key, val in ours.items():
                ref = np.asarray(res[key][k])
                if key == "marker_positions":
                    ref = ref[mk_index]
                d = float(np.max(np.abs(val - ref)))
                scale = float(np.max(np.abs(ref)))
                cur = diffs.setdefault(key, {"max_abs": 0.0, "max_ref": 0.0})
                cur["max_abs"] = max(cur["max_abs"], d)
                cur["max_ref"] = max(cur["max_ref"], scale)

    load_end = os.getloadavg()

    # Table.
    units = {
        "mass_matrix": "kg m^2",
        "marker_positions": "m",
        "com_jacobian": "m",
        "station_jacobian": "m",
        "inverse_dynamics": "N m",
        "forward_dynamics": "1/s^2",
    }
    w = 26
    print()
    print("median time per call in microseconds [interquartile range]; every call sets the state")
    print("(neuromech: its own forward kinematics; OpenSim: realize). c/a, c/b: OpenSim/neuromech,")
    print("median over rounds of the ratio of the round medians (the columns alternate within each")
    print("round)")
    hdr = (
        f"{'quantity':<{w}} {'(a) C++ kernel':>20} {'(b) neuromech Python':>20} "
        f"{'(c) OpenSim Python':>20} {'c/a':>5} {'c/b':>5}  max|nm-OpenSim|"
    )
    rule = "-" * len(hdr)
    print(hdr)
    print(rule)
    rows = {}

    def line(label, sa_, sb_, sc_, tail=""):
        return (
            f"{label:<{w}} {fmt_us(sa_):>20} {fmt_us(sb_):>20} {fmt_us(sc_):>20}" + tail
        ).rstrip()

    for key, label in QUANTITIES:
        lab = label + (f" ({body})" if key == "station_jacobian" else "")
        # Ratios paired by round (the three columns of one round ran within about a second),
        # then the median over rounds: robust to the machine's speed changing between rounds.
        ca = float(np.median(np.divide(rc[key], ra[key]))) if c else None
        cb = float(np.median(np.divide(rc[key], rb[key]))) if c else None
        diff = diffs.get(key)
        dtxt = f"{diff['max_abs']:.1e} {units[key]}" if diff else "-"
        rat = f" {(f'{ca:.1f}' if ca else '-'):>5} {(f'{cb:.1f}' if cb else '-'):>5}  {dtxt}"
        print(line(lab, a[key], b[key], c.get(key), rat))
        rows[key] = {
            "label": lab,
            "a_cpp": a[key],
            "b_python": b[key],
            "c_opensim": c.get(key),
            "round_medians_ns": {"a": ra[key], "b": rb[key], "c": rc.get(key)},
            "ratio_c_over_a": ca,
            "ratio_c_over_b": cb,
            "max_abs_diff": diff,
            "includes": dict(zip(("a", "b", "c"), INCLUDES[key])),
        }
    print(rule)
    print(line("only set q (position kin.)", a["set_position"], None, c.get("set_position")))
    print(line("only set q,u (velocity kin.)", a["set_state"], None, c.get("set_state")))
    for key, label in (
        ("bias_and_gravity", "b + g (C++ only)"),
        ("frame_jacobian", f"frame Jacobian ({body}, C++)"),
    ):
        if key in a:
            print(line(label, a[key], None, None))
    print(line("timer overhead", a["timer_overhead"], b["timer_overhead"], c.get("timer_overhead")))
    if "_fd_residual" in diffs:
        fdr = diffs["_fd_residual"]
        print(
            f"forward dynamics: max cond(M) {fdr['cond']:.1e} at these poses; residual "
            f"max|M qdd + b + g| {fdr['neuromech']:.1e} N m for neuromech's qdd, "
            f"{fdr['opensim']:.1e} N m for OpenSim's"
        )

    def para(text, indent):
        print(textwrap.fill(text, 100, initial_indent=indent, subsequent_indent=indent + "    "))

    print()
    print("What each timed call includes (q, u, qdd: numpy arrays prepared before timing):")
    for key, label in QUANTITIES:
        print(f"  {label}:")
        for col, text in zip("abc", INCLUDES[key]):
            para(f"({col}) {text}", "    ")
    para(
        "(a) is timed per call with std::chrono::steady_clock in C++ (GIL released); (b) and (c) "
        "per call with time.perf_counter_ns, gc disabled. The columns alternate in rounds "
        "((c) (a) (b)), each round starting with an uncounted warm-up sweep; samples are pooled. "
        "'timer overhead' is an empty call timed the same way (it is inside every sample). "
        "'only set ...' rows time the state setting alone (neuromech: forward kinematics of its "
        "rigid-body tree; OpenSim: setQ/setU and realize Position/Velocity).",
        "  ",
    )
    if os_out:
        para(
            f"OpenSim model: {'; '.join(os_out['notes'])}. OpenSim outputs stay SimTK objects "
            "(no conversion to numpy) except for the CoM Jacobian. OpenSim's state order differs "
            "from neuromech's: poses are permuted before timing; results are compared at every "
            "pose by coordinate and marker name (last column).",
            "  ",
        )

    versions = {
        "neuromech": nm.__version__,
        "neuromech_simbody": f"{cpp['simbody_version']} (Debian libsimbody-dev {debian_simbody()})",
        "neuromech_compiler": f"GCC {cpp.get('compiler', '?')}, optimized={cpp['optimized']}",
        "numpy": np.__version__,
        "python": platform.python_version(),
    }
    if os_out:
        versions.update(os_out["versions"])
    print()
    print("versions: " + ", ".join(f"{k} {v}" for k, v in versions.items()))
    wall = time.perf_counter() - t_start
    print(
        f"load average at end: {load_end[0]:.2f} {load_end[1]:.2f} {load_end[2]:.2f} "
        f"(timings are from a machine shared with other jobs); wall time {wall:.1f} s"
    )

    out_path = (
        Path(args.out)
        if args.out
        else (HERE / "results" / f"bench_multibody-{time.strftime('%Y%m%d-%H%M%S')}.json")
    )
    out_path.parent.mkdir(parents=True, exist_ok=True)
    result = {
        "command": " ".join([Path(sys.executable).name, *sys.argv]),
        "date": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        "model": str(model_path),
        "nq": model.nq,
        "num_bodies": model.num_bodies - 1,
        "num_markers": len(model.marker_names),
        "poses": P,
        "repeats": args.repeats,
        "rounds": min(args.rounds, args.repeats),
        "seed": args.seed,
        "station_body": body,
        "machine": machine,
        "load_average_start": load_start,
        "load_average_end": load_end,
        "versions": versions,
        "quantities": rows,
        "cpp_kernels": a,
        "python_calls": b,
        "opensim_calls": c,
        "opensim_notes": os_out["notes"] if os_out else None,
        "forward_dynamics_residuals": diffs.get("_fd_residual"),
        "wall_s": wall,
    }
    out_path.write_text(json.dumps(result, indent=1))
    shown = out_path.relative_to(ROOT) if out_path.is_relative_to(ROOT) else out_path
    print(f"results written to {shown}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
