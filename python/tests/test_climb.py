"""The Python package against the command line's JSON on the bundled robots and stances:
the same numbers, numpy shapes and dtypes, errors with the CLI's messages."""

import json
import math
import os
import pathlib
import subprocess

import numpy as np
import pytest

import climb

ROOT = pathlib.Path(__file__).resolve().parents[2]
LEMUR = str(ROOT / "robots" / "lemur.urdf")
FREE_FLYER = str(ROOT / "robots" / "free_flyer.urdf")
WALL = str(ROOT / "holds" / "lemur_wall.yaml")
CHIMNEY = str(ROOT / "holds" / "chimney.yaml")


def cli(*args):
    """The climb binary's JSON (CLIMB_BIN, else the debug build of the test command)."""
    exe = os.environ.get("CLIMB_BIN", str(ROOT / "target" / "debug" / "climb"))
    out = subprocess.run([exe, *args], capture_output=True, text=True, cwd=ROOT)
    assert out.returncode in (0, 1), out.stderr
    return json.loads(out.stdout)


def test_model_names_sizes_and_robot_json():
    m = climb.Model.from_urdf(LEMUR)
    assert (m.name, m.nq, m.nv, m.base_type) == ("lemur", 12, 18, "floating")
    assert m.mass == pytest.approx(7.0, abs=1e-9)
    assert m.end_effector_names == ["fl_finger", "fr_finger", "rl_finger", "rr_finger"]
    assert m.joint_names[:3] == ["fl_shoulder", "fl_elbow", "fl_wrist"]
    assert m.joint_index("rr_wrist") == 11
    assert m.torque_limits == [3.0] * 12
    q = m.q_from_dict({"fl_elbow": 0.5})
    assert q.dtype == np.float64 and q.shape == (12,) and q[1] == 0.5 and q.sum() == 0.5
    assert m.to_dict() == cli("robot", LEMUR, "--json")
    ff = climb.Model.from_urdf(FREE_FLYER)
    assert (ff.base_type, ff.nv) == ("planar", 7)
    text = pathlib.Path(LEMUR).read_text()
    assert climb.Model.from_urdf_string(text).nq == 12


def test_kinematics_equal_the_cli_json():
    m = climb.Model.from_urdf(LEMUR)
    q = {"fl_shoulder": 0.3, "fr_elbow": -0.7, "rl_wrist": 0.2}
    base = [0.1, -0.2, 0.5, 0.3, -0.1, 1.2]
    k = climb.kinematics(m, base=base, q=q, dynamics=True)
    assert k["contact_positions"].shape == (4, 3)
    assert k["contact_jacobians"].shape == (4, 3, 18)
    assert k["com_jacobian"].shape == (3, 18)
    assert k["mass_matrix"].shape == (18, 18) and k["bias"].shape == (18,)
    assert all(a.dtype == np.float64 for a in k.values())
    doc = cli(
        "kinematics",
        LEMUR,
        "--base=" + ",".join(map(str, base)),
        "--q=" + ",".join(f"{n}={v}" for n, v in q.items()),
        "--dynamics",
        "--json",
    )
    for i, e in enumerate(doc["end_effectors"]):
        assert np.array_equal(k["contact_positions"][i], e["position"])
        for j, name in enumerate(m.joint_names):
            assert np.array_equal(k["contact_jacobians"][i][:, 6 + j], e["jacobian"][name])
        assert np.array_equal(k["contact_jacobians"][i][:, :6], np.array(e["base_jacobian"]))
    assert np.array_equal(k["com"], doc["com"])
    assert np.array_equal(k["mass_matrix"], np.array(doc["mass_matrix"]))
    assert np.array_equal(k["bias"], doc["bias"])
    # The gravity vector's joint part, and a 4 × 4 or quaternion base give the same numbers.
    for j, name in enumerate(m.joint_names):
        assert k["gravity"][6 + j] == doc["gravity"]["joints"][name]
    c, s = math.cos(0.5), math.sin(0.5)
    as_matrix = [[c, -s, 0, 0.1], [s, c, 0, 0.2], [0, 0, 1, 0.3], [0, 0, 0, 1]]
    as_quaternion = [0.1, 0.2, 0.3, 0, 0, math.sin(0.25), math.cos(0.25)]
    a = climb.kinematics(m, base=as_matrix)["contact_positions"]
    b = climb.kinematics(m, base=as_quaternion)["contact_positions"]
    assert np.allclose(a, b, atol=1e-14)


def test_check_equals_the_cli_json_and_reads_as_attributes():
    m = climb.Model.from_urdf(LEMUR)
    wall = climb.HoldSet.from_yaml(WALL)
    assert "feasible" in wall.stance_names and len(wall.hold_ids) >= 4
    r = climb.check(m, wall, stance="feasible")
    assert r.feasible and r.status == "feasible"
    assert r.min_max_torque_ratio == pytest.approx(0.7456, abs=1e-4)
    assert r.friction_margin == pytest.approx(0.1367, abs=1e-3)
    assert set(r.torques) == set(m.joint_names)
    assert r.forces.shape == (4, 3) and r.forces.sum(axis=0)[2] == pytest.approx(7 * 9.81)
    assert r.torque_margin == pytest.approx(r.friction_margin, abs=1e-3)  # the common margin
    assert m.joint_limits.shape == (12, 2) and m.joint_limits[0].tolist() == [-1.2, 1.2]
    assert r.to_dict() == cli("check", LEMUR, WALL, "--stance", "feasible", "--json")
    j1 = climb.check(m, wall, stance="feasible", objective="torque")
    assert j1.objective == pytest.approx(4.7673, abs=1e-4)
    assert j1.to_dict() == cli(
        "check", LEMUR, WALL, "--stance", "feasible", "--objective", "torque", "--json"
    )
    bad = climb.check(m, wall, stance="overloaded")
    assert not bad.feasible and bad.diagnosis and "torque" in bad.diagnosis[0]["kind"]
    assert "INFEASIBLE" in str(bad)
    # Contacts and joints given in Python; the planar Free-Flyer in its chimney.
    r = climb.check(
        m,
        wall,
        contacts={"fl_finger": "fl_jug", "rl_finger": "rl_jug", "fr_finger": "fr_ledge"},
        base="auto",
    )
    assert r.feasible
    ff = climb.check(climb.Model.from_urdf(FREE_FLYER), climb.HoldSet.from_yaml(CHIMNEY), stance="start")
    assert ff.feasible


def test_hold_sets_from_strings_and_dicts_are_checked_the_same_way():
    d = {
        "holds": [{"id": "g", "position": [0, 0, 0], "normal": [0, 0, 1], "friction": 0.5}],
    }
    h = climb.HoldSet.from_dict(d)
    assert h.hold_ids == ["g"] and list(h.gravity) == [0, 0, -9.81]
    d["holds"][0]["friction"] = -1
    with pytest.raises(climb.YamlError, match="friction"):
        climb.HoldSet.from_dict(d)
    with pytest.raises(climb.YamlError, match="<string>"):
        climb.HoldSet.from_string("holds: [{id: g}]")


def test_errors_carry_the_cli_messages_and_python_types():
    with pytest.raises(climb.ClimbError, match="nope.urdf"):
        climb.Model.from_urdf("nope.urdf")
    with pytest.raises(climb.UrdfError, match="<string>:1: invalid URDF: <joint>: missing attribute"):
        climb.Model.from_urdf_string("<robot name='x'><link name='a'/><joint/></robot>")
    m = climb.Model.from_urdf(LEMUR)
    wall = climb.HoldSet.from_yaml(WALL)
    with pytest.raises(climb.InvalidInputError, match="fl_elbw"):
        m.q_from_dict({"fl_elbw": 1.0})
    with pytest.raises(climb.InvalidInputError, match="stance"):
        climb.check(m, wall, stance="no_such_stance")
    with pytest.raises(climb.UnreachableError, match="short"):
        climb.check(m, wall, contacts={"fl_finger": "fl_jug"}, base=[5, 5, 5, 0, 0, 0])
    with pytest.raises(ValueError, match="9 values for 12"):
        climb.kinematics(m, q=[0.0] * 9)
    with pytest.raises(ValueError, match="4 × 4"):
        climb.kinematics(m, base=[[1, 0, 0], [0, 1, 0], [0, 0, 1]])
    with pytest.raises(climb.InvalidInputError, match="base"):
        climb.kinematics(m, base=[float("nan"), 0, 0, 0, 0, 0])
    with pytest.raises(ValueError, match="objective"):
        climb.check(m, wall, stance="feasible", objective="fastest")
    with pytest.raises(TypeError):
        climb.check(m, "not a hold set", stance="feasible")


def test_collide_equals_the_cli_json():
    m = climb.Model.from_urdf(LEMUR)
    wall = climb.HoldSet.from_yaml(WALL)
    doc = climb.collide(m, wall, stance="feasible")
    assert doc == cli("collide", LEMUR, "--holds", WALL, "--stance", "feasible", "--json")
    folded = climb.collide(m, q={"fl_elbow": 2.2, "fl_wrist": 1.2}, margin=0.01)
    assert folded == cli("collide", LEMUR, "--q", "fl_elbow=2.2,fl_wrist=1.2", "--margin", "0.01", "--json")
    with pytest.raises(ValueError, match="stance needs holds"):
        climb.collide(m, stance="feasible")


def test_calls_release_the_gil():
    # One long call (a 3.5 s simulation) in a thread: with the GIL released the main thread
    # keeps running Python meanwhile; held, it could not run at all until the call returned.
    import threading

    scenario = str(ROOT / "scenarios" / "lemur_maneuver.yaml")
    started = threading.Event()
    done = threading.Event()

    def work():
        started.set()
        try:
            climb.simulate(scenario)
        finally:
            done.set()

    t = threading.Thread(target=work)
    t.start()
    started.wait()
    spins = 0
    while not done.is_set():
        spins += 1
    t.join()
    assert spins > 1000, spins


def test_a_public_robot_reads_the_same_from_python_as_from_the_cli():
    # Go1 from example-robot-data (fetched by scripts/test): floating base, meshes absent.
    erd = ROOT / "target" / "example-robot-data" / "6.0.0" / "robots"
    go1 = erd / "go1_description" / "urdf" / "go1.urdf"
    if not go1.is_file():
        pytest.skip("example-robot-data not fetched (scripts/fetch-example-robot-data)")
    m = climb.Model.from_urdf(str(go1))
    assert m.end_effector_names == ["FR_foot", "FL_foot", "RR_foot", "RL_foot"]
    assert m.to_dict() == cli("robot", str(go1), "--json")
    q = {"FR_thigh_joint": 0.8, "FR_calf_joint": -1.5, "RL_hip_joint": 0.1}
    k = climb.kinematics(m, q=q, base=[0, 0, 0.3, 0.05, -0.02, 0.4], dynamics=True)
    doc = cli(
        "kinematics",
        str(go1),
        "--q=" + ",".join(f"{n}={v}" for n, v in q.items()),
        "--base=0,0,0.3,0.05,-0.02,0.4",
        "--dynamics",
        "--json",
    )
    for i, e in enumerate(doc["end_effectors"]):
        assert np.array_equal(k["contact_positions"][i], e["position"])
    assert np.array_equal(k["mass_matrix"], np.array(doc["mass_matrix"]))
    assert np.array_equal(k["bias"], doc["bias"])
