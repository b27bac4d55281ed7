"""Reference trials (issue 8 item 2): a randomized-gain balance run written as .trc / .mot and
read back through the same readers a user's real trial goes through."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

import neuromech as nm
from neuromech import balance, experiment, io, reference_trials
from neuromech.surrogate import fit_surrogate, trial_table


def test_trial_round_trips_and_fits(tmp_path) -> None:
    tr = reference_trials.generate_trial(
        tmp_path,
        "s1_ant_01",
        translation=0.06,
        seed=4,
        onset_range=(0.2, 0.4),
        after=1.0,
        config=experiment.EXPERIMENT_CONFIG,
    )
    assert tr.status == "completed"
    assert 0.2 <= tr.onset <= 0.4
    base = experiment.EXPERIMENT_CONFIG
    assert tr.gains != (base.kp, base.ki, base.kd)
    model = balance.single_leg_setup(balance.SUBJECT_1).model
    q = reference_trials.read_trial(model, tr.kinematics)
    assert len(q) == pytest.approx((tr.onset + 1.0) * 100 + 1, abs=1)
    # Markers in the .trc are the model's markers at the .mot's coordinates (file precision).
    markers = nm.io.read_trc(tr.trc)
    k = len(q) // 2
    want = np.asarray(model.marker_positions(q.iloc[k].to_numpy()))
    got = markers.iloc[k].to_numpy().reshape(-1, 3)
    np.testing.assert_allclose(got, want, atol=1e-4)
    # Ground reactions: the right foot carries the weight, the left none.
    grf = nm.io.read_storage(tr.grf)
    weight = model.total_mass * 9.80665
    late = grf[grf.index > tr.onset]
    np.testing.assert_allclose(late.ground_force_r_vy.mean(), weight, rtol=0.05)
    assert late.ground_force_l_vy.abs().max() == 0.0
    # The trial feeds the surrogate fit of eq. 1. The CoM re-centres over the translated foot
    # (1 s follower: 1 - 2/e = 26% of 6 cm after 1 s), so it spans > 5 mm anterior-posterior;
    # laterally it hardly moves and those terms are not fitted.
    table = trial_table(model, q, swing_foot=("calcn_l", np.zeros(3)))
    assert 0.010 < np.ptp(table.com_x) < 0.025 and np.ptp(table.com_z) < 0.005
    s = fit_surrogate(table)
    assert s.n_samples == len(q) and np.all(np.isfinite(s.coefficients))
    assert s.dropped_terms == ("Y", "XY", "Y^2")
    # The swing foot follows the CoM forward (the trials' tracking surrogate): a good fit.
    assert s.r2[list(s.outputs).index("swing_foot_x")] > 0.9
    print(s.report())


def test_trial_emg_follows_its_activations(tmp_path) -> None:
    """The trial's EMG file: raw EMG at 2 kHz of the eight measured muscles. Read back and
    processed (30-500 Hz band-pass, rectification, 8 Hz envelope, normalised by the model's
    full-activation level), it follows the static-optimization activations it was made from and
    leads them by the model's 40 ms electromechanical delay."""
    from neuromech import emg

    tr = reference_trials.generate_trial(
        tmp_path,
        "s1_pos_01",
        translation=-0.06,
        seed=5,
        onset_range=(0.5, 0.5),
        after=1.5,
        config=experiment.EXPERIMENT_CONFIG,
    )
    raw = emg.read_emg(tr.emg)
    assert raw.attrs["fs"] == pytest.approx(2000.0) and raw.attrs["kind"] == "raw"
    assert list(raw.columns) == [emg.channel_name(m) for m in emg.PAPER_MUSCLES]
    assert list(tr.activations.columns) == list(raw.columns)
    env = emg.process_emg(raw, normalisation=emg.envelope_reference())
    checked = 0
    for c in raw.columns:
        a = tr.activations[c]
        # Lags of the muscles whose activation swings by more than its mean (the 8 Hz envelope
        # of noise fluctuates by ~15 % of its level, which blurs smaller swings): here the
        # gluteus maximus and the medial gastrocnemius, measured r 0.92-0.97.
        if np.ptp(a.to_numpy()) > a.mean():
            cmp_ = emg.compare_with_activation(env[c], a)
            assert cmp_.r_max > 0.9, c
            assert cmp_.lag == pytest.approx(-0.040, abs=0.006), c
            checked += 1
        # Level: over the record the envelope's mean is the mean activation 40 ms later (10 %:
        # the record holds some 30 independent envelope samples; 0.003 absolute: the 10 uV
        # amplifier noise adds ~0.002 to the envelope of a muscle at the minimum activation).
        t = np.asarray(env.index, float)
        later = np.interp(t + 0.040, a.index, a.to_numpy())
        assert env[c].mean() == pytest.approx(later.mean(), rel=0.1, abs=0.003), c
    assert checked >= 2
    # Without EMG no file.
    no = reference_trials.generate_trial(
        tmp_path / "no",
        "x",
        translation=-0.06,
        seed=5,
        after=0.5,
        onset_range=(0.2, 0.2),
        emg=False,
    )
    assert no.emg is None and no.activations is None
    assert not (tmp_path / "no" / "x_emg.mot").exists()


def test_the_default_trial_config_is_the_experiments_for_its_size(tmp_path) -> None:
    """Without config= a trial is the experiment's (EXPERIMENT_CONFIG up to 6 cm): the same file
    as with it passed, and its CoM moves enough (> 5 mm) to fit the surrogates' X terms."""
    kw = dict(translation=0.06, seed=2, after=1.2, onset_range=(0.3, 0.3), emg=False)
    a = reference_trials.generate_trial(tmp_path / "a", "t", **kw)
    b = reference_trials.generate_trial(
        tmp_path / "b", "t", config=experiment.EXPERIMENT_CONFIG, **kw
    )
    assert a.status == b.status == "completed"
    pd.testing.assert_frame_equal(io.read_storage(a.kinematics), io.read_storage(b.kinematics))
    setup = balance.single_leg_setup(balance.SUBJECT_1)
    t = trial_table(setup.model, reference_trials.read_trial(setup.model, a.kinematics))
    assert np.ptp(t["com_x"]) > 0.005
