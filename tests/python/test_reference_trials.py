"""Reference trials (issue 8 item 2): a randomized-gain balance run written as .trc / .mot and
read back through the same readers a user's real trial goes through."""

from __future__ import annotations

import numpy as np
import pytest

import neuromech as nm
from neuromech import balance, experiment, reference_trials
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
