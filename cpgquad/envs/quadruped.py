"""PyBullet simulation of the four-servo quadruped with joint-target actions (one physics step)."""

from __future__ import annotations

from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
import pybullet as pb

from cpgquad.envs.sim_params import SimParams
from cpgquad.errors import ConfigError
from cpgquad.morphology import LEG_NAMES, Morphology, MorphologyBounds, RobotSpec
from cpgquad.observation import OBS_DIM, OBSERVATION
from cpgquad.urdf import write_urdf

MiniStep = tuple[tuple[float, ...], tuple[float, ...], bool]
"""What :meth:`QuadrupedEnv.advance` returns: observation values, step terms, fallen."""
STEP_TERMS = ("reward_forward", "reward_energy", "reward_alive", "energy", "mechanical_energy")
"""The per-step terms :meth:`QuadrupedEnv.advance` returns, in order; also ``info`` keys."""


def check_action(action: Any, name: str) -> np.ndarray:
    """Return ``action`` as a float64 vector of 4, or raise a ``ValueError`` that says why not."""
    try:
        array = np.asarray(action, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: action {action!r} is not numeric; expected 4 numbers") from None
    if array.shape != (4,):
        raise ValueError(
            f"{name}: action has shape {array.shape}, expected (4,) (one value per leg: "
            "FL, FR, HL, HR)"
        )
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name}: action {array.tolist()} contains NaN or inf")
    return array


class QuadrupedEnv(gym.Env):
    """The robot on a flat floor; one ``step`` is one physics step of ``sim.dt`` seconds.

    Action: the 4 joint targets in rad (FL, FR, HL, HR; positive swings the foot forward),
    clipped to the servo range. The servos are PyBullet position motors limited to the MG90S
    torque and speed of :class:`RobotSpec`.

    Observation (46 float32, :data:`cpgquad.observation.OBSERVATION`, also published as
    ``observation_structure``): e_t = base position (3), roll/pitch/yaw (3), base linear
    velocity (3), base angular velocity (3), joint positions (4), joint positions one and two
    steps ago (2 x 4), joint velocities (4), joint velocities one and two steps ago (2 x 4),
    previous action (4); then the morphology's 6 scale factors xi.

    Reward per step (§V-A): (x_{n+1} - x_n) / alpha1 - alpha2 |theta|^2 + r_alive, with theta
    the commanded joint targets; ``info`` reports the three terms separately.

    The body can change at reset: ``reset(options={"morphology": m})``. The robot is then
    removed and the new URDF loaded in the same PyBullet client.
    """

    metadata: ClassVar[dict] = {"render_modes": ["human", "rgb_array"], "render_fps": 240}

    def __init__(
        self,
        morphology: Morphology | list[float] | np.ndarray | None = None,
        robot: RobotSpec | None = None,
        sim: SimParams | None = None,
        bounds: MorphologyBounds | None = None,
        render_mode: str | None = None,
        urdf_dir: str | None = None,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ConfigError(
                f"render_mode {render_mode!r} is not supported; allowed: None, 'human', 'rgb_array'"
            )
        self.robot = robot or RobotSpec()
        self.sim = sim or SimParams()
        self.bounds = bounds or MorphologyBounds()
        self.morphology = Morphology.coerce(morphology, bounds=self.bounds)
        self.render_mode = render_mode
        self.metadata = {**self.metadata, "render_fps": round(1.0 / self.sim.dt)}
        self._urdf_dir = urdf_dir

        self.action_space = gym.spaces.Box(
            self.robot.joint_lower, self.robot.joint_upper, shape=(4,), dtype=np.float32
        )
        high = np.full(OBS_DIM, np.inf, dtype=np.float32)
        self.observation_space = gym.spaces.Box(-high, high, dtype=np.float32)
        self.observation_structure = OBSERVATION.structure

        # human: PyBullet's own GUI window draws every physics step (needs a display)
        self._client = pb.connect(pb.GUI if render_mode == "human" else pb.DIRECT)
        pb.setPhysicsEngineParameter(fixedTimeStep=self.sim.dt, physicsClientId=self._client)
        pb.setGravity(0, 0, self.sim.gravity, physicsClientId=self._client)
        self._plane = self._load_plane()
        self._robot_id: int | None = None
        self._loaded_morphology: Morphology | None = None
        self._joints = list(range(len(LEG_NAMES)))
        self._xi = self.morphology.to_array()
        self._reset_state()

    # ------------------------------------------------------------------ set-up
    def _load_plane(self) -> int:
        shape = pb.createCollisionShape(pb.GEOM_PLANE, physicsClientId=self._client)
        plane = pb.createMultiBody(0, shape, physicsClientId=self._client)
        pb.changeDynamics(
            plane, -1, lateralFriction=self.sim.lateral_friction, physicsClientId=self._client
        )
        return plane

    def _load_robot(self) -> None:
        if self._robot_id is not None:
            pb.removeBody(self._robot_id, physicsClientId=self._client)
        path = write_urdf(self.morphology, self.robot, self._urdf_dir)
        self._robot_id = pb.loadURDF(
            str(path),
            flags=pb.URDF_USE_INERTIA_FROM_FILE,
            physicsClientId=self._client,
        )
        for link in (-1, *self._joints):
            pb.changeDynamics(
                self._robot_id,
                link,
                lateralFriction=self.sim.lateral_friction,
                physicsClientId=self._client,
            )
        for joint in self._joints:  # switch off PyBullet's default velocity motors
            pb.setJointMotorControl2(
                self._robot_id, joint, pb.VELOCITY_CONTROL, force=0, physicsClientId=self._client
            )
        self._loaded_morphology = self.morphology
        legs = max(
            self.robot.leg_length * self.morphology.front_leg_length,
            self.robot.leg_length * self.morphology.hind_leg_length,
        )
        self._spawn_height = self.robot.body_height / 2 + legs + self.sim.spawn_clearance

    def _reset_state(self) -> None:
        zeros = [0.0] * 4
        self._q_history = [zeros, zeros]
        self._qd_history = [zeros, zeros]
        self._previous_action = zeros
        self._x = 0.0
        self._x_start = 0.0

    # ------------------------------------------------------------------ API
    @property
    def client(self) -> int:
        """The PyBullet physics client this env owns."""
        return self._client

    @property
    def robot_id(self) -> int:
        """PyBullet body id of the robot (changes when the morphology changes)."""
        assert self._robot_id is not None, "call reset() first"
        return self._robot_id

    @property
    def x_position(self) -> float:
        """Base x position (m) after the last physics step."""
        return self._x

    @property
    def distance(self) -> float:
        """Forward distance (m) covered since the end of the last reset."""
        return self._x - self._x_start

    def foot_contacts(self) -> np.ndarray:
        """Which legs (FL, FR, HL, HR) press on the floor after the last physics step: 4 bools.

        A leg is in stance when one of its contact points with the floor carries a normal force
        (PyBullet also reports points that are merely within the contact margin, with force 0).
        """
        touching = np.zeros(len(self._joints), dtype=bool)
        points = pb.getContactPoints(self.robot_id, self._plane, physicsClientId=self._client)
        for point in points:
            if point[3] >= 0 and point[9] > 0.0:  # linkIndexA (-1 is the body), normalForce
                touching[point[3]] = True
        return touching

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        options = options or {}
        unknown = sorted(set(options) - {"morphology"})
        if unknown:
            raise ConfigError(
                f"QuadrupedEnv.reset: unknown options {unknown}; allowed: ['morphology']"
            )
        if options.get("morphology") is not None:
            self.morphology = Morphology.coerce(options["morphology"], bounds=self.bounds)
            self._xi = self.morphology.to_array()
        if self._robot_id is None or self.morphology != self._loaded_morphology:
            self._load_robot()
        c, body = self._client, self._robot_id
        pb.resetBasePositionAndOrientation(
            body, (0, 0, self._spawn_height), (0, 0, 0, 1), physicsClientId=c
        )
        pb.resetBaseVelocity(body, (0, 0, 0), (0, 0, 0), physicsClientId=c)
        for joint in self._joints:
            pb.resetJointState(body, joint, 0.0, 0.0, physicsClientId=c)
        self._reset_state()
        targets = [0.0] * 4
        for _ in range(self.sim.settle_steps):
            self._command(targets)
            pb.stepSimulation(physicsClientId=c)
        values, _, _ = self._read_state()
        self._x_start = self._x
        return np.array(values, dtype=np.float32), {"x_position": self._x, "distance": 0.0}

    def _command(self, targets) -> None:
        c, body, robot, sim = self._client, self._robot_id, self.robot, self.sim
        for joint, target in zip(self._joints, targets, strict=True):
            pb.setJointMotorControl2(
                body,
                joint,
                pb.POSITION_CONTROL,
                targetPosition=target,
                force=robot.servo_max_torque,
                maxVelocity=robot.servo_max_velocity,
                positionGain=sim.position_gain,
                velocityGain=sim.velocity_gain,
                physicsClientId=c,
            )

    def _read_state(self) -> tuple[tuple[float, ...], float, bool]:
        """Read the robot once; return the 46 observation values, mechanical power, fallen.

        The values are in the order of :data:`~cpgquad.observation.OBSERVATION`.
        """
        c, body = self._client, self._robot_id
        position, orientation = pb.getBasePositionAndOrientation(body, physicsClientId=c)
        linear, angular = pb.getBaseVelocity(body, physicsClientId=c)
        roll, pitch, yaw = pb.getEulerFromQuaternion(orientation, physicsClientId=c)
        joint_states = pb.getJointStates(body, self._joints, physicsClientId=c)
        q, qd, _, torque = zip(*joint_states, strict=True)
        power = abs(torque[0] * qd[0]) + abs(torque[1] * qd[1]) + abs(torque[2] * qd[2])
        power += abs(torque[3] * qd[3])
        q1, q2 = self._q_history
        qd1, qd2 = self._qd_history
        values = (
            *position,
            roll,
            pitch,
            yaw,
            *linear,
            *angular,
            *q,
            *q1,
            *q2,
            *qd,
            *qd1,
            *qd2,
            *self._previous_action,
            *self._xi,
        )
        self._q_history = [q, q1]
        self._qd_history = [qd, qd1]
        self._x = position[0]
        sim = self.sim
        fallen = (
            abs(roll) > sim.max_tilt or abs(pitch) > sim.max_tilt or position[2] < sim.min_height
        )
        return values, power, fallen

    def clip_targets(self, targets: np.ndarray) -> np.ndarray:
        """Joint targets limited to the servo range of :class:`RobotSpec`."""
        return np.clip(targets, self.robot.joint_lower, self.robot.joint_upper)

    def advance(self, targets: list[float]) -> MiniStep:
        """One physics mini-step towards ``targets`` (4 floats, already valid and clipped).

        The mini-step API: :meth:`step` runs one, :class:`~cpgquad.envs.CPGActionWrapper` runs
        N per CPG cycle, and a :class:`~cpgquad.envs.MiniStepWrapper` between the two can change
        each one. Returns the 46 observation values (plain floats, in the order of
        :data:`~cpgquad.observation.OBSERVATION`), the terms ``(reward_forward, reward_energy,
        reward_alive, energy, mechanical_energy)`` (:data:`STEP_TERMS`) and whether the robot
        has fallen.
        """
        x_before = self._x
        self._command(targets)
        pb.stepSimulation(physicsClientId=self._client)
        self._previous_action = targets
        values, power, fallen = self._read_state()
        sim = self.sim
        energy = targets[0] ** 2 + targets[1] ** 2 + targets[2] ** 2 + targets[3] ** 2
        terms = (
            (self._x - x_before) / sim.alpha1,
            -sim.alpha2 * energy,
            0.0 if fallen else sim.alive_bonus,
            energy,
            power * sim.dt,
        )
        return values, terms, fallen

    def step(self, action):
        targets = self.clip_targets(check_action(action, "Quadruped-v0"))
        values, terms, fallen = self.advance(targets.tolist())
        info = dict(zip(STEP_TERMS, terms, strict=True))
        info.update(x_position=self.x_position, distance=self.distance, joint_targets=targets)
        return (
            np.array(values, dtype=np.float32),
            terms[0] + terms[1] + terms[2],
            fallen,
            False,
            info,
        )

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        position, _ = pb.getBasePositionAndOrientation(self._robot_id, physicsClientId=self._client)
        width, height = 320, 240
        view = pb.computeViewMatrixFromYawPitchRoll(
            cameraTargetPosition=position,
            distance=0.35,
            yaw=45,
            pitch=-25,
            roll=0,
            upAxisIndex=2,
            physicsClientId=self._client,
        )
        projection = pb.computeProjectionMatrixFOV(
            fov=60, aspect=width / height, nearVal=0.01, farVal=5.0, physicsClientId=self._client
        )
        _, _, rgba, _, _ = pb.getCameraImage(
            width,
            height,
            view,
            projection,
            renderer=pb.ER_TINY_RENDERER,
            physicsClientId=self._client,
        )
        return np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[:, :, :3].copy()

    def close(self) -> None:
        if self._client is not None and pb.isConnected(self._client):
            pb.disconnect(self._client)
        self._client = None
