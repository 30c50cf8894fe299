"""MuJoCo solver, contact and actuator settings (overridden by ``configs/physics.yaml``)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

#: SimSpark's control cycle: one agent cycle every 20 ms.
CYCLE_DT = 0.02


@dataclass(frozen=True)
class PhysicsConfig:
    """Simulation settings; the evidence for the defaults is in ``docs/physics.md``."""

    timestep: float = 0.005
    integrator: Literal["implicitfast", "implicit", "Euler", "RK4"] = "implicitfast"
    cone: Literal["elliptic", "pyramidal"] = "pyramidal"
    impratio: float = 1.0
    solver: Literal["Newton", "CG", "PGS"] = "Newton"
    jacobian: Literal["sparse", "dense", "auto"] = "sparse"
    iterations: int = 20
    ls_iterations: int = 8
    friction: float = 2.0
    foot_torsional_friction: float = 0.2  # m: spin-resisting torque per newton on a sole
    contact_solref: tuple[float, float] = (0.02, 1.0)
    joint_armature: float = 0.01
    joint_damping: float = 0.01
    motor_gain: float = 10.0  # velocity-servo gain kv (N m per rad/s), force clamped at 10 N m
    gravity: float = -9.81

    def validate(self) -> None:
        if not 0 < self.timestep <= CYCLE_DT:
            raise ValueError(f"timestep must be in (0, {CYCLE_DT}], got {self.timestep}")
        ratio = CYCLE_DT / self.timestep
        if abs(ratio - round(ratio)) > 1e-9:
            raise ValueError(f"timestep {self.timestep} must divide the 0.02 s cycle evenly")
        if self.contact_solref[0] < 2 * self.timestep:
            raise ValueError("contact_solref time constant must be at least twice the timestep")
        for name in ("impratio", "friction", "motor_gain", "iterations", "ls_iterations"):
            if getattr(self, name) <= 0:
                raise ValueError(f"{name} must be positive")
        if self.joint_armature < 0 or self.joint_damping < 0:
            raise ValueError("joint_armature and joint_damping must be non-negative")

    @property
    def substeps(self) -> int:
        """Physics steps per 20 ms cycle."""
        return round(CYCLE_DT / self.timestep)
