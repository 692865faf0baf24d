"""CPG-env throughput against its floor, side by side in one process, per physics step.

All three loops run the same robot in the same world (a fresh :class:`QuadrupedEnv` each, reset
with the same seed) through the same mini-step joint targets (the CPG env's own, recorded):

- raw: only ``setJointMotorControlArray`` + ``stepSimulation`` per physics step, replaying
  the motor commands the floor loop sent (so the robot moves exactly as there);
- floor: what the env cannot do without, per physics step: the servo model's command
  (:class:`~cpgquad.envs.servo.ServoBank`: the hobby servo takes a new setpoint once per
  20 ms frame and turns the joint state into speeds and torque limits every step), the motor
  command, ``stepSimulation`` and the joint-state read; per mini-step the base reads eq 24's
  observation needs (position/orientation, velocity, Euler angles);
- env: ``gym.make("cpgquad/QuadrupedCPG-v0")`` stepped with trot phases, as a user would.

    python benchmarks/env_throughput.py [--cycles 200] [--rounds 5]

Rounds are interleaved; the figures are medians. Env ÷ raw stepping alone is printed as
context, and the last line is env physics steps/s ÷ the floor's (target >= 0.95).
"""

from __future__ import annotations

import argparse
import statistics
import time
from dataclasses import dataclass

import gymnasium as gym
import numpy as np
import pybullet as pb

import cpgquad
from cpgquad.envs import QuadrupedEnv, SimParams
from cpgquad.envs.servo import ServoBank
from cpgquad.gaits import CLASSICAL_GAITS

_JOINTS = [0, 1, 2, 3]
_UNIT_GAINS = [1.0] * 4


@dataclass(frozen=True)
class FloorRates:
    """Mini-steps per second of the raw loop and of the floor loop (same targets, same robot)."""

    raw: float
    floor: float


def _world(robot: cpgquad.RobotSpec, sim: SimParams) -> QuadrupedEnv:
    """The env's own world and robot, reset as the env's first episode is."""
    env = QuadrupedEnv(robot=robot, sim=sim)
    env.reset(seed=0)
    return env


def floor_rates(targets: np.ndarray, robot: cpgquad.RobotSpec, sim: SimParams) -> FloorRates:
    """Time the floor loop through ``targets`` (one row per mini-step), then raw stepping alone.

    Rates are mini-steps (``sim.substeps`` physics steps each) per second.
    """
    rows = targets.tolist()
    servos = ServoBank(robot, sim.dt, sim.physics_dt, sim.position_gain, sim.velocity_gain)
    world = _world(robot, sim)
    client, body = world.client, world.robot_id
    commands = []
    s0, s1, s2, s3 = pb.getJointStates(body, _JOINTS, physicsClientId=client)
    q, qd = (s0[0], s1[0], s2[0], s3[0]), (s0[1], s1[1], s2[1], s3[1])
    start = time.perf_counter()
    for row in rows:
        for _ in range(sim.substeps):
            speeds, torques = servos.command(row, q, qd)
            commands.append((speeds, torques))  # for the raw loop (~0.03 % of a step)
            pb.setJointMotorControlArray(
                body,
                _JOINTS,
                pb.VELOCITY_CONTROL,
                targetVelocities=speeds,
                forces=torques,
                velocityGains=_UNIT_GAINS,
                physicsClientId=client,
            )
            pb.stepSimulation(physicsClientId=client)
            s0, s1, s2, s3 = pb.getJointStates(body, _JOINTS, physicsClientId=client)
            q, qd = (s0[0], s1[0], s2[0], s3[0]), (s0[1], s1[1], s2[1], s3[1])
        _, orientation = pb.getBasePositionAndOrientation(body, physicsClientId=client)
        pb.getBaseVelocity(body, physicsClientId=client)
        pb.getEulerFromQuaternion(orientation, physicsClientId=client)
    floor = len(rows) / (time.perf_counter() - start)
    world.close()

    world = _world(robot, sim)
    client, body = world.client, world.robot_id
    start = time.perf_counter()
    for speeds, torques in commands:
        pb.setJointMotorControlArray(
            body,
            _JOINTS,
            pb.VELOCITY_CONTROL,
            targetVelocities=speeds,
            forces=torques,
            velocityGains=_UNIT_GAINS,
            physicsClientId=client,
        )
        pb.stepSimulation(physicsClientId=client)
    raw = len(rows) / (time.perf_counter() - start)
    world.close()
    return FloorRates(raw=raw, floor=floor)


def raw_rate(
    targets: np.ndarray, robot: cpgquad.RobotSpec, sim: SimParams, read_state: bool
) -> float:
    """Mini-steps/s through ``targets``: the floor loop's if ``read_state``, else raw stepping's."""
    rates = floor_rates(targets, robot, sim)
    return rates.floor if read_state else rates.raw


def env_rate(cycles: int) -> tuple[float, np.ndarray]:
    """The CPG env's mini-steps/s over ``cycles`` trot steps, and the targets it sent."""
    env = gym.make(cpgquad.CPG_ENV_ID)
    env.reset(seed=0)
    phases = CLASSICAL_GAITS["trot"].astype(np.float32)
    recorded = []
    start = time.perf_counter()
    for _ in range(cycles):
        _, _, terminated, truncated, info = env.step(phases)
        recorded.append(info["joint_targets"])
        if terminated or truncated:
            env.reset()
    elapsed = time.perf_counter() - start
    env.close()
    targets = np.concatenate(recorded)
    return len(targets) / elapsed, targets


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cycles", type=int, default=200, help="RL steps (CPG cycles) per round")
    parser.add_argument("--rounds", type=int, default=5, help="interleaved measurement rounds")
    args = parser.parse_args()
    robot, sim = cpgquad.RobotSpec(), SimParams()
    physics = sim.substeps  # physics steps per mini-step

    raw_ratios, floor_ratios = [], []
    for round_index in range(args.rounds):
        env_steps, targets = env_rate(args.cycles)
        rates = floor_rates(targets, robot, sim)
        raw_ratios.append(env_steps / rates.raw)
        floor_ratios.append(env_steps / rates.floor)
        print(
            f"round {round_index}: physics steps/s: raw {rates.raw * physics:8.0f} | floor "
            f"(servo + raw + state reads) {rates.floor * physics:8.0f} | CPG env "
            f"{env_steps * physics:8.0f}"
        )
    print(f"{robot.servo} servo, {physics} physics steps per mini-step, {args.cycles} RL steps")
    print(f"context: env / raw PyBullet stepping alone = {statistics.median(raw_ratios):.3f}")
    print(
        "env physics steps/s / floor (servo + raw PyBullet + state reads) = "
        f"{statistics.median(floor_ratios):.3f}"
    )


if __name__ == "__main__":
    main()
