"""Sensor noise and an extended Kalman filter for localization (paper Section 3.2).

The EKF predicts with the tricycle model (Eq. 1) and the applied controls, and corrects
with a direct pose measurement whose noise is the truncated Gaussian of Table 1. With the
EKF in the loop the controller sees the estimate, so containment in the reachable set is
empirical (the estimation error is not bounded by construction); with true-state feedback
it must hold by construction (SPEC section 5).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def truncated_normal(rng: np.random.Generator, bound: np.ndarray) -> np.ndarray:
    """Gaussian draws with sigma = bound/2 truncated to [-bound, bound] (0 where bound = 0)."""
    bound = np.asarray(bound, dtype=float)
    out = np.zeros_like(bound)
    for i, b in np.ndenumerate(bound):
        if b > 0:
            while True:
                z = rng.normal(0.0, 0.5 * b)
                if abs(z) <= b:
                    out[i] = z
                    break
    return out


@dataclass
class EKF:
    """EKF on (x, y, theta) with process noise Q (per sample) and measurement noise R."""

    x: np.ndarray
    P: np.ndarray
    Q: np.ndarray
    R: np.ndarray
    wheelbase: float

    @classmethod
    def start(cls, pose: np.ndarray, x0_half: np.ndarray, w_bound: np.ndarray,
              meas_bound: np.ndarray, dt: float, wheelbase: float) -> EKF:
        """Covariances from the bounds (sigma = bound/2)."""
        P = np.diag((0.5 * np.asarray(x0_half)) ** 2)
        Q = np.diag((0.5 * np.asarray(w_bound) * dt) ** 2 + 1e-12)
        R = np.diag((0.5 * np.asarray(meas_bound)) ** 2 + 1e-12)
        return cls(np.array(pose, dtype=float), P, Q, R, wheelbase)

    def predict(self, V: float, gamma: float, dt: float) -> None:
        th = self.x[2]
        om = V * math.tan(gamma) / self.wheelbase
        self.x = self.x + dt * np.array([V * math.cos(th), V * math.sin(th), om])
        F = np.array([[1.0, 0.0, -dt * V * math.sin(th)],
                      [0.0, 1.0, dt * V * math.cos(th)],
                      [0.0, 0.0, 1.0]])
        self.P = F @ self.P @ F.T + self.Q

    def update(self, z: np.ndarray) -> None:
        innov = np.asarray(z, dtype=float) - self.x
        innov[2] = math.remainder(innov[2], 2 * math.pi)
        S = self.P + self.R
        K = self.P @ np.linalg.inv(S)
        self.x = self.x + K @ innov
        self.P = (np.eye(3) - K) @ self.P
