"""Sweeps and Monte Carlo trials from Python: the same lines as the CLI's, shards that
concatenate into the whole, and the same results on a Dask LocalCluster with two workers."""

import json
import os
import pathlib
import subprocess

import pytest

import climb

ROOT = pathlib.Path(__file__).resolve().parents[2]
LEMUR = str(ROOT / "robots" / "lemur.urdf")
WALL = str(ROOT / "holds" / "lemur_wall.yaml")
TRIALS = str(ROOT / "scenarios" / "free_flyer_chimney_trials.yaml")
VARY = {"base.y": (-0.05, 0.05, 4), "base.z": (0.45, 0.55, 3)}


def cli_lines(*args):
    exe = os.environ.get("CLIMB_BIN", str(ROOT / "target" / "debug" / "climb"))
    out = subprocess.run([exe, *args], capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    return [json.loads(line) for line in out.stdout.splitlines()]


def test_sweep_matches_the_cli_line_for_line_and_shards_concatenate():
    model, holds = climb.Model.from_urdf(LEMUR), climb.HoldSet.from_yaml(WALL)
    out = climb.sweep(model, holds, VARY, stance="feasible", objective="torque")
    lines = cli_lines("sweep", LEMUR, WALL, "--stance", "feasible", "--objective", "torque",
                      "--vary", "base.y=-0.05:0.05:4", "--vary", "base.z=0.45:0.55:3",
                      "--jsonl", "-")
    assert out["points"] == lines
    assert out["summary"]["points"] == 12
    assert out["summary"]["feasible"] == sum(p["feasible"] for p in lines)
    parts = [climb.sweep(model, holds, VARY, stance="feasible", objective="torque",
                         shard=(i, 3))["points"] for i in range(3)]
    assert [p for part in parts for p in part] == out["points"]
    with pytest.raises(climb.ClimbError, match="base.w"):
        climb.sweep(model, holds, {"base.w": (0, 1, 2)}, stance="feasible")


def test_trials_are_reproducible_and_cfc_beats_joint_control():
    a = climb.trials(TRIALS, 6, seed=2)
    b = climb.trials(TRIALS, 6, seed=2, shard=(1, 2))
    assert a["trials"][3:] == b["trials"]
    cfc, joint = a["summary"]["controllers"]["cfc"], a["summary"]["controllers"]["joint"]
    assert cfc["successes"] == 6 and joint["successes"] <= 1
    lo, hi = cfc["success_rate_95"]
    assert hi == 1.0 and 0.5 < lo < 0.7  # Wilson, 6 of 6: 0.610


def test_dask_local_cluster_gives_the_local_results():
    distributed = pytest.importorskip("dask.distributed")
    import climb.dask

    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        out = climb.dask.sweep(client, LEMUR, WALL, VARY, stance="feasible",
                               objective="torque", shards=3)
        model, holds = climb.Model.from_urdf(LEMUR), climb.HoldSet.from_yaml(WALL)
        local = climb.sweep(model, holds, VARY, stance="feasible", objective="torque")
        assert out["points"] == local["points"]
        assert out["summary"]["feasible"] == local["summary"]["feasible"]
        assert out["summary"]["shards"] == 3
        t = climb.dask.trials(client, TRIALS, 4, seed=9)
        here = climb.trials(TRIALS, 4, seed=9)
        assert t["trials"] == here["trials"]
        for c in ("cfc", "joint"):
            mine, theirs = t["summary"]["controllers"][c], here["summary"]["controllers"][c]
            assert mine["successes"] == theirs["successes"]
            assert mine["success_rate_95"] == pytest.approx(theirs["success_rate_95"], abs=1e-12)
