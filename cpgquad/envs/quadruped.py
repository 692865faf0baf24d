"""PyBullet simulation of the four-servo quadruped with joint-target actions (one mini-step)."""

from __future__ import annotations

import math
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np

from cpgquad.envs.bullet import pybullet as pb
from cpgquad.envs.servo import ServoBank
from cpgquad.envs.sim_params import SimParams
from cpgquad.errors import ConfigError
from cpgquad.morphology import LEG_NAMES, Morphology, MorphologyBounds, RobotSpec
from cpgquad.observation import OBS_DIM, OBSERVATION
from cpgquad.urdf import write_urdf

MiniStep = tuple[tuple[float, ...], tuple[float, ...], bool]
"""What :meth:`QuadrupedEnv.advance` returns: observation values, step terms, fallen."""
STEP_TERMS = ("reward_forward", "reward_energy", "reward_alive", "energy", "mechanical_energy")
"""The per-step terms :meth:`QuadrupedEnv.advance` returns, in order; also ``info`` keys."""
_UNIT_GAINS = [1.0] * 4
"""Velocity gain 1: PyBullet's velocity motor then drives exactly to the target speed."""
RESET_WORLD_EVERY = 32
"""Morphology changes between two resets of the whole PyBullet world (memory stays flat)."""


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


def spawn_height(morphology: Morphology, robot: RobotSpec, sim: SimParams) -> float:
    """Height (m) of the body's centre at reset: the longer legs' feet ``sim.spawn_clearance``
    above the floor."""
    legs = robot.leg_length * max(morphology.front_leg_length, morphology.hind_leg_length)
    return robot.body_height / 2 + legs + sim.spawn_clearance


class QuadrupedEnv(gym.Env):
    """The robot on a flat floor; one ``step`` is one mini-step of ``sim.dt`` seconds.

    Action: the 4 joint targets in rad (FL, FR, HL, HR; positive swings the foot forward),
    clipped to the servo range. A mini-step is ``sim.substeps`` PyBullet steps; the servos
    (:mod:`cpgquad.envs.servo`, ``robot.servo``) turn the targets into motor commands at each.
    The configured friction is the effective foot-floor coefficient (the floor gets 1.0).

    Observation (46 float32, :data:`cpgquad.observation.OBSERVATION`, also published as
    ``observation_structure``): e_t = base position (3), roll/pitch/yaw (3), base linear
    velocity (3), base angular velocity (3), joint positions (4), joint positions one and two
    steps ago (2 x 4), joint velocities (4), joint velocities one and two steps ago (2 x 4),
    previous action (4); then the morphology's 6 scale factors xi.

    Reward per step (§V-A): (x_{n+1} - x_n) / alpha1 - alpha2 |theta|^2 + r_alive, with theta
    the commanded joint targets; ``info`` reports the three terms separately, the paper's
    energy |theta|^2, the motors' mechanical energy sum |tau qd| dt over the physics steps
    (``mechanical_energy``, J) and the cost of transport since the reset (``cost_of_transport``:
    mechanical energy / (m g |distance|), inf before the robot has moved).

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
        self._plane = self._build_world()
        self._robot_id: int | None = None
        self._bodies_removed = 0
        self._loaded_morphology: Morphology | None = None
        self._joints = list(range(len(LEG_NAMES)))
        self._servos = ServoBank(
            self.robot,
            self.sim.dt,
            self.sim.physics_dt,
            self.sim.position_gain,
            self.sim.velocity_gain,
        )
        self.mass = 0.0
        self._xi = self.morphology.to_array()
        self._reset_state()

    # ------------------------------------------------------------------ set-up
    def _build_world(self) -> int:
        """Physics settings, gravity and the floor in an empty world; returns the floor's id."""
        pb.setPhysicsEngineParameter(
            fixedTimeStep=self.sim.physics_dt,
            numSolverIterations=self.sim.solver_iterations,
            contactERP=self.sim.contact_erp,
            globalCFM=self.sim.global_cfm,
            physicsClientId=self._client,
        )
        pb.setGravity(0, 0, self.sim.gravity, physicsClientId=self._client)
        shape = pb.createCollisionShape(pb.GEOM_PLANE, physicsClientId=self._client)
        plane = pb.createMultiBody(0, shape, physicsClientId=self._client)
        # Bullet combines friction and restitution as the product of the two bodies' values,
        # and rolling/spinning friction as rolling_a * friction_b + rolling_b * friction_a: with
        # these floor values the robot's own coefficients are the effective ones.
        pb.changeDynamics(
            plane,
            -1,
            lateralFriction=1.0,
            spinningFriction=0.0,
            rollingFriction=0.0,
            restitution=1.0,
            physicsClientId=self._client,
        )
        return plane

    def _load_robot(self) -> None:
        if self._robot_id is not None:
            # removeBody leaves ~18 KB per body behind in Bullet, an emptied world nothing; but
            # emptying costs several loadURDFs, so it is done every RESET_WORLD_EVERY bodies
            self._bodies_removed += 1
            if self._bodies_removed % RESET_WORLD_EVERY == 0:
                pb.resetSimulation(physicsClientId=self._client)
                self._plane = self._build_world()
            else:
                pb.removeBody(self._robot_id, physicsClientId=self._client)
        path = write_urdf(self.morphology, self.robot, self._urdf_dir)
        self._robot_id = pb.loadURDF(
            str(path),
            flags=pb.URDF_USE_INERTIA_FROM_FILE,
            physicsClientId=self._client,
        )
        sim = self.sim
        for link in (-1, *self._joints):
            # one call per link with only these keys: PyBullet silently skips the whole call on
            # a link given a body-wide key (damping, collision margin)
            pb.changeDynamics(
                self._robot_id,
                link,
                lateralFriction=sim.lateral_friction,
                spinningFriction=sim.spinning_friction,
                rollingFriction=sim.rolling_friction,
                restitution=sim.restitution,
                physicsClientId=self._client,
            )
        pb.changeDynamics(
            self._robot_id,
            -1,
            linearDamping=sim.linear_damping,
            angularDamping=sim.angular_damping,
            physicsClientId=self._client,
        )
        self.mass = sum(
            pb.getDynamicsInfo(self._robot_id, link, physicsClientId=self._client)[0]
            for link in (-1, *self._joints)
        )
        self._loaded_morphology = self.morphology
        self._spawn_height = spawn_height(self.morphology, self.robot, self.sim)

    def _reset_state(self) -> None:
        zeros = (0.0,) * 4
        self._q_history = [zeros, zeros]
        self._qd_history = [zeros, zeros]
        self._q, self._qd = zeros, zeros
        self._previous_action = zeros
        self._x = 0.0
        self._x_start = 0.0
        self._work = 0.0
        self._servos.reset()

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
        zeros = [0.0] * 4
        for _ in range(self.sim.settle_steps):
            self._physics(zeros)
        values, _ = self._read_state()
        self._x_start = self._x
        self._work = 0.0
        return np.array(values, dtype=np.float32), self._info_at_reset()

    def _info_at_reset(self) -> dict[str, float]:
        return {"x_position": self._x, "distance": 0.0, "cost_of_transport": math.inf}

    def _physics(self, targets: list[float]) -> float:
        """The ``substeps`` physics steps of one mini-step; returns the motors' work |tau qd| dt.

        Each step: the servos' command from the joint state after the previous step, one
        ``setJointMotorControlArray``, one ``stepSimulation``, one ``getJointStates``.
        """
        c, body, joints, command = self._client, self._robot_id, self._joints, self._servos.command
        control, step, read = pb.setJointMotorControlArray, pb.stepSimulation, pb.getJointStates
        q, qd = self._q, self._qd
        power = 0.0
        for _ in range(self.sim.substeps):
            speeds, torques = command(targets, q, qd)
            control(
                body,
                joints,
                pb.VELOCITY_CONTROL,
                targetVelocities=speeds,
                forces=torques,
                velocityGains=_UNIT_GAINS,
                physicsClientId=c,
            )
            step(physicsClientId=c)
            # (position, velocity, reaction forces, motor torque) of the 4 joints
            s0, s1, s2, s3 = read(body, joints, physicsClientId=c)
            q = (s0[0], s1[0], s2[0], s3[0])
            qd = (s0[1], s1[1], s2[1], s3[1])
            power += abs(s0[3] * s0[1]) + abs(s1[3] * s1[1]) + abs(s2[3] * s2[1])
            power += abs(s3[3] * s3[1])
        self._q, self._qd = q, qd
        return power * self.sim.physics_dt

    def _read_state(self) -> tuple[tuple[float, ...], bool]:
        """Read the robot once; return the 46 observation values and whether it has fallen.

        The values are in the order of :data:`~cpgquad.observation.OBSERVATION`; the joint
        state is the one the last physics step read.
        """
        c, body = self._client, self._robot_id
        position, orientation = pb.getBasePositionAndOrientation(body, physicsClientId=c)
        linear, angular = pb.getBaseVelocity(body, physicsClientId=c)
        roll, pitch, yaw = pb.getEulerFromQuaternion(orientation, physicsClientId=c)
        q, qd = self._q, self._qd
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
        return values, self.sim.fallen(roll, pitch, position[2])

    @property
    def cost_of_transport(self) -> float:
        """Mechanical energy since the reset over (weight x |distance|); inf before any travel."""
        travelled = abs(self.distance)
        if travelled == 0.0:
            return math.inf
        return self._work / (self.mass * abs(self.sim.gravity) * travelled)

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
        work = self._physics(targets)
        self._work += work
        self._previous_action = targets
        values, fallen = self._read_state()
        sim = self.sim
        energy = targets[0] ** 2 + targets[1] ** 2 + targets[2] ** 2 + targets[3] ** 2
        terms = (
            (self._x - x_before) / sim.alpha1,
            -sim.alpha2 * energy,
            0.0 if fallen else sim.alive_bonus,
            energy,
            work,
        )
        return values, terms, fallen

    def step(self, action):
        targets = self.clip_targets(check_action(action, "Quadruped-v0"))
        values, terms, fallen = self.advance(targets.tolist())
        info = dict(zip(STEP_TERMS, terms, strict=True))
        info.update(
            x_position=self.x_position,
            distance=self.distance,
            cost_of_transport=self.cost_of_transport,
            joint_targets=targets,
        )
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
