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
(``solreffriction`` at two time steps, ``solimpfriction`` near 1), as hard as MuJoCo's
soft-constraint model allows. The ISE of each joint, ``sum (q - q_d)^2 dt`` over the same
samples of both tapes, is printed with the ratio armlab / MuJoCo.

    python python/tools/against_mujoco.py urdf/arms/ur5.urdf urdf/arms/panda.urdf
    python python/tools/against_mujoco.py --dt 1e-4 --duration 5 urdf/arms/ur5.urdf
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


def mujoco_model(urdf: Path, friction: str, dt: float) -> mujoco.MjModel:
    robot = ET.parse(urdf).getroot()
    for link in robot.findall("link"):
        for tag in ("visual", "collision"):
            for e in link.findall(tag):
                link.remove(e)
    model = mujoco.MjModel.from_xml_string(ET.tostring(robot, encoding="unicode"))
    model.opt.timestep = dt
    if friction == "stiff":
        model.dof_solref[:, 0] = 2.0 * dt
        model.dof_solref[:, 1] = 1.0
        model.dof_solimp[:, 0:3] = [0.99, 0.9999, 0.001]
    return model


def ise(q: np.ndarray, q_ref: np.ndarray, dt: float) -> np.ndarray:
    return ((q - q_ref) ** 2).sum(axis=0) * dt


def run_mujoco(urdf: Path, arm: "armlab.Arm", scenario: Dict, law: Smc, friction: str, steps: int, dt: float, after: bool):
    """MuJoCo's run: the state each step, before it (at t = k dt) or, with ``after``, at its end
    (t = (k + 1) dt), as armlab's tape records it; with the reference at the same time."""
    model = mujoco_model(urdf, friction, dt)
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
        if not after:
            q[k], q_ref[k] = data.qpos, r.q
        tau = np.clip(law(t, data.qpos.copy(), data.qvel.copy(), r), -effort, effort)
        data.qfrc_applied[:] = tau
        mujoco.mj_step(model, data)
        if after:
            q[k], q_ref[k] = data.qpos, sines(scenario["reference"], (k + 1) * dt)[0]
    return q, q_ref


def compare(urdf: Path, duration: float = 20.0, dt: float = 1e-3, frictions=("default",), seed: int = 1) -> Dict:
    """The comparison of one URDF: ``{"joints", "armlab", "mujoco": {friction: ise}, "steps",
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
    out = {"joints": list(arm.joint_names), "armlab": ise(builtin.q, builtin.q_ref, dt), "mujoco": {}, "steps": steps, "deviation": dev}
    for f in frictions:
        q, q_ref = run_mujoco(urdf, arm, scenario, law, f, steps, dt, after=builtin.t[0] > 0.5 * dt)
        out["mujoco"][f] = ise(q, q_ref, dt)
    return out


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("urdf", nargs="+", type=Path)
    p.add_argument("--duration", type=float, default=20.0, help="seconds (default 20, armlab's)")
    p.add_argument("--dt", type=float, default=1e-3, help="time step of both plants (default 1e-3, armlab's)")
    p.add_argument("--friction", choices=["default", "stiff", "both"], default="default", help="MuJoCo's friction constraint")
    p.add_argument("--seed", type=int, default=1)
    a = p.parse_args()
    frictions = ["default", "stiff"] if a.friction == "both" else [a.friction]
    for urdf in a.urdf:
        r = compare(urdf, a.duration, a.dt, frictions, a.seed)
        print(f"{urdf}: {len(r['joints'])} joints, {r['steps']} steps at dt = {a.dt:g} s (the Python SMC's tape {r['deviation']:.1e} rad from armlab's)")
        print(f"  {'joint':<20} {'armlab ISE':>12}" + "".join(f" {'MuJoCo (' + f + ') ISE':>22} {'ratio':>7}" for f in frictions))
        for j, name in enumerate(r["joints"]):
            cells = "".join(f" {r['mujoco'][f][j]:>22.6g} {r['armlab'][j] / r['mujoco'][f][j]:>7.4f}" for f in frictions)
            print(f"  {name:<20} {r['armlab'][j]:>12.6g}" + cells)
    return 0


if __name__ == "__main__":
    sys.exit(main())
