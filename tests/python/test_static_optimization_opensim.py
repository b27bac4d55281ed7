"""Static optimization of the shared gait10dof18musc walk against OpenSim's StaticOptimization
(AnalyzeTool run in a subprocess on the same files, reserve actuators from the shared file)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from neuromech import io
from neuromech.tools import read_actuators, run_static_optimization

OPENSIM_SO = r"""
import json, sys
import opensim as osim
osim.Logger.setLevelString("error")
a = json.loads(sys.argv[1])
setup = f'''<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000"><AnalyzeTool name="so">
 <model_file>{a["model"]}</model_file>
 <replace_force_set>false</replace_force_set>
 <force_set_files>{a["actuators"]}</force_set_files>
 <results_directory>{a["out_dir"]}</results_directory>
 <initial_time>{a["t0"]}</initial_time><final_time>{a["t1"]}</final_time>
 <AnalysisSet name="Analyses"><objects>
  <StaticOptimization name="StaticOptimization">
   <on>true</on><start_time>{a["t0"]}</start_time><end_time>{a["t1"]}</end_time>
   <step_interval>1</step_interval><in_degrees>true</in_degrees>
   <use_model_force_set>true</use_model_force_set>
   <activation_exponent>2</activation_exponent>
   <use_muscle_physiology>{"true" if a["physiology"] else "false"}</use_muscle_physiology>
   <optimizer_convergence_criterion>{a["tolerance"]}</optimizer_convergence_criterion>
   <optimizer_max_iterations>2000</optimizer_max_iterations>
  </StaticOptimization>
 </objects></AnalysisSet>
 <external_loads_file>{a["loads"]}</external_loads_file>
 <coordinates_file>{a["coordinates"]}</coordinates_file>
 <lowpass_cutoff_frequency_for_coordinates>{a["lowpass"]}</lowpass_cutoff_frequency_for_coordinates>
</AnalyzeTool></OpenSimDocument>
'''
path = a["out_dir"] + "/setup_so.xml"
open(path, "w").write(setup)
tool = osim.AnalyzeTool(path)
ok = tool.run()
print("OK" if ok else "FAILED")
"""


@pytest.mark.opensim
def test_static_optimization_without_physiology_matches_opensim(
    opensim_data: Path, tmp_path: Path
) -> None:
    folder = opensim_data / "gait10dof18musc"
    t0, t1 = 0.5, 1.0
    args = dict(
        model=str(folder / "subject01.osim"),
        actuators=str(folder / "gait10dof_Reserve_Actuators.xml"),
        coordinates=str(folder / "subject01_walk_IK.mot"),
        loads=str(folder / "subject01_walk_grf.xml"),
        lowpass=6.0,
        t0=t0,
        t1=t1,
        physiology=False,
        out_dir=str(tmp_path),
        tolerance=1e-4,
    )
    r = subprocess.run(
        [sys.executable, "-c", OPENSIM_SO, json.dumps(args)],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=600,
    )
    assert r.returncode == 0 and "OK" in r.stdout, r.stdout[-2000:] + r.stderr[-2000:]
    ref = io.read_storage(tmp_path / "so_StaticOptimization_activation.sto")
    act, frc, rep = run_static_optimization(
        folder / "subject01.osim",
        folder / "subject01_walk_IK.mot",
        external_loads=folder / "subject01_walk_grf.xml",
        actuators=read_actuators(folder / "gait10dof_Reserve_Actuators.xml"),
        lowpass_hz=6.0,
        time_range=(t0, t1),
    )
    assert (rep["status"] == "optimal").all(), rep[rep["status"] != "optimal"]
    assert rep["torque_residual"].max() <= 1e-6
    # Same frames (OpenSim reports at the coordinate frames in the range).
    common = np.intersect1d(np.round(ref.index.to_numpy(), 6), np.round(act.index.to_numpy(), 6))
    assert common.size >= 0.9 * len(act)
    a = act.set_index(np.round(act.index.to_numpy(), 6)).loc[common]
    b = ref.set_index(np.round(ref.index.to_numpy(), 6)).loc[common]
    rms = {c: float(np.sqrt(np.mean((a[c] - b[c]) ** 2))) for c in act.columns if c in b.columns}
    assert len(rms) == act.shape[1]
    worst = max(rms, key=rms.get)
    print(f"SO vs OpenSim: {len(common)} frames, worst {worst} RMS {rms[worst]:.2e}")
    assert all(v <= 0.01 for k, v in rms.items() if k in act.columns[:18]), sorted(
        rms.items(), key=lambda kv: -kv[1]
    )[:5]
