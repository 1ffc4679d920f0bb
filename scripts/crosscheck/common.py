"""Helpers shared by the cross-check scripts (numpy only, no robotics library, so that each
script keeps its own independent reference: Pinocchio, HiGHS/GLPK, MuJoCo)."""

import math
import os
import site
import sysconfig

import numpy as np


def tangent_basis(n):
    """conventions.md: t1 = normalise(a − (a·n)n), a = e_x (e_y when |n·e_x| > 0.9),
    t2 = n × t1; returns (n normalised, t1, t2)."""
    n = np.asarray(n, float)
    n = n / np.linalg.norm(n)
    a = np.array([1.0, 0.0, 0.0]) if abs(n[0]) <= 0.9 else np.array([0.0, 1.0, 0.0])
    t1 = a - (a @ n) * n
    t1 /= np.linalg.norm(t1)
    return n, t1, np.cross(n, t1)


def erd_share_dir():
    """Directory that contains the `example-robot-data` package folder (the dir to give to
    `--package-path`): <site-packages>/cmeel.prefix/share, or None."""
    env = os.environ.get("EXAMPLE_ROBOT_DATA_SHARE")
    cands = [env] if env else []
    dirs = []
    try:
        dirs += site.getsitepackages()
    except Exception:
        pass
    dirs += [sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]]
    try:
        dirs.append(site.getusersitepackages())
    except Exception:
        pass
    cands += [os.path.join(d, "cmeel.prefix", "share") for d in dirs]
    cands += ["/opt/openrobots/share", "/usr/share", "/usr/local/share"]
    for c in cands:
        if c and os.path.isdir(os.path.join(c, "example-robot-data", "robots")):
            return c
    return None


def rpy_to_R(r, p, y):
    """R = Rz(yaw)·Ry(pitch)·Rx(roll) (URDF's and climb's rpy)."""
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return Rz @ Ry @ Rx
