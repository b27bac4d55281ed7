"""neuromech command line.

  neuromech demo                 the balance experiment of Mansouri et al. 2017 on the default model
                                 (reference trials, surrogates, closed loop, tables and figures)
  neuromech demo MODEL.osim      model summary and a kinematics/dynamics demo on MODEL
  neuromech info MODEL.osim      model summary
  neuromech default-model OUT    write the default model as an OpenSim .osim file

Run ``neuromech <command> --help`` for the options of each command."""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys
import time
import warnings

import numpy as np

FORWARD_FORCES_HELP = (
    "muscle-driven: static optimization with OpenSim's muscle force at full activation per "
    "unit activation, which a moving muscle-driven plant does not make (Thelen 2003's "
    "force-velocity depends on activation), instead of the forward muscles' own forces "
    "linearized at the last tick (default; neuromech.balance.muscle_allocation)"
)


def _subject(args: argparse.Namespace):
    """The paper's subject of ``--subject`` with the default model's ``--strength``."""
    from . import balance

    base = balance.SUBJECT_2 if args.subject == 2 else balance.SUBJECT_1
    return dataclasses.replace(base, strength=args.strength)


def _experiment(args: argparse.Namespace) -> int:
    from .experiment import run_balance_experiment

    def say(line: str) -> None:
        print(line, flush=True)

    from . import balance, config
    from .experiment import default_config

    base = default_config(args.translation)
    if args.write_config:
        path = config.write_config(
            base,
            args.write_config,
            header="neuromech balance controller (neuromech demo --config FILE reads this file)",
        )
        print(f"wrote the experiment's controller configuration to {path}")
        return 0
    cfg = _controller_config(args.config, base)

    res = run_balance_experiment(
        args.out,
        subject=_subject(args),
        # ROS2: the experiment's defaults (INTEGRATION, MUSCLE_DRIVEN_INTEGRATION for the
        # muscle-driven closed loops).
        integration=None if args.integrator == "rosenbrock2" else balance.REFERENCE_INTEGRATION,
        directions=args.directions,
        translation=args.translation,
        trials_dir=args.trials_dir,
        n_trials=args.trials,
        duration=args.duration,
        onset=args.onset,
        muscles=not args.no_muscles,
        muscle_driven=not args.applied_torques,
        forward_forces=not args.no_forward_forces,
        activation_dynamics=args.activation_dynamics,
        seed=args.seed,
        figures=not args.no_figures,
        progress=say,
        config=cfg,
        surrogate_fit={
            k: v
            for k, v in (
                ("axes", args.surrogate_axes),
                ("min_span", args.surrogate_min_span),
                ("linear_outputs", _names(args.surrogate_linear)),
            )
            if v is not None
        },
    )
    for name in ("status", "com_displacement", "task_position_rms", "paper_comparison"):
        if name in res.tables:
            from .tables import to_markdown

            units = res.tables[name].attrs.get("units")
            print(f"\n{name}" + (f" [{units}]:" if units else ":"))
            print(to_markdown(res.tables[name], ".4g"), end="")
    print(
        f"\nwrote {len(res.tables)} tables (.md, .csv, .tex) and {len(res.figures)} figures (.png)"
    )
    print(f"to {args.out}/ in {res.timings['total']:.1f} s")
    return 0 if res.ok else 1


def _demo(args: argparse.Namespace) -> int:
    from .models import load_model

    path = args.model
    if path is None:
        return _experiment(args)
    print(f"[1/3] loading {path}", flush=True)
    model = load_model(path, strict=False)
    print(model.summary())
    rng = np.random.default_rng(args.seed)
    lo = np.maximum(model.range_min, -np.pi)
    hi = np.minimum(model.range_max, np.pi)
    print(f"[2/3] kinematics and dynamics at {args.poses} random poses within coordinate ranges")
    t0 = time.perf_counter()
    for k in range(args.poses):
        q = lo + (hi - lo) * rng.random(model.nq)
        u = rng.standard_normal(model.nu)
        com = model.center_of_mass(q)
        M = model.mass_matrix(q)
        tau = model.inverse_dynamics(q, u, np.zeros(model.nu))
        if k < 3:
            print(
                f"  pose {k}: CoM = [{com[0]:+.4f} {com[1]:+.4f} {com[2]:+.4f}] m, "
                f"trace(M) = {np.trace(M):.4f}, |tau(qdd=0)| = {np.linalg.norm(tau):.2f}"
            )
    dt = time.perf_counter() - t0
    print(f"[3/3] done: {args.poses} poses in {dt * 1e3:.1f} ms")
    return 0


def _controller_config(path: str | None, base):
    """The --config FILE's controller over ``base`` (None without a file), said on stdout; a bad
    file raises ValueError / FileNotFoundError, which main reports (exit 2)."""
    if not path:
        return None
    from . import config

    cfg = config.read_config(path, base=base)
    print(f"controller configuration from {path}", flush=True)
    return cfg


def _sweep(args: argparse.Namespace) -> int:
    from .experiment import default_config
    from .robustness import run_robustness
    from .tables import to_markdown

    cfg = _controller_config(args.config, default_config(args.translation))
    try:
        res = run_robustness(
            args.out,
            subject=_subject(args),
            translation=args.translation,
            variations=args.variations,
            levels=args.levels,
            after=args.after,
            muscle_driven=not args.applied_torques,
            forward_forces=not args.no_forward_forces,
            config=cfg,
            fit_tendons=not args.keep_tendons,
            controller_model=args.controller_model,
            seed=args.seed,
            executor=args.scheduler or ("serial" if args.workers == 1 else "process"),
            max_workers=args.workers,
            resume=args.resume,
            figures=not args.no_figures,
            progress=lambda line: print(line, flush=True),
        )
    except RuntimeError as e:  # the nominal reference trial fell: nothing to sweep
        print(f"neuromech: {e}", file=sys.stderr)
        return 1
    cols = [c for c in res.table.columns if c not in ("case_id", "error", "wall_s")]
    print("\n" + to_markdown(res.table[cols], ".4g"), end="")
    for i, row in res.table[res.table.status != "ok"].iterrows():
        print(f"case {i} ({row.parameter} {row.level:+g}): {row.error}")
    print(f"wrote {', '.join(str(p) for p in res.files.values())}")
    return 0


_SWEEP_HELP = """\
Robustness of the balance platform to errors in the body model: one reference trial on the
nominal subject, its eq. 1 surrogates and the experiment's controller for the translation, then
the closed loop on the nominal body and on bodies varied one at a time by the default model's
variation functions (all masses, inertias, lengths; upper-body-to-leg and right-to-left mass
redistribution; thigh +x% with shank -x%; pelvis width) at each --levels fraction, the
controller on each body's own model or (--controller-model nominal) on the nominal one. The closed
loops run in --workers processes, or on a Dask cluster (--scheduler tcp://HOST:8786, with the
dask extra: pip install neuromech[dask]). Writes OUT/robustness.csv (rewritten after every case,
so an interrupted sweep keeps what it finished, and --resume runs only the rest), .md, .tex, OUT/robustness.png, OUT/controller.toml, the trial and
the surrogate. A case that fails (e.g. no single-leg pose for a body) is a row with its error.
Exit status: 0 when the sweep ran (whatever the closed loops did), 1 if the nominal reference
trial fell (nothing to sweep), 2 for bad arguments."""


def _info(args: argparse.Namespace) -> int:
    from .models import load_model

    with warnings.catch_warnings():  # printed below, once
        warnings.simplefilter("ignore", UserWarning)
        model = load_model(args.model, strict=not args.lenient)
    print(model.summary())
    for w in model.spec.warnings:
        print("warning:", w)
    return 0


def _default_model(args: argparse.Namespace) -> int:
    from .default_model import write_model

    path = write_model(
        args.out,
        args.height,
        args.mass,
        foot_length=args.foot_length,
        segment_table=args.segment_table,
        knee=args.knee,
        strength=args.strength,
    )
    print(
        f"wrote {path} (OpenSim 4.x, format 40600): {args.height:g} m, {args.mass:g} kg, "
        f"{args.segment_table} segments, {args.knee} knee, {args.strength} strength"
    )
    return 0


_DEMO_HELP = """\
Without MODEL: the single-leg balance experiment of Mansouri et al. 2017 on neuromech's default
model scaled to subject 1 (1.72 m, 68 kg, 19 DoF, five contact spheres per foot), standing on the
right foot on a platform that translates 6 cm (0.4 m/s) anterior and posterior. Per direction:
--trials reference trials (randomized gains and onset; .trc, .mot and EMG files in OUT/trials), eq. 1
surrogates fitted from the first, the task-level closed loop (60 ms delay, prioritized
operational-space torques, static optimization of the 92 muscles at every step, whose
activations drive the muscles: rigid tendons, activation = excitation), compared with the other
trials' mean +- SD. Writes to OUT (Markdown + CSV + LaTeX tables, PNG figures):
  status               closed-loop status and wall time per direction, the smallest margin [m] of
                       the centre of pressure its controller demanded inside the support foot
                       and when it left it, and the final capture point's margin inside the
                       foot of an ideal ankle strategy with the same delay (linear inverted
                       pendulum), and the largest distance [m] of the closed loop's CoM
                       from the fitted trial's CoM path (how far the surrogates were
                       extrapolated); figure centre_of_pressure.png (demanded and measured CoP
                       relative to the foot's sphere centres)
  com_displacement     CoM displacement relative to the base of support: RMS / max distance [m],
                       simulated and trials (mean, SD); figure com_displacement.png
  task_position_rms    CoM, swing-foot and torso displacement vs the trial mean (RMS 3-D, m);
                       figures task_displacement_<direction>.png
  paper_comparison     the paper's headline figures beside ours [mm]: CoM mean distance to the
                       trial mean (paper: 7 anterior, 13 posterior), swing foot / torso RMS
                       (paper: within 20); also of the trial the surrogates were fitted on
  joint_angle_rms      joint angles vs the trial mean (RMS, deg)
  angular_momentum     whole-body angular momentum about the mass centre after the onset
                       (peak and RMS of |L| [kg m^2/s]), simulated and trials' mean, SD;
                       figure angular_momentum.png
  surrogate_<dir>      surrogate coefficients, R^2, RMS (+ .json, surrogate_<dir>.png surfaces)
  activations          mean and peak activation of the 8 measured muscles (with muscles;
                       time series activations_<dir>.csv, figures activations_<dir>.png with
                       the trials' mean EMG envelope)
  activation_emg       activations vs the reference trials' EMG (synthetic, trials/*_emg.mot,
                       2 kHz): cross-correlation, lag, onsets per muscle; envelopes in
                       emg_envelopes_<dir>.csv
  table_I_joint_angles the paper's Table I on the closed loop: virtual markers -> synthetic and
                       noisy .trc (OUT/markers) -> IK -> joint-angle RMS [deg]
  table_II_positions   Table II: CoM, torso, left-calcaneus position RMS [m] of the same IK
  validation_flowchart the validation flowchart's numbers: marker RMS of each copy, IK marker
                       errors, Tables I and II's extremes
  priority_orders      the closed loop under the 4 task priority orders with another primary
                       task than the CoM: status, max CoM / torque difference to the default
  controller.toml      the controller configuration of the run (--config reads it back)
  run.json             versions, arguments, start and end, status and timings of the run
The default configuration takes about 20 s on 2 cores (measured 17.4-18.9 s; the runs are
integrated by ROS2, linearly implicit in the foot contacts, neuromech.balance.INTEGRATION).
Exit status: 0 if every closed loop completed, 1 if one failed (partial results are written),
2 for bad arguments.

With MODEL: a model summary and kinematics/dynamics at random poses."""


def _names(text: str | None) -> tuple[str, ...] | None:
    """A comma-separated list of names (None: not given; '': none)."""
    if text is None:
        return None
    return tuple(n.strip() for n in text.split(",") if n.strip())


def _positive(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not v > 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
    return v


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``neuromech`` command."""
    from .default_model.strength import STRENGTH_MODELS

    p = argparse.ArgumentParser(
        prog="neuromech", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    sub = p.add_subparsers(dest="cmd", required=True)
    d = sub.add_parser(
        "demo",
        help="the balance experiment (no MODEL), or a model summary and dynamics demo (MODEL)",
        description=_DEMO_HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    d.add_argument(
        "model", nargs="?", help=".osim file: summary + dynamics demo instead of the experiment"
    )
    e = d.add_argument_group("balance experiment (no MODEL)")
    e.add_argument("--out", default="neuromech-out", help="output folder (default: %(default)s)")
    e.add_argument(
        "--duration",
        type=_positive,
        default=2.5,
        help="seconds simulated per run, perturbation at --onset (default: %(default)s)",
    )
    e.add_argument(
        "--onset", type=_positive, default=0.5, help="perturbation onset [s] (default: %(default)s)"
    )
    e.add_argument(
        "--trials",
        type=int,
        default=4,
        help="reference trials per direction, >= 2: the first fits the surrogates, the others "
        "give mean +- SD (default: %(default)s)",
    )
    e.add_argument(
        "--directions",
        nargs="+",
        choices=["anterior", "posterior"],
        default=["anterior", "posterior"],
        help="platform translation directions (default: both)",
    )
    e.add_argument(
        "--trials-dir",
        default=None,
        help="use the trials listed in DIR/trials.csv (name, direction, translation [m], onset "
        "[s], kinematics .mot, optional emg .mot: your own, or an earlier run's OUT/trials) "
        "instead of generating them",
    )
    e.add_argument(
        "--translation",
        type=_positive,
        default=0.06,
        help="platform translation [m], 0.4 m/s peak (default: %(default)s); beyond 0.06 the "
        "controller is LARGE_TRANSLATION_CONFIG (capture-point CoM law, unilateral friction "
        "limits on the support): the paper's 0.12 recovers anterior, its posterior trials fall "
        "(reported per direction)",
    )
    e.add_argument(
        "--no-muscles",
        action="store_true",
        help="torque-driven closed loop (default: static optimization of the 92 muscles at "
        "every control step, activations of the 8 measured muscles reported)",
    )
    e.add_argument(
        "--applied-torques",
        action="store_true",
        help="apply the static optimization's muscle torques to the torque-driven model "
        "(about 3x faster) instead of the activations driving the 92 muscles (default: "
        "muscle-driven, rigid tendons, activation = excitation)",
    )
    e.add_argument(
        "--no-forward-forces",
        action="store_true",
        help=FORWARD_FORCES_HELP,
    )
    e.add_argument(
        "--activation-dynamics",
        action="store_true",
        help="muscle-driven with the muscles' activation dynamics (excitations by computed "
        "muscle control's law, 5 ms lead)",
    )
    e.add_argument(
        "--subject",
        type=int,
        choices=[1, 2],
        default=1,
        help="subject of the paper: 1 (1.72 m, 68 kg, foot 26 cm) or 2 (1.79 m, 84.5 kg, foot "
        "25.5 cm) (default: %(default)s)",
    )
    e.add_argument(
        "--strength",
        choices=STRENGTH_MODELS,
        default="delp1990",
        help="the default model's muscle strengths: delp1990 (Delp et al. 1990's forces, the same "
        "for every subject) or handsfield2014 (Handsfield et al. 2014's volumes on height x mass "
        "over the optimal fiber lengths, x 30 N/cm^2) (default: %(default)s)",
    )
    e.add_argument(
        "--integrator",
        choices=["rosenbrock2", "dormand_prince45"],
        default="rosenbrock2",
        help="rosenbrock2: linearly implicit in the foot contacts, 1e-3 (balance.INTEGRATION; "
        "muscle-driven closed loops 1e-4, balance.MUSCLE_DRIVEN_INTEGRATION); "
        "dormand_prince45: the explicit reference at 1e-6, about 15x slower (default: "
        "%(default)s)",
    )
    e.add_argument(
        "--config",
        default=None,
        metavar="FILE",
        help="the controller's configuration, a TOML file with a [controller] table of "
        "neuromech.balance.BalanceConfig's fields (gains, delay, priority, ...); keys left out "
        "keep the experiment's values (see --write-config)",
    )
    e.add_argument(
        "--write-config",
        default=None,
        metavar="FILE",
        help="write the experiment's controller configuration (every field, with units) to FILE "
        "and exit",
    )
    e.add_argument(
        "--surrogate-axes",
        choices=["principal", "inputs"],
        default=None,
        help="the surrogates' terms chosen along the CoM path's principal axes or along ground x "
        "and z (default: principal, neuromech.experiment.SURROGATE_FIT)",
    )
    e.add_argument(
        "--surrogate-min-span",
        type=float,
        default=None,
        metavar="M",
        help="[m] the terms along an axis the fitted CoM path spans less than M are not fitted "
        "(default: 0.01)",
    )
    e.add_argument(
        "--surrogate-linear",
        default=None,
        metavar="OUTPUTS",
        help="comma-separated surrogate outputs fitted by the linear terms only, '' for none "
        "(default: none up to 6 cm, swing_foot_z,torso_x,torso_z beyond: "
        "neuromech.experiment.LARGE_TRANSLATION_SURROGATE_FIT)",
    )
    e.add_argument("--no-figures", action="store_true", help="tables only")
    m = d.add_argument_group("model demo (with MODEL)")
    m.add_argument("--poses", type=int, default=50, help="random poses (default: %(default)s)")
    d.add_argument("--seed", type=int, default=0, help="random seed (default: %(default)s)")
    d.set_defaults(func=_demo)
    w = sub.add_parser("default-model", help="write the default model as an OpenSim .osim file")
    w.add_argument("out", help="output .osim path")
    w.add_argument("--height", type=float, default=1.80, help="stature [m]")
    w.add_argument("--mass", type=float, default=75.0, help="body mass [kg]")
    w.add_argument("--foot-length", type=float, default=None, help="heel to toe tip [m]")
    from .default_model.parameters import DEFAULT_SEGMENT_TABLE, KNEE_MODELS, SEGMENT_TABLES

    w.add_argument(
        "--segment-table",
        choices=SEGMENT_TABLES,
        default=DEFAULT_SEGMENT_TABLE,
        help="segment masses, mass centres and inertias (default: %(default)s)",
    )
    w.add_argument(
        "--knee", choices=KNEE_MODELS, default="hinge", help="knee model (default: %(default)s)"
    )
    w.add_argument(
        "--strength",
        choices=STRENGTH_MODELS,
        default="delp1990",
        help="maximal isometric forces: delp1990 or handsfield2014 (volumes on height x mass, "
        "30 N/cm^2) (default: %(default)s)",
    )
    w.set_defaults(func=_default_model)
    r = sub.add_parser(
        "sweep",
        help="robustness of the balance platform to body-model errors (a parameter sweep)",
        description=_SWEEP_HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    from .default_model.variations import VARIATIONS
    from .robustness import CONTROLLER_MODELS

    r.add_argument("--out", default="neuromech-sweep", help="output folder (default: %(default)s)")
    r.add_argument(
        "--variations",
        nargs="+",
        choices=list(VARIATIONS),
        default=list(VARIATIONS),
        help="variation functions to sweep (default: all)",
    )
    r.add_argument(
        "--levels",
        nargs="+",
        type=float,
        default=[-0.3, -0.1, 0.1, 0.3],
        help="fractions each variation takes, e.g. -0.3 for -30%% (default: %(default)s)",
    )
    r.add_argument(
        "--translation",
        type=float,
        default=0.06,
        help="platform translation [m], > 0 anterior (default: %(default)s)",
    )
    r.add_argument(
        "--after", type=_positive, default=2.0, help="run length after the onset [s] (default: 2)"
    )
    r.add_argument("--subject", type=int, choices=[1, 2], default=1, help="subject of the paper")
    r.add_argument(
        "--strength", choices=STRENGTH_MODELS, default="delp1990", help="muscle strengths"
    )
    r.add_argument(
        "--applied-torques",
        action="store_true",
        help="joint torques drive the model instead of the 92 muscles (faster)",
    )
    r.add_argument("--no-forward-forces", action="store_true", help=FORWARD_FORCES_HELP)
    r.add_argument(
        "--config",
        default=None,
        metavar="FILE",
        help="the controller's configuration (of the nominal trial and every closed loop), a TOML "
        "file with a [controller] table of neuromech.balance.BalanceConfig's fields; keys left out "
        "keep the experiment's values for the translation (neuromech demo --write-config FILE "
        "writes them all)",
    )
    r.add_argument(
        "--keep-tendons",
        action="store_true",
        help="keep the nominal body's tendon slack lengths on the varied bodies (default: fitted "
        "to each body's bones by the mid-range rule)",
    )
    r.add_argument(
        "--controller-model",
        choices=list(CONTROLLER_MODELS),
        default="varied",
        help="the controller's internal model: each varied body's own, or the nominal subject's "
        "(a controller that does not know the body changed) (default: %(default)s)",
    )
    r.add_argument(
        "--workers",
        type=int,
        default=os.cpu_count() or 1,
        help="local worker processes (1: in this process) (default: %(default)s)",
    )
    r.add_argument(
        "--scheduler", default=None, help="a Dask scheduler address (tcp://HOST:PORT) instead"
    )
    r.add_argument(
        "--resume",
        action="store_true",
        help="reuse the closed loops OUT/robustness.csv holds from an interrupted run with the "
        "same settings; run the rest",
    )
    r.add_argument("--no-figures", action="store_true", help="tables only")
    r.add_argument("--seed", type=int, default=0, help="the nominal trial's seed (default: 0)")
    r.set_defaults(func=_sweep)
    i = sub.add_parser("info", help="print a model summary")
    i.add_argument("model")
    i.add_argument("--lenient", action="store_true", help="unknown elements are warnings")
    i.set_defaults(func=_info)
    args = p.parse_args(argv)
    try:
        return args.func(args)
    except (ValueError, IndexError, FileNotFoundError) as e:
        print(f"neuromech: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
