"""Cost per step of a controller written in Python beside the built-in SMC, on the same run.

Each controller drives the paper's arm (urdf/two_link.urdf) for ``--duration`` s at dt = 1 ms,
without a log; the cost per step is the run's loop time (the report's ``wall_s``: plant,
controller, saturation, disturbance, measures, tape) over its steps, the median of
``--repeats`` runs. The Python controllers: a trivial one (returns a preallocated zero array)
and a PD law with gravity compensation in numpy (armlab.Arm.gravity each step).

    python python/benchmarks/controller_cost.py --duration 5 --repeats 5

A benchmark, not a test: it asserts nothing and its numbers depend on the machine.
"""

from __future__ import annotations

import argparse
import statistics
from pathlib import Path
from typing import Any, Callable, Dict

import numpy as np

import armlab

REPO = Path(__file__).resolve().parents[2]


def per_step_us(controller: Any, urdf: Path, duration: float, repeats: int) -> float:
    """Median loop time per step (us) of `repeats` runs."""
    costs = []
    for _ in range(repeats):
        r = armlab.run(urdf=urdf, controller=controller, seed=1, duration=duration)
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

    controllers: Dict[str, Callable[..., Any] | str] = {"smc (built in)": "smc", "python: trivial": trivial, "python: PD + gravity (numpy)": pd}
    steps = int(round(a.duration / 0.001))
    print(f"cost per step on {a.urdf.relative_to(REPO) if a.urdf.is_relative_to(REPO) else a.urdf}, {steps} steps per run, median of {a.repeats} runs")
    base = None
    for name, c in controllers.items():
        us = per_step_us(c, a.urdf, a.duration, a.repeats)
        base = us if base is None else base
        print(f"  {name:32s} {us:8.2f} us/step  ({us / base:4.2f}x smc; {us - base:+.2f} us)")


if __name__ == "__main__":
    main()
