"""Sweeps and Monte Carlo trials on a Dask cluster.

A sweep's points and a trial batch's trials are independent, and climb draws each one from
its index alone, so any split gives the same results. These functions split the work into
contiguous shards, run each shard on a worker with :func:`climb.sweep` / :func:`climb.trials`
(every core of the worker; the GIL released), and concatenate the shards in order: the result
is identical to the local call's. Workers load the robot, hold set and scenario from the
paths given, so the paths must be readable by every worker::

    from dask.distributed import Client
    import climb.dask
    client = Client("scheduler:8786")           # or Client(LocalCluster(...))
    out = climb.dask.sweep(client, "robots/lemur.urdf", "holds/lemur_wall.yaml",
                           {"base.y": (-0.05, 0.05, 101), "base.z": (0.45, 0.55, 101)},
                           stance="feasible")
    out["summary"]["feasible"], len(out["points"])

``dask.distributed`` is needed only here (``pip install "dask[distributed]"``).
"""

from __future__ import annotations

import math
from typing import Any, Dict, Mapping, Optional, Sequence, Tuple


def _sweep_shard(i: int, count: int, urdf: str, holds: str, vary: Mapping[str, Sequence[float]],
                 model_options: Dict[str, Any], kwargs: Dict[str, Any]) -> Dict[str, Any]:
    import climb

    model = climb.Model.from_urdf(urdf, **model_options)
    hold_set = climb.HoldSet.from_yaml(holds)
    return climb.sweep(model, hold_set, dict(vary), shard=(i, count), **kwargs)


def _trials_shard(i: int, count: int, scenario: str, n: int, kwargs: Dict[str, Any]) -> Dict[str, Any]:
    import climb

    return climb.trials(scenario, n, shard=(i, count), **kwargs)


def _wilson(s: int, n: int, z: float = 1.959963984540054) -> Tuple[float, float]:
    """The Wilson score interval of s successes in n (as climb's summary)."""
    if n == 0:
        return (0.0, 1.0)
    p = s / n
    z2 = z * z
    centre = (p + z2 / (2 * n)) / (1 + z2 / n)
    half = z * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / (1 + z2 / n)
    lo = 0.0 if s == 0 else max(0.0, centre - half)
    hi = 1.0 if s == n else min(1.0, centre + half)
    return (lo, hi)


def _shards(client: Any, shards: Optional[int]) -> int:
    if shards is not None:
        if shards < 1:
            raise ValueError(f"shards: {shards} (at least 1)")
        return shards
    info = client.scheduler_info()
    workers = info.get("workers", {})
    return max(1, 2 * len(workers))


def _combine_sweep(parts: Sequence[Dict[str, Any]]) -> Dict[str, Any]:
    points = [p for part in parts for p in part["points"]]
    keys = ("points", "feasible", "infeasible", "unreachable", "solver_failures", "errors")
    s: Dict[str, Any] = {k: sum(part["summary"][k] for part in parts) for k in keys}
    s["total_points"] = parts[0]["summary"]["total_points"] if parts else 0
    s["feasible_fraction"] = s["feasible"] / s["points"] if s["points"] else None
    best = [part["summary"]["best"] for part in parts if part["summary"]["best"] is not None]
    s["best"] = max(best, key=lambda b: b["margin"]) if best else None
    ranges = [part["summary"]["min_max_torque_ratio_range"] for part in parts
              if part["summary"]["min_max_torque_ratio_range"] is not None]
    s["min_max_torque_ratio_range"] = (
        [min(r[0] for r in ranges), max(r[1] for r in ranges)] if ranges else None)
    s["shards"] = len(parts)
    return {"points": points, "summary": s}


def sweep(client: Any, urdf: str, holds: str, vary: Mapping[str, Sequence[float]], *,
          shards: Optional[int] = None, sidecar: Optional[str] = None,
          package_paths: Sequence[str] = (), **kwargs: Any) -> Dict[str, Any]:
    """:func:`climb.sweep` of the robot at ``urdf`` on the hold set ``holds``, split into
    ``shards`` (default: twice the workers) run on the cluster of ``client``. Keyword
    arguments are :func:`climb.sweep`'s (``stance``, ``samples``, ``seed``, ``objective``,
    …). Returns ``{"points": [...], "summary": {...}}``, the points identical to the local
    call's; the summary's counts are the shards' sums."""
    count = _shards(client, shards)
    options = {"sidecar": sidecar, "package_paths": list(package_paths)}
    futures = client.map(_sweep_shard, range(count), count=count, urdf=str(urdf),
                         holds=str(holds), vary={k: list(v) for k, v in vary.items()},
                         model_options=options, kwargs=dict(kwargs), pure=False)
    return _combine_sweep(client.gather(futures))


def trials(client: Any, scenario: str, n: int, *, shards: Optional[int] = None,
           **kwargs: Any) -> Dict[str, Any]:
    """:func:`climb.trials` of ``scenario`` (``n`` trials) split into ``shards`` (default:
    twice the workers) run on the cluster of ``client``. Keyword arguments are
    :func:`climb.trials`'s (``seed``, ``controllers``). Returns ``{"trials": [...],
    "summary": {...}}``: the trials identical to the local call's, the summary re-derived
    from them (per controller: trials, successes, success rate and its 95 % Wilson
    interval, falls, trials with slips)."""
    count = _shards(client, shards)
    futures = client.map(_trials_shard, range(count), count=count, scenario=str(scenario),
                         n=n, kwargs=dict(kwargs), pure=False)
    parts = client.gather(futures)
    lines = [t for part in parts for t in part["trials"]]
    controllers: Dict[str, Dict[str, Any]] = {}
    for t in lines:
        for name, run in t["runs"].items():
            c = controllers.setdefault(name, {"trials": 0, "successes": 0, "fell": 0,
                                              "trials_with_slips": 0})
            c["trials"] += 1
            c["successes"] += int(run["success"])
            c["fell"] += int(run["fell"])
            c["trials_with_slips"] += int(run["slips"] > 0)
    for c in controllers.values():
        c["success_rate"] = c["successes"] / c["trials"] if c["trials"] else None
        c["success_rate_95"] = list(_wilson(c["successes"], c["trials"]))
    summary = {"trials": len(lines), "not_started": sum(not t["started"] for t in lines),
               "controllers": controllers, "shards": len(parts)}
    return {"trials": lines, "summary": summary}
