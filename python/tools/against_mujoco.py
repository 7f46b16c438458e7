"""armlab's plant against MuJoCo's on the same URDF, under the same controller (docs/plant.md,
"Checking your arm against MuJoCo").

For each URDF this runs armlab's SMC (``controller="smc"``, ``preset="urdf"``: the URDF's
nominal model and per-joint sines, on the paper's arm too; no disturbance) and then the same law, written here in Python from the arm's own dynamics
(``tau = M(q) (q''_d - beta e' - k sat(S / delta)) + C(q, q') q' + g(q)``, eq. 13 with
``zeta_hat = 0``), first in armlab's loop (it must give the built-in SMC's tape, which checks
the transcription) and then on MuJoCo: the same URDF (visuals and collisions removed), the
same time step, the same reference, start, gains and effort limits, the command applied as
generalized forces. MuJoCo's URDF import reads ``<dynamics damping friction>`` as the joint's
damping and ``frictionloss``; ``--friction stiff`` makes that friction's constraint stiff
(``solreffriction`` at two time steps, ``solimpfriction`` 0.9999: MuJoCo's friction rows sit
at zero violation, so that is the impedance that acts); ``--integrator rk4`` sets MuJoCo's
RK4. The ISE of each joint, ``sum (q - q_d)^2 dt`` over the same samples of both tapes (the
state before each step), is printed with the ratio armlab / MuJoCo and the largest gap
between the two tapes' positions.

    python python/tools/against_mujoco.py urdf/arms/ur5.urdf urdf/arms/panda.urdf
    python python/tools/against_mujoco.py --dt 1e-4 --duration 5 urdf/arms/ur5.urdf
    python python/tools/against_mujoco.py --integrator rk4 --duration 5 urdf/arms/ur5.urdf
    python python/tools/against_mujoco.py --friction both urdf/arms/three_link.urdf

Needs the ``armlab`` package (``pip install ./python``) and ``mujoco`` (``pip install mujoco``).
A measurement, not a test: it asserts only that the Python law reproduces armlab's SMC.
"""

from __future__ import annotations

import argparse
import sys
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Dict, List

import mujoco
import numpy as np

import armlab


def sines(reference: Dict[str, List[float]], t: float):
    """The reference ``c + a sin(w t + phi)`` and its two derivatives at ``t``."""
    c, a, w, phi = (np.asarray(reference[k], dtype=float) for k in ("center", "amplitude", "omega", "phase"))
    s, co = np.sin(w * t + phi), np.cos(w * t + phi)
    return c + a * s, a * w * co, -a * w * w * s


class Smc:
    """armlab's SMC (eq. 13, zeta_hat = 0) on the URDF's rigid bodies (armlab.Arm)."""

    def __init__(self, arm: "armlab.Arm", gains: Dict[str, object]) -> None:
        n = arm.dof
        self.arm = arm
        self.beta = np.broadcast_to(np.asarray(gains["beta"], dtype=float), (n,))
        self.k = np.broadcast_to(np.asarray(gains["k"], dtype=float), (n,))
        self.delta = float(gains["delta"])  # type: ignore[arg-type]

    def __call__(self, t, q, qd, ref) -> np.ndarray:
        e, de = q - ref.q, qd - ref.qd
        s = de + self.beta * e
        v = ref.qdd - self.beta * de - self.k * np.clip(s / self.delta, -1.0, 1.0)
        return self.arm.mass_matrix(q) @ v + self.arm.bias(q, qd)


class Ref:
    def __init__(self, q, qd, qdd) -> None:
        self.q, self.qd, self.qdd = q, qd, qdd


def mujoco_model(urdf: Path, friction: str, dt: float, integrator: str = "euler") -> mujoco.MjModel:
    robot = ET.parse(urdf).getroot()
    for link in robot.findall("link"):
        for tag in ("visual", "collision"):
            for e in link.findall(tag):
                link.remove(e)
    model = mujoco.MjModel.from_xml_string(ET.tostring(robot, encoding="unicode"))
    model.opt.timestep = dt
    if friction == "stiff":
        # MuJoCo's friction rows sit at zero violation, so only solimp's first value acts:
        # both at 0.9999 (its largest), the time constant at two steps (its smallest).
        model.dof_solref[:, 0] = 2.0 * dt
        model.dof_solref[:, 1] = 1.0
        model.dof_solimp[:, 0:3] = [0.9999, 0.9999, 0.001]
    if integrator == "rk4":
        model.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
    return model


def ise(q: np.ndarray, q_ref: np.ndarray, dt: float) -> np.ndarray:
    return ((q - q_ref) ** 2).sum(axis=0) * dt


def run_mujoco(urdf: Path, arm: "armlab.Arm", scenario: Dict, law: Smc, friction: str, steps: int, dt: float, integrator: str):
    """MuJoCo's run: the state before each step (t = k dt), as armlab's tape records it, and the
    reference at the same time."""
    model = mujoco_model(urdf, friction, dt, integrator)
    names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in range(model.njnt)]
    if names != list(arm.joint_names):
        raise SystemExit(f"{urdf}: MuJoCo's joints {names} are not armlab's chain {list(arm.joint_names)} (an arm with joints off the chain needs its own comparison)")
    data = mujoco.MjData(model)
    data.qpos[:] = scenario["initial"]["q"]
    data.qvel[:] = scenario["initial"]["qd"]
    effort = np.asarray(arm.effort_limits, dtype=float)
    n = arm.dof
    q, q_ref = np.zeros((steps, n)), np.zeros((steps, n))
    for k in range(steps):
        t = k * dt
        r = Ref(*sines(scenario["reference"], t))
        q[k], q_ref[k] = data.qpos, r.q
        tau = np.clip(law(t, data.qpos.copy(), data.qvel.copy(), r), -effort, effort)
        data.qfrc_applied[:] = tau
        mujoco.mj_step(model, data)
    return q, q_ref


def compare(urdf: Path, duration: float = 20.0, dt: float = 1e-3, frictions=("default",), seed: int = 1, integrator: str = "euler") -> Dict:
    """The comparison of one URDF: ``{"joints", "armlab": ise, "q": armlab's positions,
    "mujoco": {friction: ise}, "gap": {friction: max |q_armlab - q_mujoco| per joint}, "steps",
    "deviation"}``, each ISE an array per joint (rad^2 s)."""
    arm = armlab.Arm(str(urdf))
    # The URDF's own preset on every arm (the paper's arm too: its nominal model is then the
    # URDF's rigid bodies, which the Python law uses, and its reference per-joint sines).
    opts = dict(urdf=str(urdf), preset="urdf", seed=seed, duration=duration, dt=dt, noise=0.0)
    builtin = armlab.run(controller="smc", **opts)
    scenario = builtin.scenario
    law = Smc(arm, scenario["gains"])
    mine = armlab.run(controller=law, **opts)
    steps = builtin.q.shape[0]
    dev = float(np.abs(mine.q - builtin.q).max())
    if not dev < 1e-6:
        raise SystemExit(f"{urdf}: the Python SMC's tape is {dev:.3e} rad from armlab's SMC: the transcription is wrong")
    if not (builtin.t[0] == 0.0 and np.allclose(builtin.t, np.arange(steps) * dt, rtol=0, atol=1e-9)):
        raise SystemExit(f"{urdf}: armlab's tape is not one row per step from t = 0: the comparison's timing would be wrong")
    out = {"joints": list(arm.joint_names), "armlab": ise(builtin.q, builtin.q_ref, dt), "q": builtin.q, "mujoco": {}, "gap": {}, "steps": steps, "deviation": dev}
    for f in frictions:
        q, q_ref = run_mujoco(urdf, arm, scenario, law, f, steps, dt, integrator)
        ref_gap = float(np.abs(q_ref - builtin.q_ref).max())
        if not ref_gap < 1e-12:
            raise SystemExit(f"{urdf}: the reference rebuilt here is {ref_gap:.3e} from armlab's: the two runs would track different references")
        out["mujoco"][f] = ise(q, q_ref, dt)
        out["gap"][f] = np.abs(q - builtin.q).max(axis=0)
    return out


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("urdf", nargs="+", type=Path)
    p.add_argument("--duration", type=float, default=20.0, help="seconds (default 20, armlab's)")
    p.add_argument("--dt", type=float, default=1e-3, help="time step of both plants (default 1e-3, armlab's)")
    p.add_argument("--friction", choices=["default", "stiff", "both"], default="default", help="MuJoCo's friction constraint")
    p.add_argument("--integrator", choices=["euler", "rk4"], default="euler", help="MuJoCo's integrator (default its own, semi-implicit Euler)")
    p.add_argument("--seed", type=int, default=1)
    a = p.parse_args()
    frictions = ["default", "stiff"] if a.friction == "both" else [a.friction]
    for urdf in a.urdf:
        r = compare(urdf, a.duration, a.dt, frictions, a.seed, a.integrator)
        print(f"{urdf}: {len(r['joints'])} joints, {r['steps']} steps at dt = {a.dt:g} s, MuJoCo {mujoco.__version__} ({a.integrator}); the Python SMC's tape {r['deviation']:.1e} rad from armlab's")
        print(f"  {'joint':<20} {'armlab ISE':>12}" + "".join(f" {'MuJoCo (' + f + ') ISE':>22} {'ratio':>7} {'max |dq| (rad)':>14}" for f in frictions))
        for j, name in enumerate(r["joints"]):
            cells = "".join(f" {r['mujoco'][f][j]:>22.6g} {r['armlab'][j] / r['mujoco'][f][j]:>7.4f} {r['gap'][f][j]:>14.3e}" for f in frictions)
            print(f"  {name:<20} {r['armlab'][j]:>12.6g}" + cells)
    return 0


if __name__ == "__main__":
    sys.exit(main())
