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


# ----------------------------------------------------------------------------
# contact points: the support point of an end-effector link's collision geometry
# ----------------------------------------------------------------------------
# climb's convention (independent re-implementation, numpy only): an end effector whose URDF
# link has <collision> elements touches a hold of unit normal n (out of the surface, toward the
# robot) at the SUPPORT POINT of those shapes along d = −n, computed at the current pose:
#   sphere (r, centre c)  c + r·d;
#   box                   its corner farthest along d (the mean of the corners tied within 1e-9 m);
#   cylinder (axis z)     rim point farthest along d + cap at sign(d_z)·length/2 (ties -> 0);
#   capsule (axis z)      the segment end farthest along d (ties -> the midpoint) + r·d;
#   mesh                  the mean of its vertices extreme along d (within 1e-9 m);
# of several shapes, the deepest along d (the mean on ties).  Only the link's OWN <collision>
# elements count; a link without any touches at its origin; a sidecar offset pins the point.
SUPPORT_TIE = 1e-9


class MeshError(Exception):
    """A collision mesh that cannot be read (format not handled, file missing, ...)."""


def resolve_uri(fn, urdf_dir, package_dirs):
    if fn.startswith("package://"):
        rest = fn[len("package://"):]
        pkg, _, sub = rest.partition("/")
        for d in package_dirs:  # DIR/PKG/SUB, or DIR/SUB when DIR is the package itself
            cands = [os.path.join(d, pkg, sub)]
            if os.path.basename(d.rstrip("/")) == pkg:
                cands.append(os.path.join(d, sub))
            for c in cands:
                if os.path.isfile(c):
                    return c
        raise MeshError(f"{fn}: not found under {list(package_dirs)}")
    if fn.startswith("file://"):
        fn = fn[len("file://"):]
    p = fn if os.path.isabs(fn) else os.path.join(urdf_dir, fn)
    if not os.path.isfile(p):
        raise MeshError(f"{fn}: no such file")
    return p


def read_mesh_vertices(path):
    """Distinct vertices (N x 3) of an STL (binary or ASCII) or OBJ file; other formats raise MeshError."""
    ext = os.path.splitext(path)[1].lower()
    if ext == ".stl":
        data = open(path, "rb").read()
        if len(data) >= 84:
            ntri = int(np.frombuffer(data[80:84], "<u4")[0])
            if len(data) == 84 + 50 * ntri:  # binary (some binary files also start with "solid")
                rec = np.frombuffer(data[84:], dtype=np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")]))
                return np.unique(rec["v"].reshape(-1, 3).astype(float), axis=0)
        txt = data.decode("ascii", "replace").split("\n")
        v = [[float(x) for x in ln.split()[1:4]] for ln in txt if ln.strip().startswith("vertex")]
        if not v:
            raise MeshError(f"{path}: no vertices read")
        return np.unique(np.array(v, float), axis=0)
    if ext == ".obj":
        v = [[float(x) for x in ln.split()[1:4]] for ln in open(path, errors="replace") if ln.startswith("v ")]
        if not v:
            raise MeshError(f"{path}: no vertices read")
        return np.unique(np.array(v, float), axis=0)
    raise MeshError(f"{path}: mesh format {ext} not handled by this script")


def _vec(s, n, default):
    return np.array([float(x) for x in s.split()], float) if s else np.array(default, float)


def urdf_link_collisions(urdf, link, package_dirs=(), urdf_dir=None):
    """The link's OWN <collision> shapes in the link frame: list of (kind, params, R, p) with
    kind sphere {r}, box {half}, cylinder {r, L}, capsule {r, L}, mesh {V: vertices, scaled, in
    the shape frame}; (R, p) the collision <origin>.  `urdf` is a path or an ElementTree root
    (give urdf_dir for relative mesh paths then).  A mesh that cannot be read raises MeshError."""
    import xml.etree.ElementTree as ET
    if isinstance(urdf, str):
        urdf_dir = urdf_dir or os.path.dirname(os.path.abspath(urdf))
        root = ET.parse(urdf).getroot()
    else:
        root = urdf
    urdf_dir = urdf_dir or os.getcwd()
    el = next((l for l in root.findall("link") if l.get("name") == link), None)
    if el is None:
        raise KeyError(f"no link {link!r} in the URDF")
    out = []
    for c in el.findall("collision"):
        o = c.find("origin")
        p = _vec(o.get("xyz") if o is not None else None, 3, [0, 0, 0])
        R = rpy_to_R(*_vec(o.get("rpy") if o is not None else None, 3, [0, 0, 0]))
        g = c.find("geometry")
        if g is None or len(g) == 0:
            continue
        s = g[0]
        if s.tag == "sphere":
            out.append(("sphere", dict(r=float(s.get("radius"))), R, p))
        elif s.tag == "box":
            out.append(("box", dict(half=0.5 * _vec(s.get("size"), 3, [0, 0, 0])), R, p))
        elif s.tag in ("cylinder", "capsule"):
            out.append((s.tag, dict(r=float(s.get("radius")), L=float(s.get("length"))), R, p))
        elif s.tag == "mesh":
            V = read_mesh_vertices(resolve_uri(s.get("filename", ""), urdf_dir, package_dirs))
            out.append(("mesh", dict(V=V * _vec(s.get("scale"), 3, [1, 1, 1])), R, p))
        else:
            raise MeshError(f"link {link}: collision geometry <{s.tag}> not handled")
    return out


def _mean_of_extreme(P, d, tie=SUPPORT_TIE):
    P = np.atleast_2d(P)
    h = P @ d
    return P[h >= h.max() - tie].mean(axis=0)


def shape_support(kind, prm, R, p, d, tie=SUPPORT_TIE):
    """Support point along unit d (world) of one shape with world pose (R, p)."""
    dl = R.T @ d  # d in the shape frame
    if kind == "sphere":
        return p + prm["r"] * d
    if kind == "box":
        h = prm["half"]
        C = np.array([[sx * h[0], sy * h[1], sz * h[2]] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
        return _mean_of_extreme(p + C @ R.T, d, tie)
    if kind == "cylinder":
        r, L = prm["r"], prm["L"]
        rho = math.hypot(dl[0], dl[1])
        rim = np.array([r * dl[0] / rho, r * dl[1] / rho, 0.0]) if r * rho > tie else np.zeros(3)
        cap = math.copysign(L / 2, dl[2]) if abs(dl[2]) * L > tie else 0.0
        return p + R @ (rim + np.array([0.0, 0.0, cap]))
    if kind == "capsule":
        r, L = prm["r"], prm["L"]
        end = math.copysign(L / 2, dl[2]) if abs(dl[2]) * L > tie else 0.0
        return p + R @ np.array([0.0, 0.0, end]) + r * d
    if kind == "mesh":
        return _mean_of_extreme(p + prm["V"] @ R.T, d, tie)
    raise ValueError(kind)


def support_point(shapes, R_link, p_link, n, tie=SUPPORT_TIE):
    """World contact point of a link with collision `shapes` (urdf_link_collisions) at world
    pose (R_link, p_link) on a hold of normal n: the deepest shape support point along −n
    (mean on ties); the link origin when there are no shapes."""
    if not shapes:
        return np.asarray(p_link, float).copy()
    d = -np.asarray(n, float) / np.linalg.norm(n)
    pts = np.array([shape_support(k, prm, R_link @ R, p_link + R_link @ p, d, tie) for k, prm, R, p in shapes])
    return _mean_of_extreme(pts, d, tie)
