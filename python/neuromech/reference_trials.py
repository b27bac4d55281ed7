"""Subject-like reference trials of single-leg balance on a translating platform (issue 8, item 2).

The real CAREN trials of Mansouri et al. 2017 are not public, so the project makes its own: the
documented balance model is :mod:`neuromech.balance` (task-level controller, 60 ms delay) with
trial-to-trial variability from gains drawn per trial, kp, ki, kd each times U[1 - spread,
1 + spread] (seeded), and a translation triggered at a random time in ``onset_range``. Each trial
is written as a real OpenSim-format trial:

- ``<name>.trc``: the model's markers [mm] at ``rate``;
- ``<name>_kinematics.mot``: the coordinates (degrees for rotations, meters for translations);
- ``<name>_grf.mot``: ground reactions per foot (``ground_force_r_vx``.., ``ground_force_r_px``..,
  ``ground_torque_r_x``.. in OpenSim's ExternalLoads naming, N, m, N m; the point is the COP);
- ``<name>_emg.mot`` (``emg=True``): raw surface EMG [V] at 2 kHz of the eight measured muscles
  (:data:`neuromech.emg.PAPER_MUSCLES`, channels ``gluteus_maximus``..), synthesized
  (:func:`neuromech.emg.synthetic_emg`, seeded by the trial's seed) from the muscle activations that
  static optimization of the 92 muscles gives for the trial's joint torques with the muscles'
  passive forces counted, as in the muscle-driven closed loop
  (:func:`neuromech.balance.posthoc_activations` with ``passive=True``).

A user's own trials in the same formats can be used in their place (:func:`read_trial`): a folder
with a manifest ``trials.csv`` (:data:`MANIFEST`; :func:`write_manifest`, :func:`read_manifest`) that
lists each trial's name, direction, translation [m], perturbation onset [s] and files (kinematics
``.mot`` in the default model's coordinates; EMG optional) is what
:func:`neuromech.experiment.run_balance_experiment` ``(trials_dir=...)`` and ``neuromech demo
--trials-dir`` read. The experiment writes that manifest next to the trials it generates, so its
``trials/`` folder is itself such an input.
Limitation: the trials come from the same controller family that the platform then fits
surrogates to; they test the pipeline, not the controller's validity against human data.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pandas as pd

from . import balance
from . import emg as _emg
from . import io as _io

__all__ = [
    "MANIFEST",
    "MANIFEST_COLUMNS",
    "ReferenceTrial",
    "generate_trial",
    "read_manifest",
    "read_trial",
    "write_manifest",
]

#: File name of a trial folder's manifest.
MANIFEST = "trials.csv"
#: Its columns: name, direction ("anterior" / "posterior"), translation [m] (> 0 anterior),
#: onset [s] of the translation in the trial's time, kinematics and emg (file names relative to the
#: manifest's folder; emg may be empty), emg_reference (optional: the EMG envelope level of full
#: activation, e.g. from an MVC trial, in the EMG file's units; empty: each channel is normalised to
#: its maximum), status (optional: "completed" for a usable trial).
MANIFEST_COLUMNS = (
    "name",
    "direction",
    "translation",
    "onset",
    "kinematics",
    "emg",
    "emg_reference",
    "status",
)


@dataclass
class ReferenceTrial:
    """Paths and settings of a written trial."""

    name: str
    trc: Path
    kinematics: Path
    grf: Path
    emg: Path | None
    translation: float
    onset: float
    gains: tuple[float, float, float]
    status: str
    #: When the run ended [s] and why, if it did not complete (the simulation's message).
    end_time: float = float("nan")
    message: str = ""
    #: The eight measured muscles' activations the EMG was synthesized from (time x channels), or
    #: None without EMG.
    activations: pd.DataFrame | None = None
    #: The EMG's full-activation envelope level [V] (neuromech.emg.envelope_reference), or None.
    emg_reference: float | None = None
    #: :func:`neuromech.balance.support_margin` of the run: the smallest margin [m] of the CoP its
    #: controller demanded inside the support foot, and when that CoP first left it [s] (NaN:
    #: never).
    min_cop_margin: float = float("nan")
    cop_exit_time: float = float("nan")


def generate_trial(
    out_dir: str | os.PathLike,
    name: str,
    *,
    subject: balance.Subject = balance.SUBJECT_1,
    translation: float = 0.06,
    seed: int = 0,
    duration: float | None = None,
    onset_range: tuple[float, float] = (1.0, 3.0),
    after: float = 2.0,
    spread: float = 0.2,
    rate: float = 100.0,
    config: balance.BalanceConfig | None = None,
    integration: dict | None = None,
    emg: bool = True,
    emg_model: _emg.SyntheticEmgModel | None = None,
) -> ReferenceTrial:
    """Simulates and writes one trial; ``duration`` default: onset + ``after`` seconds;
    ``config``: the balance model's controller before the per-trial gain randomisation (default:
    the experiment's for the translation, :func:`neuromech.experiment.default_config`; the bare
    :class:`neuromech.balance.BalanceConfig` holds the CoM in ground, so the platform carries the
    foot under it and the CoM moves too little to fit surrogates on);
    ``integration``: :func:`neuromech.simulate` keywords (default
    :data:`neuromech.balance.INTEGRATION`); ``emg``: also the synthetic EMG file (``emg_model``,
    default :class:`neuromech.emg.SyntheticEmgModel`)."""
    rng = np.random.default_rng(seed)
    onset = float(rng.uniform(*onset_range))
    if config is None:
        from .experiment import default_config  # experiment imports this module

        config = default_config(translation)
    base = config
    f = rng.uniform(1 - spread, 1 + spread, size=3)
    cfg = replace(base, kp=base.kp * f[0], ki=base.ki * f[1], kd=base.kd * f[2])
    setup = balance.single_leg_setup(subject, translation=translation, onset=onset)
    ctrl = balance.make_controller(setup, cfg)
    every = int(round(cfg.control_rate / rate))
    if abs(every * rate - cfg.control_rate) > 1e-9:
        raise ValueError(f"rate {rate} Hz must divide the control rate {cfg.control_rate} Hz")
    T = onset + after if duration is None else duration
    r = balance.run(setup, ctrl, duration=T, record_every=every, **(integration or {}))
    margin = balance.support_margin(r)
    message = "; ".join(m for m in (r.message, balance.support_exit_note(r, margin)) if m)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    d = r.data
    model = setup.model
    names = list(model.coordinate_names)
    time = d.time.to_numpy()
    q = d[names].to_numpy()
    # Kinematics in degrees (rotational coordinates).
    kin = pd.DataFrame(q.copy(), columns=names, index=pd.Index(time, name="time"))
    for n, rot in zip(names, model.coordinate_is_rotational):
        if rot:
            kin[n] = np.degrees(kin[n])
    paths = {
        "trc": out / f"{name}.trc",
        "kinematics": out / f"{name}_kinematics.mot",
        "grf": out / f"{name}_grf.mot",
    }
    _io.write_storage(kin, paths["kinematics"], in_degrees=True, name=f"{name}_kinematics")
    # Markers.
    markers = list(model.marker_names)
    pos = np.stack([np.asarray(model.marker_positions(qi)) for qi in q])  # n x m x 3
    cols = pd.MultiIndex.from_product([markers, ["x", "y", "z"]], names=["marker", "axis"])
    trc = pd.DataFrame(pos.reshape(len(time), -1), columns=cols, index=time)
    _io.write_trc(trc, paths["trc"], units="mm", data_rate=rate)
    # Ground reactions (COP as the point, zero free torque about it: spheres carry no moment).
    grf = pd.DataFrame(index=pd.Index(time, name="time"))
    for side in "rl":
        g = f"foot_{side}"
        for a in "xyz":
            grf[f"ground_force_{side}_v{a}"] = d[f"{g}_force_{a}"].to_numpy()
        for a in "xyz":
            grf[f"ground_force_{side}_p{a}"] = np.nan_to_num(d[f"{g}_cop_{a}"].to_numpy())
        for a in "xyz":
            grf[f"ground_torque_{side}_{a}"] = 0.0
    _io.write_storage(grf, paths["grf"], in_degrees=False, name=f"{name}_grf")
    paths["emg"], paper = None, None
    if emg:
        # EMG of the eight measured muscles from the activations static optimization gives.
        acts, _ = balance.posthoc_activations(model, d, passive=True)
        paper = _emg.paper_muscle_activations(acts)
        raw = _emg.synthetic_emg(paper, model=emg_model, seed=seed)
        paths["emg"] = out / f"{name}_emg.mot"
        # 8 digits: 1e-8 of the signal, far below its 10 uV noise floor; a third of the size.
        _io.write_storage(
            raw, paths["emg"], in_degrees=False, name=f"{name}_emg", significant_digits=8
        )
    return ReferenceTrial(
        name=name,
        translation=translation,
        onset=onset,
        gains=(cfg.kp, cfg.ki, cfg.kd),
        status=r.status,
        end_time=float(r.end_time),
        message=message,
        min_cop_margin=margin["min_margin"],
        cop_exit_time=margin["exit_time"],
        activations=paper,
        emg_reference=None if paper is None else _emg.envelope_reference(emg_model),
        **paths,
    )


def read_trial(model, kinematics: str | os.PathLike) -> pd.DataFrame:
    """Coordinates of a trial's ``.mot`` (ours or a user's) in model units (radians, meters),
    time-indexed: the input of :func:`neuromech.surrogate.trial_table`."""
    df = _io.read_storage(kinematics)
    return _io.coordinates_to_model_units(df, model)


def write_manifest(folder: str | os.PathLike, rows: list[dict]) -> Path:
    """Writes ``folder/trials.csv`` from ``rows`` (dicts with :data:`MANIFEST_COLUMNS`; file
    paths, relative ones taken from the working directory, are stored relative to ``folder`` when
    inside it, else absolute). Returns the path."""
    folder = Path(folder)
    out = []
    for r in rows:
        row = {c: r.get(c, "") for c in MANIFEST_COLUMNS}
        for c in ("kinematics", "emg"):
            if row[c]:
                p = Path(
                    row[c]
                ).resolve()  # relative paths are the caller's (the working directory)
                inside = p.is_relative_to(folder.resolve())
                row[c] = str(p.relative_to(folder.resolve()) if inside else p)
        out.append(row)
    path = folder / MANIFEST
    pd.DataFrame(out, columns=list(MANIFEST_COLUMNS)).to_csv(path, index=False)
    return path


def read_manifest(path: str | os.PathLike) -> pd.DataFrame:
    """Reads a trial folder's manifest (``path``: the folder or its ``trials.csv``): one row per
    trial with :data:`MANIFEST_COLUMNS` (``emg`` and ``status`` may be missing or empty), the file
    columns as absolute paths (``emg`` None when empty). Raises FileNotFoundError for a missing
    manifest or trial file and ValueError for a bad row, each naming the file, the line and the
    column."""
    p = Path(path)
    if p.is_dir():
        p = p / MANIFEST
    if not p.is_file():
        raise FileNotFoundError(
            f"trial manifest not found: {p} (expected columns: {', '.join(MANIFEST_COLUMNS)})"
        )
    df = pd.read_csv(p, dtype=str, keep_default_na=False)
    missing = [
        c
        for c in ("name", "direction", "translation", "onset", "kinematics")
        if c not in df.columns
    ]
    if missing:
        raise ValueError(f"{p}: missing column(s) {missing}; expected {list(MANIFEST_COLUMNS)}")
    for c in ("emg", "emg_reference", "status"):
        if c not in df.columns:
            df[c] = ""
    if df.empty:
        raise ValueError(f"{p}: no trials")
    rows = []
    for i, r in df.iterrows():
        where = f"{p}, line {i + 2} (trial '{r['name']}')"
        if r["direction"] not in ("anterior", "posterior"):
            raise ValueError(f"{where}: direction '{r['direction']}' is not anterior or posterior")
        try:
            translation, onset = float(r["translation"]), float(r["onset"])
        except ValueError:
            raise ValueError(
                f"{where}: translation '{r['translation']}' and onset '{r['onset']}' must be numbers"
            ) from None
        sign = 1.0 if r["direction"] == "anterior" else -1.0
        if not (np.isfinite(translation) and translation * sign > 0):
            raise ValueError(
                f"{where}: translation {translation} m does not point {r['direction']} "
                "(> 0 anterior, < 0 posterior)"
            )
        if not (np.isfinite(onset) and onset >= 0):
            raise ValueError(f"{where}: onset {onset} s must be finite and >= 0")
        reference = None
        if r["emg_reference"]:
            try:
                reference = float(r["emg_reference"])
            except ValueError:
                reference = float("nan")
            if not (np.isfinite(reference) and reference > 0):
                raise ValueError(
                    f"{where}: emg_reference '{r['emg_reference']}' must be a number > 0 (or empty)"
                )
        files = {}
        for c in ("kinematics", "emg"):
            if not r[c]:
                if c == "kinematics":
                    raise ValueError(f"{where}: no kinematics file")
                files[c] = None
                continue
            f = Path(r[c]) if Path(r[c]).is_absolute() else p.parent / r[c]
            if not f.is_file():
                raise FileNotFoundError(f"{where}: {c} file not found: {f}")
            files[c] = f
        rows.append(
            dict(
                name=r["name"],
                direction=r["direction"],
                translation=translation,
                onset=onset,
                emg_reference=reference,
                status=r["status"],
                **files,
            )
        )
    return pd.DataFrame(rows, columns=list(MANIFEST_COLUMNS))
