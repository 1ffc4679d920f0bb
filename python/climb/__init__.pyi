"""Type stubs of climb (the extension module climb._climb)."""

from os import PathLike
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, PathLike[str]]
_Pose = Union[Sequence[float], Sequence[Sequence[float]], npt.ArrayLike]

class ClimbError(Exception):
    """An error of climb, with the CLI's one-line message (file, line, element, value)."""

class UrdfError(ClimbError):
    """A URDF (or its meshes) that cannot be read or is not a valid robot."""

class YamlError(ClimbError):
    """A hold set, sidecar or scenario that cannot be read or is invalid."""

class UnreachableError(ClimbError):
    """An end effector that cannot reach its hold (the residual is in the message)."""

class InvalidInputError(ClimbError):
    """A value or name climb refuses (unknown names, non-finite or out-of-bounds numbers)."""

class Model:
    """A robot: loaded once from a URDF (and its sidecar), immutable."""

    @staticmethod
    def from_urdf(
        path: _Path, sidecar: Optional[_Path] = None, package_paths: Sequence[_Path] = ()
    ) -> "Model":
        """Loads a URDF file, with the sidecar NAME.yaml next to it unless `sidecar` names
        another; `package_paths` are searched for package:// meshes."""
    @staticmethod
    def from_urdf_string(
        text: str, sidecar: Optional[_Path] = None, package_paths: Sequence[_Path] = ()
    ) -> "Model":
        """Parses a URDF given as text."""
    @property
    def name(self) -> str:
        """The URDF robot name."""
    @property
    def nq(self) -> int:
        """Number of joint coordinates (the length of q)."""
    @property
    def nv(self) -> int:
        """Number of velocity coordinates (base ones, then joints)."""
    @property
    def base_type(self) -> str:
        """"floating", "planar" or "fixed"."""
    @property
    def mass(self) -> float:
        """Total mass (kg)."""
    @property
    def joint_names(self) -> List[str]:
        """The joint coordinates' names, in q order."""
    @property
    def velocity_names(self) -> List[str]:
        """The velocity coordinates' names (base ones, then joints), in v order."""
    @property
    def end_effector_names(self) -> List[str]:
        """The end-effector links (a surface contact once), in order."""
    @property
    def joint_limits(self) -> npt.NDArray[np.float64]:
        """Each joint coordinate's position limits (nq × 2; ±inf where unbounded)."""
    @property
    def torque_limits(self) -> List[Optional[float]]:
        """Each joint coordinate's torque limit (None: unlimited; 0: passive)."""
    @property
    def warnings(self) -> List[str]:
        """Warnings of the load."""
    def joint_index(self, name: str) -> int:
        """The index in q of joint `name`."""
    def q_from_dict(self, values: Mapping[str, float]) -> npt.NDArray[np.float64]:
        """q (length nq) from {joint: value}; joints not named are 0."""
    def to_dict(self) -> Dict[str, Any]:
        """The document of `climb robot --json`."""

class HoldSet:
    """Holds with friction cones, gravity, named stances and obstacles (a hold-set YAML)."""

    @staticmethod
    def from_yaml(path: _Path) -> "HoldSet":
        """Reads a hold-set YAML file."""
    @staticmethod
    def from_string(text: str, name: str = "<string>") -> "HoldSet":
        """Parses hold-set YAML text (`name` stands for the file in messages)."""
    @staticmethod
    def from_dict(data: Mapping[str, Any]) -> "HoldSet":
        """From a dict shaped like the YAML."""
    @property
    def hold_ids(self) -> List[str]:
        """The holds' ids, in order."""
    @property
    def stance_names(self) -> List[str]:
        """The named stances."""
    @property
    def gravity(self) -> npt.NDArray[np.float64]:
        """Gravity (m/s², world)."""

class CheckResult:
    """The result of `check`: the CLI's JSON document, with its main numbers as attributes."""

    @property
    def feasible(self) -> bool:
        """Whether the robot can hold the stance (forces, torques, collisions)."""
    @property
    def status(self) -> str:
        """"feasible", "infeasible" or "solver_failure"."""
    @property
    def min_max_torque_ratio(self) -> Optional[float]:
        """The smallest achievable max |τ|/τmax (≤ 1 when the limits can be met)."""
    @property
    def friction_margin(self) -> Optional[float]:
        """1 − the largest friction usage of the reported forces."""
    @property
    def objective(self) -> Optional[float]:
        """The objective's value (J1 + W·J2 of the reported forces)."""
    @property
    def forces(self) -> npt.NDArray[np.float64]:
        """The contact forces (contacts × 3, world, N)."""
    @property
    def torque_margin(self) -> Optional[float]:
        """1 − the largest torque usage of the reported forces."""
    @property
    def torques(self) -> Dict[str, float]:
        """{joint: τ} (N·m or N)."""
    @property
    def joints(self) -> Dict[str, float]:
        """{joint: q} of the stance."""
    @property
    def contacts(self) -> List[Dict[str, Any]]:
        """Per contact: {"link", "hold", "force", "friction_usage", ...}."""
    @property
    def diagnosis(self) -> List[Dict[str, Any]]:
        """Why not: [{"kind", "message", ...}]."""
    @property
    def collisions(self) -> List[Dict[str, Any]]:
        """[{"a", "b", "depth", "kind"}]."""
    def to_dict(self) -> Dict[str, Any]:
        """The whole document, equal to `climb check --json`'s."""

def kinematics(
    model: Model,
    base: Optional[_Pose] = None,
    q: Optional[Union[Mapping[str, float], Sequence[float]]] = None,
    gravity: Optional[Sequence[float]] = None,
    dynamics: bool = False,
    v: Optional[npt.ArrayLike] = None,
) -> Dict[str, npt.NDArray[np.float64]]:
    """Contact positions (ne × 3) and Jacobians (ne × 3 × nv), CoM (3) and its Jacobian
    (3 × nv), gravity (nv); with `dynamics`, mass_matrix (nv × nv) and bias (nv) at `v`."""

def check(
    model: Model,
    holds: HoldSet,
    stance: Optional[str] = None,
    contacts: Optional[Mapping[str, str]] = None,
    base: Optional[Union[_Pose, str]] = None,
    q: Optional[Mapping[str, float]] = None,
    *,
    objective: str = "margins",
    torque_limit: Optional[float] = None,
    centering: float = 0.0,
    cone: Optional[str] = None,
    collision: bool = True,
    margin: float = 0.0,
) -> CheckResult:
    """Can the robot hold this stance? As `climb check` (base may be "auto")."""

class CfcController:
    """climb's Cartesian Force Convex controller, stepped on the state of any simulator or
    robot: a PD loop on the chassis pose along a planned trajectory gives the desired wrench,
    and a linear program per tick turns it into joint torques within their limits and inside
    the holds' friction cones (planned with μ × friction_margin), each contact asked for at
    least `least_normal_force` N when it can have it (0, the default: the paper's program)."""

    def __init__(
        self,
        model: Model,
        holds: HoldSet,
        stance: Optional[str] = None,
        contacts: Optional[Mapping[str, str]] = None,
        base: Optional[_Pose] = None,
        q: Optional[Mapping[str, float]] = None,
        *,
        trajectory: Sequence[Tuple[float, Sequence[float]]] = (),
        kp: Optional[Sequence[float]] = None,
        kd: Optional[Sequence[float]] = None,
        centering: float = 0.01,
        friction_margin: float = 0.8,
        least_normal_force: float = 0.0,
        torque_limit: Optional[float] = None,
    ) -> None: ...
    def step(
        self,
        t: float,
        base: npt.NDArray[np.float64],
        q: npt.NDArray[np.float64],
        v: npt.NDArray[np.float64],
        out: Optional[npt.NDArray[np.float64]] = None,
    ) -> npt.NDArray[np.float64]:
        """Joint torques (nq) for time t, base pose (x, y, z, qx, qy, qz, qw, or x, y, z,
        roll, pitch, yaw), q (nq) and v (nv); written into `out` when given."""
    @property
    def degraded(self) -> bool:
        """Whether the last step degraded."""
    @property
    def demand(self) -> npt.NDArray[np.float64]:
        """The torques the last step asked for before clipping."""
    def planned_force(self, i: int) -> npt.NDArray[np.float64]:
        """The contact force the last step planned for contact i (world, N)."""
    @property
    def start_q(self) -> npt.NDArray[np.float64]:
        """The stance's joint coordinates."""
    @property
    def start_base(self) -> npt.NDArray[np.float64]:
        """The stance's base pose: x, y, z, qx, qy, qz, qw."""

class Controller:
    """A scenario's controller, "cfc" (for a climb's scenario the climb itself: each step
    unloads, breaks away, swings, touches down by sensed force or, without `forces`, by
    position, and loads) or "joint", stepped on the state of any simulator or robot exactly as
    `simulate` runs it."""

    def __init__(self, scenario: Scenario, kind: str = "cfc") -> None: ...
    def step(
        self,
        t: float,
        base: npt.ArrayLike,
        q: npt.ArrayLike,
        v: npt.ArrayLike,
        forces: Optional[npt.ArrayLike] = None,
        out: Optional[npt.NDArray[np.float64]] = None,
    ) -> npt.NDArray[np.float64]:
        """Torques (nq) for time t and the measured state (as CfcController.step); `forces`
        the sensed force of the holds on each end effector (end effectors × 3, world, N)."""
    @property
    def finished(self) -> bool:
        """Whether the run is over (a climb done, or stopped and held)."""
    @property
    def degraded(self) -> bool:
        """Whether the last step degraded."""
    @property
    def schedule(self) -> Optional[float]:
        """The climb's schedule clock at the last step (s), or None."""
    @property
    def demand(self) -> npt.NDArray[np.float64]:
        """The torques the last step asked for before clipping."""
    @property
    def end_effector_names(self) -> List[str]:
        """The end effectors (the rows of `forces`)."""
    @property
    def holds(self) -> List[Tuple[str, str, List[float], List[float], float]]:
        """The contacts it may make: (end effector, hold id, position, normal, μ), true holds."""
    @property
    def start_q(self) -> npt.NDArray[np.float64]:
        """The start's joint coordinates."""
    @property
    def start_base(self) -> npt.NDArray[np.float64]:
        """The start's base pose: x, y, z, qx, qy, qz, qw."""

class Scenario:
    """A simulation scenario (scenarios/*.yaml): loaded and validated once, immutable, to
    run any number of times."""

    def __init__(self, path: _Path) -> None: ...
    @property
    def duration(self) -> float:
        """Simulated duration (s)."""
    @property
    def physics_rate(self) -> float:
        """Physics rate (Hz)."""
    @property
    def controller_rate(self) -> float:
        """Controller rate (Hz)."""

def simulate(
    scenario: Union[_Path, Scenario], controller: str = "cfc", duration: Optional[float] = None
) -> Dict[str, Any]:
    """Runs a scenario (loaded, or its file) with climb's simulator: "summary" (the `climb sim --json` document)
    and "slips", and numpy series t (n), position and desired (n × 3), orientation (n × 4,
    quaternion x, y, z, w), q (n × nq), error (n), tau and demand (n × nq), forces
    (n × contacts × 3), friction_usage (n × contacts), with "joints" and "contacts" naming
    the columns."""

def sweep(
    model: Model,
    holds: HoldSet,
    vary: Mapping[str, Sequence[float]],
    stance: Optional[str] = None,
    contacts: Optional[Mapping[str, str]] = None,
    base: Optional[Any] = None,
    q: Optional[Mapping[str, float]] = None,
    *,
    samples: Optional[int] = None,
    seed: int = 0,
    shard: Optional[Tuple[int, int]] = None,
    objective: str = "margins",
    torque_limit: Optional[float] = None,
    centering: float = 0.0,
    cone: Optional[str] = None,
    collision: bool = True,
    margin: float = 0.0,
) -> Dict[str, Any]:
    """The stance check over a grid (`vary`: {param: (lo, hi, n)}, the last fastest) or
    `samples` random points ({param: (lo, hi)}), on every core: {"points": [one dict per
    point, as `climb sweep --jsonl` lines], "summary": {...}}. `shard=(i, n)`: the i-th of n
    contiguous shares. The stance's joints start each point's inverse kinematics; `q` holds
    joints."""

def trials(
    scenario: _Path,
    n: int,
    *,
    seed: int = 0,
    shard: Optional[Tuple[int, int]] = None,
    controllers: Sequence[str] = ("cfc", "joint"),
) -> Dict[str, Any]:
    """Monte Carlo trials of a scenario with a `trials:` section, on every core:
    {"trials": [one dict per trial, as `climb sim --trials --jsonl` lines], "summary":
    {...}} (success rates with Wilson 95 % intervals per controller)."""

def collide(
    model: Model,
    holds: Optional[HoldSet] = None,
    stance: Optional[str] = None,
    base: Optional[_Pose] = None,
    q: Optional[Union[Mapping[str, float], Sequence[float]]] = None,
    margin: float = 0.0,
) -> Dict[str, Any]:
    """Self- and environment collisions of one configuration, as `climb collide --json`."""

def plan(
    model: Model,
    holds: HoldSet,
    stance: Optional[str],
    goal: str,
    torque_limit: Optional[float] = None,
    torque_margin: float = 0.2,
    friction_scale: float = 0.8,
    max_nodes: int = 500,
    out: Optional[str] = None,
    robot_file: Optional[str] = None,
    holds_file: Optional[str] = None,
    lift: float = 0.02,
    descent: float = 0.015,
    support_margin: float = 0.01,
    branching: int = 4,
    weight: float = 8.0,
    max_time: float = 180.0,
    limit_margin: float = 0.0,
    singularity_margin: float = 0.0,
    off_plane: float = 0.05,
    *,
    contacts: Optional[Mapping[str, str]] = None,
    base: Optional[Union[_Pose, str]] = None,
    q: Optional[Mapping[str, float]] = None,
) -> Dict[str, Any]:
    """A climb's plan from a named stance (or, `stance` None, `contacts` {end-effector link:
    hold id}; `base` and `q` override the stance's as in `check`, `base="auto"` searched from
    the holds as `climb plan --base auto`) to `goal`, as `climb plan --json`; `out` writes the
    plan file (naming `robot_file` and `holds_file`, relative to its folder); `lift`,
    `descent` and `support_margin` as `climb plan --lift/--descent/--support-margin` (m);
    `branching`, `weight`, `max_time`, `limit_margin`, `singularity_margin` and `off_plane`
    as its `--branching/--weight/--max-time/--limit-margin/--singularity-margin/--off-plane`
    (a search that tries every step it reached starts over with twice the branching)."""

class JointController:
    """The joint-angle baseline: the stance's joint angles planned along the trajectory by
    inverse kinematics, tracked by a PD per joint on top of the torques holding the stance."""

    def __init__(
        self,
        model: Model,
        holds: HoldSet,
        stance: Optional[str] = None,
        contacts: Optional[Mapping[str, str]] = None,
        base: Optional[_Pose] = None,
        q: Optional[Mapping[str, float]] = None,
        *,
        trajectory: Sequence[Tuple[float, Sequence[float]]] = (),
        duration: float = 1.0,
        rate: float = 200.0,
        kp: float = 60.0,
        kd: float = 1.5,
        friction_margin: float = 0.8,
        torque_limit: Optional[float] = None,
    ) -> None: ...
    def step(
        self,
        t: float,
        base: npt.NDArray[np.float64],
        q: npt.NDArray[np.float64],
        v: npt.NDArray[np.float64],
        out: Optional[npt.NDArray[np.float64]] = None,
    ) -> npt.NDArray[np.float64]:
        """As CfcController.step."""
    @property
    def degraded(self) -> bool:
        """Whether the last step degraded."""

class ForceProgram:
    """climb's force program for one set of contacts, built once and re-solved at new
    kinematics; with the simplex, update and solve allocate nothing."""

    def __init__(
        self,
        model: Model,
        holds: HoldSet,
        stance: Optional[str] = None,
        contacts: Optional[Mapping[str, str]] = None,
        *,
        variant: str = "torque",
        centering: float = 0.0,
        torque_limit: Optional[float] = None,
        solver: str = "simplex",
    ) -> None: ...
    def update(
        self,
        base: npt.NDArray[np.float64],
        q: npt.NDArray[np.float64],
        w_des: Optional[npt.NDArray[np.float64]] = None,
    ) -> None:
        """Refreshes the numbers from the configuration and the desired base wrench."""
    def set_desired_wrench(self, w_des: npt.NDArray[np.float64]) -> None:
        """Changes only the desired base wrench (the last update's kinematics kept): the
        simplex re-solves from its last factorisation."""
    def solve(self) -> str:
        """"solved", "infeasible" or "failed"."""
    def forces(self) -> npt.NDArray[np.float64]:
        """Contact forces of the last solution (contacts × 3, world, N)."""
    def torques(self) -> npt.NDArray[np.float64]:
        """Joint torques of the last solution (nq)."""
    @property
    def objective(self) -> float:
        """The last solution's objective value."""
