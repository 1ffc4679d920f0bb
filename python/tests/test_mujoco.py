"""climb's CFC controller in MuJoCo (examples/mujoco_cfc.py): Lemur's wall manoeuvre
(scenarios/lemur_maneuver.yaml) on MuJoCo's own frictional contacts must hold on, keep its
torques within the limits and track the chassis as well as (same order as) climb's own
simulator. Skipped without the `mujoco` package."""

import importlib.util
import os
import pathlib
import time

import pytest

mujoco = pytest.importorskip("mujoco")

ROOT = pathlib.Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "mujoco_cfc.py"
FULL = 3.5  # s, the scenario's duration
WALL_BUDGET = 20.0  # s of wall time for the MuJoCo run

# Tolerances
TORQUE_TOL = 1e-9  # peak |τ|/τmax ≤ 1 + this: the controller's torques are within the limits
TRACK_FACTOR = 3.0  # MuJoCo's max / RMS tracking error ≤ 3 × climb's own ...
TRACK_FLOOR = 1e-5  # ... or 10 µm, whichever is larger (climb's is ~1e-18 m while the plan
#                     is still at rest, t < 0.5 s, should the run be shortened)
TRACK_ABS = 1e-3  # m, an absolute bound without climb's figures: 10 × climb's 0.1 mm, < 2 %
#                   of the 57 mm move, 20 % of the 5 mm slip threshold
FORCE_TOL = 1.0  # N, |MuJoCo's contact force − the controller's plan| (weight 68.7 N)
PEAK_TOL = 0.25  # |peak torque ratio − climb's|: torque peaks of the same order


def load_example():
    spec = importlib.util.spec_from_file_location("mujoco_cfc", EXAMPLE)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def example():
    return load_example()


@pytest.fixture(scope="module")
def result(example):
    """The MuJoCo run: the full 3.5 s when it fits the wall-time budget (estimated from a
    0.25 s run), else as much of it as fits (at least 1 s: the move starts at 0.5 s)."""
    t0 = time.perf_counter()
    example.run(0.25)
    estimate = (time.perf_counter() - t0) * FULL / 0.25
    duration = FULL if estimate < WALL_BUDGET else max(1.0, round(FULL * WALL_BUDGET / estimate, 2))
    return example.run(duration)


def climb_bin():
    exe = os.environ.get("CLIMB_BIN", str(ROOT / "target" / "debug" / "climb"))
    if not (os.path.isfile(exe) and os.access(exe, os.X_OK)):
        pytest.skip(f"no climb binary at {exe} (set CLIMB_BIN)")
    return exe


@pytest.fixture(scope="module")
def reference(example, result):
    """climb's own simulator on the same scenario, for the same duration."""
    return example.climb_reference(result["duration"], climb_bin=climb_bin())


def test_free_joint_velocity_convention(example):
    # qvel[0:3]: body-origin velocity in world axes; qvel[3:6]: ω in the body frame.
    assert example.verify_free_joint_velocity(example.build_robot_only()) < 1e-8


def test_holds_on_without_slipping(example, result):
    assert not result["fell"], result["stopped"]
    assert result["stopped"] is None
    assert result["contacts_at_start"] == 4
    assert result["contact_lost_ticks"] == 0
    assert result["slips"] == []
    assert result["max_fingertip_drift"] < example.SLIP_TOL
    # MuJoCo's contact forces stay inside the true cone and are the ones the controller planned
    assert result["max_friction_usage"] <= 1.0
    assert result["max_force_vs_plan"] < FORCE_TOL


def test_torques_within_limits(result):
    assert result["peak_torque_ratio"] <= 1.0 + TORQUE_TOL
    assert result["peak_demand_ratio"] <= 1.0 + TORQUE_TOL


def test_tracks_the_chassis(result):
    assert result["ticks"] == round(result["duration"] * 200)
    assert result["max_tracking_error"] < TRACK_ABS
    # at most a few ticks where the controller's program had to fall back (climb's: none)
    assert result["degraded_ticks"] <= 0.05 * result["ticks"]


def test_same_order_as_climbs_own_simulator(result, reference):
    assert not reference["fell"] and reference["slips"] == []
    for key in ("max_tracking_error", "rms_tracking_error"):
        bound = max(TRACK_FACTOR * reference[key], TRACK_FLOOR)
        assert result[key] <= bound, (key, result[key], reference[key])
    assert abs(result["peak_torque_ratio"] - reference["peak_torque_ratio"]) <= PEAK_TOL


def test_control_wrong_angular_velocity_frame_loses_the_holds(result):
    """Control: the same run with MuJoCo's body-frame ω passed as if it were world-frame
    (the convention the example converts) must go wrong — the conventions are exercised and
    the checks above can fail. It loses them at about 2 s: only with the full run."""
    if result["duration"] < FULL - 1e-9:
        pytest.skip("the MuJoCo run was shortened (slow machine); the control needs the full 3.5 s")
    ex = load_example()  # a fresh module, patched here only
    right = ex.read_climb_state

    def wrong(d, jmap):
        base7, q, v = right(d, jmap)
        v = v.copy()
        v[3:6] = d.qvel[3:6]
        return base7, q, v

    ex.read_climb_state = wrong
    r = ex.run(FULL)
    assert r["fell"] or r["slips"] or r["max_force_vs_plan"] > 10 * FORCE_TOL


def test_a_planned_climb_runs_in_mujoco_as_in_climbs_own_simulator():
    """examples/mujoco_climb.py: the bundled climb's first 30 s (four limb moves: shift,
    unload, break-away, swing, touch-down by MuJoCo's sensed contact force, load) driven by
    `climb.Controller` on MuJoCo's state and forces: nothing falls or slips, the new holds
    are touched, and the chassis ends where climb's own simulator puts it (to 1 mm)."""
    spec = importlib.util.spec_from_file_location("mujoco_climb", ROOT / "examples" / "mujoco_climb.py")
    mc = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mc)
    import climb
    import numpy as np

    scenario = ROOT / "scenarios" / "lemur_climb.yaml"
    r = mc.run(scenario, duration=30.0)
    assert not r["fell"], r
    assert r["slips"] == 0, r
    # The four start contacts, then one touch per limb move at least.
    assert r["touches"] >= 4 + 3, r
    ours = climb.simulate(str(scenario), "cfc", duration=30.0)
    gap = float(np.linalg.norm(np.asarray(r["end"]) - ours["position"][-1]))
    assert gap < 1e-3, (gap, r["end"], ours["position"][-1])
    assert r["height_gain"] > 0.05, r
    assert r["wall_time"] < WALL_BUDGET, r
