"""Cost per step of a controller written in Python beside the built-in SMC, on the same run.

Each controller drives the paper's arm (urdf/two_link.urdf) for ``--duration`` s at dt = 1 ms,
without a log; the cost per step is the run's loop time (the report's ``wall_s``: plant,
controller, saturation, disturbance, measures, tape) over its steps, the median of
``--repeats`` runs. Beside the built-in SMC: a trivial Python controller (returns a
preallocated zero array), and a PD law with gravity compensation written in Python (numpy,
armlab.Arm.gravity each step) beside the same law built in (the PID with ki = 0 on the URDF's
nominal model): those two give the same tape bit for bit (tests/test_controllers.py), so their
difference is the binding's cost alone.

    python python/benchmarks/controller_cost.py --duration 5 --repeats 5

A benchmark, not a test: it asserts nothing and its numbers depend on the machine.
"""

from __future__ import annotations

import argparse
import os
import statistics
from pathlib import Path
from typing import Any, Dict, List, Tuple

import numpy as np

import armlab

REPO = Path(__file__).resolve().parents[2]


def per_step_us(controller: Any, urdf: Path, duration: float, repeats: int, **options: Any) -> float:
    """Median loop time per step (us) of `repeats` runs."""
    costs = []
    for _ in range(repeats):
        r = armlab.run(urdf=urdf, controller=controller, seed=1, duration=duration, **options)
        assert r.ok, r.failure
        costs.append(r.report["wall_s"] / r.steps * 1e6)
    return statistics.median(costs)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--urdf", type=Path, default=REPO / "urdf" / "two_link.urdf")
    p.add_argument("--duration", type=float, default=5.0)
    p.add_argument("--repeats", type=int, default=5)
    a = p.parse_args()
    arm = armlab.Arm(a.urdf)
    zero = np.zeros(arm.dof)
    kp, kd = 200.0, 30.0

    def trivial(t: float, q: np.ndarray, qd: np.ndarray, ref: Any) -> np.ndarray:
        return zero

    def pd(t: float, q: np.ndarray, qd: np.ndarray, ref: Any) -> np.ndarray:
        return arm.gravity(q) - (kp * (q - ref.q) + kd * (qd - ref.qd))

    same_law = dict(nominal="urdf", pid_kp=kp, pid_ki=0.0, pid_kd=kd)
    rows: List[Tuple[str, Any, Dict[str, Any]]] = [
        ("smc (built in)", "smc", {}),
        ("python: trivial (zero torque)", trivial, {}),
        ("pid, ki = 0 (built in)", "pid", same_law),
        ("python: the same PD + gravity", pd, {"nominal": "urdf"}),
    ]
    steps = int(round(a.duration / 0.001))
    print(f"cost per step on {a.urdf.name}, {steps} steps per run, median of {a.repeats} runs; load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    for name, c, opts in rows:
        us = per_step_us(c, a.urdf, a.duration, a.repeats, **opts)
        print(f"  {name:32s} {us:8.2f} us/step")


if __name__ == "__main__":
    main()
