"""armlab.Arm: M(q), bias and G(q) of the URDF's rigid bodies.

- On the paper's arm they equal the closed form worked by hand from the URDF's inertials (two
  uniform rods m = 1 kg, l = 1 m, centre of mass at l/2, I = 1/12 kg m^2 about the axis through
  it: CONTROL.md's M(q) with these values; the Arm reads the URDF, not the paper's nominal).
- On every shipped arm, at seeded random states, they equal Pinocchio's (`pin`, built from the
  same URDF, the joints off armlab's chain locked where armlab welds them) to 1e-9, and M is
  symmetric positive definite.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import armlab
from conftest import PAPER_ARM, REPO, shipped_arms

G = 9.81


def test_the_paper_arm_has_the_hand_closed_form() -> None:
    arm = armlab.Arm(PAPER_ARM)
    assert arm.dof == 2 and arm.joint_names == ["joint1", "joint2"]
    assert list(arm.effort_limits) == [100.0, 100.0]
    rng = np.random.default_rng(11)
    for _ in range(20):
        q1, q2, qd1, qd2 = rng.uniform(-3, 3, size=4)
        c2 = np.cos(q2)
        m_hand = np.array([[5 / 3 + c2, 1 / 3 + c2 / 2], [1 / 3 + c2 / 2, 1 / 3]])
        g_hand = np.array([G * (1.5 * np.cos(q1) + 0.5 * np.cos(q1 + q2)), 0.5 * G * np.cos(q1 + q2)])
        h = 0.5 * np.sin(q2)
        b_hand = g_hand + np.array([-h * (2 * qd1 * qd2 + qd2**2), h * qd1**2])
        np.testing.assert_allclose(arm.mass_matrix([q1, q2]), m_hand, atol=1e-12)
        np.testing.assert_allclose(arm.gravity([q1, q2]), g_hand, atol=1e-12)
        np.testing.assert_allclose(arm.bias([q1, q2], [qd1, qd2]), b_hand, atol=1e-12)


#: The chain of an arm whose tip is ambiguous (its two fingers tie), as docs/arms.md runs it.
CHAINS = {"panda_hand.urdf": ("panda_hand_tcp", {"panda_finger_joint1": 0.03, "panda_finger_joint2": 0.03})}


class PinArm:
    """Pinocchio's model of `urdf` reduced to armlab's chain: every other joint locked at its
    `locks` value, or 0 (where armlab welds an off-chain joint unless told otherwise)."""

    def __init__(self, urdf: Path, names: list, locks: dict) -> None:
        full = pin.buildModelFromUrdf(str(urdf))
        lock = [full.getJointId(n) for n in full.names[1:] if n not in names]
        at = pin.neutral(full)
        for name, value in locks.items():
            at[full.joints[full.getJointId(name)].idx_q] = value
        self.model = pin.buildReducedModel(full, lock, at) if lock else full
        self.data = self.model.createData()
        ids = [self.model.getJointId(n) for n in names]
        assert all(i < self.model.njoints for i in ids), f"{urdf}: pin lacks one of {names}"
        self.joints = [self.model.joints[i] for i in ids]
        self.v_index = [j.idx_v for j in self.joints]

    def config(self, q: np.ndarray) -> np.ndarray:
        """armlab's q (one angle per joint) as pin's configuration (cos, sin for a continuous joint)."""
        x = pin.neutral(self.model)
        for j, qi in zip(self.joints, q):
            if j.nq == 2:
                x[j.idx_q : j.idx_q + 2] = [np.cos(qi), np.sin(qi)]
            else:
                x[j.idx_q] = qi
        return x

    def velocity(self, qd: np.ndarray) -> np.ndarray:
        v = np.zeros(self.model.nv)
        v[self.v_index] = qd
        return v

    def terms(self, q: np.ndarray, qd: np.ndarray):
        x, v = self.config(q), self.velocity(qd)
        m = pin.crba(self.model, self.data, x)
        m = np.triu(m) + np.triu(m, 1).T
        idx = np.ix_(self.v_index, self.v_index)
        b = pin.nonLinearEffects(self.model, self.data, x, v)[self.v_index]
        g = pin.computeGeneralizedGravity(self.model, self.data, x)[self.v_index]
        return m[idx], b, g


def random_state(arm: armlab.Arm, rng: np.random.Generator):
    lo_hi = [lim if lim is not None else (-np.pi, np.pi) for lim in arm.position_limits]
    q = np.array([rng.uniform(lo, hi) for lo, hi in lo_hi])
    return q, rng.uniform(-2.0, 2.0, size=arm.dof)


@pytest.mark.parametrize("urdf", shipped_arms(), ids=lambda p: str(p.relative_to(REPO)))
def test_every_shipped_arm_equals_pinocchio_at_random_states(urdf: Path) -> None:
    tip, locks = CHAINS.get(urdf.name, (None, {}))
    arm = armlab.Arm(urdf, tip=tip, lock=locks or None)
    ref = PinArm(urdf, arm.joint_names, locks)
    rng = np.random.default_rng(2026)
    for _ in range(10):
        q, qd = random_state(arm, rng)
        m_pin, b_pin, g_pin = ref.terms(q, qd)
        m = arm.mass_matrix(q)
        np.testing.assert_allclose(m, m_pin, rtol=0, atol=1e-9)
        np.testing.assert_allclose(arm.bias(q, qd), b_pin, rtol=0, atol=1e-9)
        np.testing.assert_allclose(arm.gravity(q), g_pin, rtol=0, atol=1e-9)
        assert np.array_equal(m, m.T), "M is symmetric"
        assert np.all(np.linalg.eigvalsh(m) > 0), "M is positive definite"
