"""CPG-env throughput against raw PyBullet stepping, side by side in one process.

Both sides load the same URDF and send the same motor commands (one CPG cycle of trot targets,
replayed): the raw side calls only ``setJointMotorControl2`` x 4 and ``stepSimulation``; the env
side runs ``gym.make("cpgquad/QuadrupedCPG-v0")`` as a user would. A third loop adds the state
reads the observation needs to the raw loop, to show where the overhead goes.

    python benchmarks/env_throughput.py [--cycles 200] [--rounds 5]

The env's floor is the third loop: raw stepping plus the state reads the observation needs
(the env cannot observe less). The last line is env mini-steps/s ÷ that floor's steps/s
(median over interleaved rounds); env ÷ raw stepping alone is printed before it as context.
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium as gym
import numpy as np
import pybullet as pb

import cpgquad
from cpgquad.gaits import CLASSICAL_GAITS
from cpgquad.urdf import write_urdf


def raw_client(robot: cpgquad.RobotSpec, sim) -> tuple[int, int]:
    client = pb.connect(pb.DIRECT)
    pb.setPhysicsEngineParameter(fixedTimeStep=sim.dt, physicsClientId=client)
    pb.setGravity(0, 0, sim.gravity, physicsClientId=client)
    plane = pb.createMultiBody(
        0, pb.createCollisionShape(pb.GEOM_PLANE, physicsClientId=client), physicsClientId=client
    )
    body = pb.loadURDF(
        str(write_urdf(cpgquad.Morphology.nominal(), robot)),
        (0, 0, 0.0695),
        flags=pb.URDF_USE_INERTIA_FROM_FILE,
        physicsClientId=client,
    )
    for b, link in ((plane, -1), (body, -1), (body, 0), (body, 1), (body, 2), (body, 3)):
        pb.changeDynamics(b, link, lateralFriction=sim.lateral_friction, physicsClientId=client)
    return client, body


def raw_rate(targets: np.ndarray, robot, sim, read_state: bool) -> float:
    client, body = raw_client(robot, sim)
    joints = [0, 1, 2, 3]
    rows = targets.tolist()
    start = time.perf_counter()
    for row in rows:
        for joint, target in zip(joints, row, strict=True):
            pb.setJointMotorControl2(
                body,
                joint,
                pb.POSITION_CONTROL,
                targetPosition=target,
                force=robot.servo_max_torque,
                maxVelocity=robot.servo_max_velocity,
                positionGain=sim.position_gain,
                velocityGain=sim.velocity_gain,
                physicsClientId=client,
            )
        pb.stepSimulation(physicsClientId=client)
        if read_state:
            _, orientation = pb.getBasePositionAndOrientation(body, physicsClientId=client)
            pb.getBaseVelocity(body, physicsClientId=client)
            pb.getEulerFromQuaternion(orientation, physicsClientId=client)
            pb.getJointStates(body, joints, physicsClientId=client)
    elapsed = time.perf_counter() - start
    pb.disconnect(client)
    return len(rows) / elapsed


def env_rate(cycles: int) -> tuple[float, np.ndarray]:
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
    robot, sim = cpgquad.RobotSpec(), cpgquad.envs.SimParams()

    ratios, read_ratios = [], []
    for round_index in range(args.rounds):
        env_steps_per_s, targets = env_rate(args.cycles)
        raw_steps_per_s = raw_rate(targets, robot, sim, read_state=False)
        read_steps_per_s = raw_rate(targets, robot, sim, read_state=True)
        ratios.append(env_steps_per_s / raw_steps_per_s)
        read_ratios.append(read_steps_per_s / raw_steps_per_s)
        print(
            f"round {round_index}: raw {raw_steps_per_s:9.0f} steps/s | raw + state reads "
            f"{read_steps_per_s:9.0f} | CPG env {env_steps_per_s:9.0f} mini-steps/s"
        )
    floor_ratios = [e / r for e, r in zip(ratios, read_ratios, strict=True)]
    print(f"state reads alone cost: raw+reads / raw = {statistics.median(read_ratios):.3f}")
    print(f"context: env mini-steps/s / raw PyBullet steps/s = {statistics.median(ratios):.3f}")
    print(
        "env mini-steps/s / (raw PyBullet + state reads) steps/s = "
        f"{statistics.median(floor_ratios):.3f}"
    )


if __name__ == "__main__":
    main()
