"""The CFC controller from Python: torques within limits, forces that balance the robot,
written into the caller's array, and a state it cannot act on handled as in Rust."""

import pathlib

import numpy as np
import pytest
import yaml

import climb

ROOT = pathlib.Path(__file__).resolve().parents[2]
LEMUR = str(ROOT / "robots" / "lemur.urdf")
WALL = str(ROOT / "holds" / "lemur_wall.yaml")


@pytest.fixture(scope="module")
def lemur():
    return climb.Model.from_urdf(LEMUR), climb.HoldSet.from_yaml(WALL)


def test_cfc_at_rest_balances_the_robot_within_its_limits(lemur):
    m, wall = lemur
    c = climb.CfcController(m, wall, stance="feasible")
    base, q = c.start_base, c.start_q
    assert base.shape == (7,) and q.shape == (12,)
    tau = c.step(0.0, base, q, np.zeros(m.nv))
    assert tau.dtype == np.float64 and tau.shape == (12,)
    assert np.all(np.abs(tau) <= 3.0 + 1e-9) and np.all(np.isfinite(tau))
    assert not c.degraded
    # At rest on the trajectory the desired wrench is 0: the planned forces carry the weight.
    total = sum(c.planned_force(i) for i in range(4))
    assert total == pytest.approx([0.0, 0.0, m.mass * 9.81], abs=1e-6)
    # Into the caller's array, the same numbers.
    out = np.empty(12)
    r = c.step(0.0, base, q, np.zeros(m.nv), out=out)
    assert r is out and np.array_equal(out, tau)


def test_cfc_asked_for_a_least_normal_force_keeps_every_contact_loaded(lemur):
    m, wall = lemur
    # The stance's contacts in the model's end-effector order, each with its hold's normal.
    data = yaml.safe_load(pathlib.Path(WALL).read_text())
    normal = {h["id"]: np.array(h["normal"]) for h in data["holds"]}
    stance = next(s for s in data["stances"] if s["name"] == "feasible")["contacts"]
    normals = [normal[stance[e]] for e in m.end_effector_names if e in stance]
    plain = climb.CfcController(m, wall, stance="feasible")
    loaded = climb.CfcController(m, wall, stance="feasible", least_normal_force=10.0)
    base, q = plain.start_base, plain.start_q
    plain.step(0.0, base, q, np.zeros(m.nv))
    loaded.step(0.0, base, q, np.zeros(m.nv))
    assert not loaded.degraded
    fn = [float(loaded.planned_force(i) @ n) for i, n in enumerate(normals)]
    f0 = [float(plain.planned_force(i) @ n) for i, n in enumerate(normals)]
    assert min(f0) < 10.0 and min(fn) >= 10.0 - 1e-6, (f0, fn)
    total = sum(loaded.planned_force(i) for i in range(4))
    assert total == pytest.approx([0.0, 0.0, m.mass * 9.81], abs=1e-6)
    for bad in (-1.0, float("nan")):
        with pytest.raises(climb.InvalidInputError):
            climb.CfcController(m, wall, stance="feasible", least_normal_force=bad)


def test_cfc_pushes_back_against_a_displaced_chassis(lemur):
    m, wall = lemur
    c = climb.CfcController(
        m, wall, stance="feasible", trajectory=[(0.0, [0.0] * 6), (1.0, [0, 0, 0.01, 0, 0, 0])]
    )
    base, q = c.start_base, c.start_q
    still = c.step(0.0, base, q, np.zeros(m.nv)).copy()
    # Later on the trajectory the chassis should be 1 cm up: the controller asks for more.
    later = c.step(1.0, base, q, np.zeros(m.nv))
    assert np.linalg.norm(later - still) > 1e-3
    assert np.all(np.abs(later) <= 3.0 + 1e-9)


def test_cfc_refuses_wrong_sizes_and_holds_on_through_nan(lemur):
    m, wall = lemur
    c = climb.CfcController(m, wall, stance="feasible")
    base, q = c.start_base, c.start_q
    tau = c.step(0.0, base, q, np.zeros(m.nv)).copy()
    with pytest.raises(ValueError, match="q and v"):
        c.step(0.0, base, q[:5], np.zeros(m.nv))
    with pytest.raises(ValueError, match="base"):
        c.step(0.0, base[:3], q, np.zeros(m.nv))
    with pytest.raises(ValueError, match="out"):
        c.step(0.0, base, q, np.zeros(m.nv), out=np.empty(3))
    bad = q.copy()
    bad[2] = np.nan
    held = c.step(0.01, base, bad, np.zeros(m.nv))
    assert c.degraded and np.array_equal(held, tau)
    with pytest.raises(climb.InvalidInputError):
        climb.CfcController(m, wall, stance="no_such")


def test_a_loaded_scenario_runs_as_its_file_does():
    path = ROOT / "scenarios" / "lemur_maneuver.yaml"
    sc = climb.Scenario(path)
    assert (sc.duration, sc.physics_rate, sc.controller_rate) == (3.5, 2000.0, 200.0)
    assert "lemur_maneuver.yaml" in repr(sc)
    a = climb.simulate(sc, "cfc", duration=0.5)
    b = climb.simulate(str(path), "cfc", duration=0.5)
    assert a["summary"] == b["summary"]
    assert np.array_equal(a["tau"], b["tau"]) and len(a["t"]) == 100
    # A shorter run leaves the loaded scenario as it was: the next one is whole.
    assert climb.simulate(sc, "joint", duration=1.0)["summary"]["duration"] == pytest.approx(1.0)
    assert climb.simulate(sc, "cfc")["summary"]["duration"] == pytest.approx(3.5)
    with pytest.raises(climb.ClimbError, match="nope.yaml"):
        climb.Scenario(ROOT / "scenarios" / "nope.yaml")


def test_simulate_returns_the_cli_summary_and_numpy_series():
    import json
    import os
    import subprocess

    scenario = str(ROOT / "scenarios" / "lemur_maneuver.yaml")
    r = climb.simulate(scenario, controller="cfc", duration=1.0)
    exe = os.environ.get("CLIMB_BIN", str(ROOT / "target" / "debug" / "climb"))
    cli = subprocess.run(
        [exe, "sim", scenario, "--controller", "cfc", "--duration", "1", "--json"],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert r["summary"] == json.loads(cli.stdout)
    n = len(r["t"])
    assert n == 200  # 1 s at 200 Hz
    assert r["position"].shape == (n, 3) and r["tau"].shape == (n, 12)
    assert r["orientation"].shape == (n, 4) and r["q"].shape == (n, 12)
    assert r["forces"].shape == (n, 4, 3) and r["slips"] == []
    assert np.allclose(np.linalg.norm(r["orientation"], axis=1), 1.0, atol=1e-12)
    # Held on the wall: the contact forces carry the weight at every tick after the first
    # (recorded before any physics step), within the chassis' small accelerations.
    assert np.allclose(r["forces"][1:].sum(axis=1)[:, 2], 7.0 * 9.81, rtol=0.05)
    assert r["friction_usage"].shape == (n, 4) and len(r["contacts"]) == 4
    assert r["joints"] == climb.Model.from_urdf(LEMUR).joint_names
    assert np.all(np.abs(r["tau"]) <= 3.0 + 1e-9)
    assert r["error"].max() == pytest.approx(r["summary"]["max_tracking_error"], rel=1e-12)
    with pytest.raises(ValueError, match="controller"):
        climb.simulate(scenario, controller="pid")
    with pytest.raises(climb.InvalidInputError, match="duration"):
        climb.simulate(scenario, duration=-1.0)


def test_joint_control_holds_the_stance_torques_at_its_plan(lemur):
    m, wall = lemur
    j = climb.JointController(m, wall, stance="feasible", duration=1.0)
    c = climb.CfcController(m, wall, stance="feasible")
    tau = j.step(0.0, c.start_base, c.start_q, np.zeros(m.nv))
    assert tau.shape == (12,) and np.all(np.abs(tau) <= 3.0 + 1e-9) and not j.degraded
    # On its plan, at rest, the PD adds nothing: the torques are the ones holding the stance.
    assert np.linalg.norm(tau) > 0.1
    bad = c.start_q.copy()
    bad[0] = np.inf
    j.step(0.005, c.start_base, bad, np.zeros(m.nv))
    assert j.degraded


def test_the_force_program_is_built_once_and_re_solved(lemur):
    m, wall = lemur
    c = climb.CfcController(m, wall, stance="feasible")
    p = climb.ForceProgram(m, wall, stance="feasible")
    p.update(c.start_base, c.start_q)
    assert p.solve() == "solved"
    # The paper's J1 optimum of the stance (as `climb check --objective torque`).
    assert p.objective == pytest.approx(4.7673, abs=1e-4)
    f, tau = p.forces(), p.torques()
    assert f.shape == (4, 3) and tau.shape == (12,)
    assert f.sum(axis=0) == pytest.approx([0, 0, m.mass * 9.81], abs=1e-6)
    assert np.all(np.abs(tau) <= 3.0 + 1e-9)
    # Asked to push the chassis up by 40 N as well, it needs more (or cannot).
    p.update(c.start_base, c.start_q, w_des=np.array([0, 0, 40.0, 0, 0, 0]))
    st = p.solve()
    assert st in ("solved", "infeasible")
    if st == "solved":
        assert p.forces().sum(axis=0)[2] == pytest.approx(m.mass * 9.81 + 40.0, abs=1e-6)
    with pytest.raises(ValueError, match="variant"):
        climb.ForceProgram(m, wall, stance="feasible", variant="fastest")


def test_plan_equals_the_cli_and_its_file_runs_as_a_climb(tmp_path):
    # The bundled climb's first 0.1 m: the same plan as `climb plan --json`, and the plan file
    # it writes runs in the simulator under CFC without a fall.
    import json
    import os
    import subprocess

    model = climb.Model.from_urdf(str(ROOT / "robots/lemur.urdf"))
    holds = climb.HoldSet.from_yaml(str(ROOT / "holds/lemur_climb_wall.yaml"))
    out = tmp_path / "plan.yaml"
    doc = climb.plan(
        model, holds, "start", "height=0.6", torque_limit=3.0, out=str(out),
        robot_file=str(ROOT / "robots/lemur.urdf"),
        holds_file=str(ROOT / "holds/lemur_climb_wall.yaml"),
    )
    assert doc["found"] is True
    assert len(doc["steps"]) >= 2
    assert doc["height_gain"] >= 0.1 - 1e-9
    exe = os.environ.get("CLIMB_BIN", str(ROOT / "target/debug/climb"))
    cli = subprocess.run(
        [exe, "plan", "robots/lemur.urdf", "holds/lemur_climb_wall.yaml", "--stance", "start",
         "--goal", "height=0.6", "--torque-limit", "3", "--json"],
        cwd=ROOT, capture_output=True, text=True, check=True,
    )
    cli_doc = json.loads(cli.stdout)
    assert [(s["limb"], s["to"]) for s in cli_doc["steps"]] == [(s["limb"], s["to"]) for s in doc["steps"]]
    assert cli_doc["steps"][0]["limb_path"]["q"] == doc["steps"][0]["limb_path"]["q"]
    r = climb.simulate(str(out), "cfc")
    assert r["summary"]["fell"] is False
    assert r["summary"]["completed"] is True
    # One candidate a node, as `--branching 1`: the same plan, found by a second, wider
    # search (iterative broadening).
    narrow = climb.plan(model, holds, "start", "height=0.6", torque_limit=3.0, branching=1)
    cli = subprocess.run(
        [exe, "plan", "robots/lemur.urdf", "holds/lemur_climb_wall.yaml", "--stance", "start",
         "--goal", "height=0.6", "--torque-limit", "3", "--branching", "1", "--json"],
        cwd=ROOT, capture_output=True, text=True, check=True,
    )
    cli_narrow = json.loads(cli.stdout)
    assert narrow["stats"]["passes"] == cli_narrow["stats"]["passes"] >= 2
    assert [(s["limb"], s["to"]) for s in narrow["steps"]] == [(s["limb"], s["to"]) for s in cli_narrow["steps"]]
    # Planned in the start's plane, no search off it ran; an off-plane reach past 1 m is the
    # CLI's error.
    assert doc["stats"]["off_plane"] is False and cli_doc["stats"]["off_plane"] is False
    with pytest.raises(climb.InvalidInputError, match="off-plane"):
        climb.plan(model, holds, "start", "height=0.6", off_plane=2.0)
    # A bad goal is the CLI's error, and so is a weight under 1.
    with pytest.raises(climb.InvalidInputError, match="unknown goal"):
        climb.plan(model, holds, "start", "up=1")
    with pytest.raises(climb.InvalidInputError, match="weight"):
        climb.plan(model, holds, "start", "height=0.6", weight=0.5)
    # From contacts alone, the base searched from the holds: as `climb plan --base auto`.
    contacts = {f"{k}_finger": f"{k}_start" for k in ("fl", "fr", "rl", "rr")}
    auto = climb.plan(model, holds, None, "height=0.7", torque_limit=3.0,
                      contacts=contacts, base="auto")
    cli = subprocess.run(
        [exe, "plan", "robots/lemur.urdf", "holds/lemur_climb_wall.yaml", "--contacts",
         ",".join(f"{k}={v}" for k, v in contacts.items()), "--base", "auto",
         "--goal", "height=0.7", "--torque-limit", "3", "--json"],
        cwd=ROOT, capture_output=True, text=True, check=True,
    )
    cli_auto = json.loads(cli.stdout)
    assert auto["found"] is True and auto["start"]["base"] == cli_auto["start"]["base"]
    assert [(s["limb"], s["to"]) for s in auto["steps"]] == [(s["limb"], s["to"]) for s in cli_auto["steps"]]
    with pytest.raises(ValueError, match="not both"):
        climb.plan(model, holds, "start", "height=0.6", contacts=contacts)


def test_a_scenarios_controller_steps_on_any_state_and_refuses_bad_input():
    """`climb.Controller`: the climb's controller of scenarios/lemur_climb.yaml on its own
    start state gives torques within the limits; the wrong controller kind, a forces array
    of the wrong shape or not finite are ValueErrors."""
    import climb
    import numpy as np

    sc = climb.Scenario(str(ROOT / "scenarios" / "lemur_climb.yaml"))
    c = climb.Controller(sc, "cfc")
    names = c.end_effector_names
    assert names == ["fl_finger", "fr_finger", "rl_finger", "rr_finger"]
    # The holds it may touch: the four start holds and one per limb move's new hold.
    assert len(c.holds) >= 4 and {h[0] for h in c.holds} == set(names)
    nv = 6 + len(c.start_q)
    tau = c.step(0.0, c.start_base, c.start_q, np.zeros(nv), forces=np.zeros((4, 3)))
    assert tau.shape == (len(c.start_q),) and np.all(np.abs(tau) <= 3.0 + 1e-9)
    assert c.schedule == 0.0 and not c.finished
    with pytest.raises(ValueError, match="give cfc or joint"):
        climb.Controller(sc, "pid")
    with pytest.raises(ValueError, match="forces"):
        c.step(0.005, c.start_base, c.start_q, np.zeros(nv), forces=np.zeros((3, 3)))
    bad = np.zeros((4, 3))
    bad[1, 2] = np.nan
    with pytest.raises(ValueError, match="not finite"):
        c.step(0.005, c.start_base, c.start_q, np.zeros(nv), forces=bad)
    j = climb.Controller(sc, "joint")
    assert j.step(0.0, j.start_base, j.start_q, np.zeros(nv)).shape == (len(c.start_q),)
