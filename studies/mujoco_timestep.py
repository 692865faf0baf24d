"""The time-step study on a second engine: the same robot, CPG and servos in MuJoCo.

    python studies/mujoco_timestep.py [--substeps 5 10 20] [--seeds 20] [--first-seed 0]
        [--contact-time 0.002] [--bodies nominal ...] [--raw rollouts.csv] [--out table.md]
    python studies/mujoco_timestep.py --substeps 20 --contact-time 0.0005 0.001 0.002 0.005 ...
    python studies/mujoco_timestep.py --table-from a.csv b.csv [--substeps ...] [--out t.md]

``studies/timestep_convergence.py`` finds PyBullet's mean 100-step distances still moving by
more than 5 % when its physics step halves from 1/2400 to 1/4800 s. This script asks whether
the robot does that or PyBullet's contact solve does: it runs the same rollouts (bodies,
gaits, rollout seeds, CPG, hobby servos) in MuJoCo at the same physics steps and prints the
same tables (``timestep_convergence.table``), S physics steps per 1/240 s CPG mini-step.

What is the same as :class:`cpgquad.envs.QuadrupedEnv`: the URDF (``cpgquad.urdf``, with a
floating joint added so that MuJoCo frees the body), the floor friction (the robot's
coefficient is the effective one: MuJoCo takes the larger of two geoms' values), no spinning
or rolling friction (``condim`` 3), no restitution, no body damping, the spawn height, the
settling at reset, the fall test, the CPG and its seed, and the servos:
:class:`cpgquad.envs.servo.ServoBank` gives each physics step's target joint speeds and torque
limits. What differs: PyBullet drives the joints with velocity
constraints solved together with the contacts; MuJoCo has none, so each physics step here
measures how the joint speeds one step on respond to the four joint torques (MuJoCo's finite
differences from the current state, contacts included) and applies the torques, each within
its limit, that bring the speeds to the targets (:meth:`MujocoRollout._motor_torques`): in
the air a leg's step response is PyBullet's to 1e-6 rad. PyBullet's contacts are rigid
(penetration removed at ERP 0.2 per step); MuJoCo's are soft constraints with a time constant
(``--contact-time``, default 2 ms, the stiffest that MuJoCo takes at 1/1200 s: it needs at
least two physics steps) and critical damping. The time constant stays fixed as the step
shrinks, so a converged MuJoCo is a converged model, not a converged solver for a changing one.

The rollouts go to ``--raw`` in ``timestep_convergence``'s CSV format with engine ``mujoco``
(so neither script takes the other's files; the iterations column holds MuJoCo's solver
iterations, the contact_erp column the contact time constant), resumable and mergeable
(``--first-seed``, ``--table-from``) in the same way.
"""

from __future__ import annotations

import argparse
import re
import time
from pathlib import Path

import mujoco
import numpy as np
import timestep_convergence as study  # the sibling script (python puts its folder on the path)
from gymnasium.utils import seeding
from scipy.spatial.transform import Rotation

from cpgquad.cpg import CPG, CPGParams
from cpgquad.envs import SimParams
from cpgquad.envs.quadruped import spawn_height
from cpgquad.envs.servo import ServoBank
from cpgquad.gaits import CLASSICAL_GAITS
from cpgquad.morphology import Morphology, RobotSpec
from cpgquad.urdf import render_urdf

ENGINE = "mujoco"
"""The engine column of this script's rollout files (``timestep_convergence.Conditions``)."""
SOLVER_ITERATIONS = 100
"""MuJoCo's default; its Newton solver stops earlier once converged (tolerance 1e-8)."""
CONTACT_TIME = 0.002
"""s; the soft contact's time constant (MuJoCo ``solref[0]``); see the module docstring."""
PROBE_TORQUE = 0.01
"""N m; the torque step by which a joint's one-step speed response is measured."""
_STATE = mujoco.mjtState.mjSTATE_INTEGRATION
_FLOATING_BASE = (
    '<link name="world"/><joint name="base" type="floating">'
    '<parent link="world"/><child link="body"/></joint>'
)


def mujoco_model(
    morphology: Morphology, robot: RobotSpec, sim: SimParams, contact_time: float
) -> mujoco.MjModel:
    """The URDF of ``morphology`` as a free MuJoCo body on a floor, stepping ``sim.physics_dt``."""
    urdf = render_urdf(morphology, robot)
    urdf = re.sub(r"(<robot [^>]*>)", r"\1" + _FLOATING_BASE, urdf, count=1)
    spec = mujoco.MjSpec.from_string(urdf)
    spec.option.timestep = sim.physics_dt
    spec.option.gravity = (0.0, 0.0, sim.gravity)
    spec.option.iterations = SOLVER_ITERATIONS
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC  # Coulomb's cone, not a pyramid
    friction = (sim.lateral_friction, 0.0, 0.0)
    solref = (contact_time, 1.0)
    for geom in spec.geoms:  # the robot's: they touch the floor only, as in PyBullet
        geom.contype, geom.conaffinity, geom.condim = 1, 0, 3
        geom.friction, geom.solref = friction, solref
    floor = spec.worldbody.add_geom()
    floor.type = mujoco.mjtGeom.mjGEOM_PLANE
    floor.size = (0.0, 0.0, 1.0)
    floor.contype, floor.conaffinity, floor.condim = 0, 1, 3
    floor.friction, floor.solref = friction, solref
    for joint in spec.joints:
        if joint.type == mujoco.mjtJoint.mjJNT_HINGE:  # a torque motor: ctrl = N m
            joint.actfrclimited = mujoco.mjtLimited.mjLIMITED_FALSE  # the solve limits it
            actuator = spec.add_actuator()
            actuator.target = joint.name
            actuator.trntype = mujoco.mjtTrn.mjTRN_JOINT
    return spec.compile()


class MujocoRollout:
    """``QuadrupedEnv`` + ``CPGActionWrapper``'s rollout of constant phases, in MuJoCo."""

    def __init__(
        self, robot: RobotSpec, sim: SimParams, cpg: CPGParams, contact_time: float
    ) -> None:
        self.robot, self.sim, self.contact_time = robot, sim, contact_time
        self.cpg = CPG.from_params(cpg)
        self.servos = ServoBank(robot, sim.dt, sim.physics_dt, sim.position_gain, sim.velocity_gain)

    def load(self, morphology: Morphology) -> None:
        """A new MuJoCo model and state of ``morphology``, standing at the spawn height."""
        self.model = mujoco_model(morphology, self.robot, self.sim, self.contact_time)
        self.data = mujoco.MjData(self.model)
        self._state = np.empty(mujoco.mj_stateSize(self.model, _STATE))
        self._torques = np.zeros(4)
        self._response = np.empty((2 * self.model.nv + self.model.na, self.model.nu))
        self.hinges = self.model.jnt_dofadr[1:]  # the free joint is joint 0
        self.angles = self.model.jnt_qposadr[1:]
        self.data.qpos[2] = spawn_height(morphology, self.robot, self.sim)
        mujoco.mj_forward(self.model, self.data)

    def _motor_torques(self, speeds: np.ndarray, limits: np.ndarray) -> np.ndarray:
        """What PyBullet's velocity motors apply: the joint torques, each within its limit,
        after which the joint speeds are nearest ``speeds`` at the end of the physics step.

        The joint speeds one step on, with the previous torques, and their derivatives in the
        torques (contacts, the body and the other legs included: MuJoCo's finite differences
        from this state) give the linear response; the solve then keeps a torque at its limit
        where the target needs more. The state is left as it was.
        """
        model, data = self.model, self.data
        base = self._torques
        data.ctrl[:] = base
        mujoco.mjd_transitionFD(model, data, PROBE_TORQUE, False, None, self._response, None, None)
        response = self._response[model.nv + self.hinges]  # d(next joint speeds) / d(torques)
        mujoco.mj_getState(model, data, self._state, _STATE)
        mujoco.mj_step(model, data)
        reached = data.qvel[self.hinges].copy()
        mujoco.mj_setState(model, data, self._state, _STATE)
        wanted = speeds - reached + response @ base
        torques = np.linalg.solve(response, wanted)
        free = np.abs(torques) <= limits
        while not free.all():  # hold the torques beyond their limit there, solve the others
            torques = np.where(free, torques, np.clip(torques, -limits, limits))
            if free.any():
                rest = wanted - response[:, ~free] @ torques[~free]
                torques[free] = np.linalg.solve(response[np.ix_(free, free)], rest[free])
            within = np.abs(torques) <= limits
            if (within | ~free).all():
                break
            free &= within
        return torques

    def mini_step(self, targets: list[float]) -> bool:
        """``sim.substeps`` physics steps towards ``targets``; True if the robot has fallen."""
        model, data, sim = self.model, self.data, self.sim
        for _ in range(sim.substeps):
            q, qd = data.qpos[self.angles], data.qvel[self.hinges]
            speeds, limits = self.servos.command(targets, q.tolist(), qd.tolist())
            self._torques = self._motor_torques(np.array(speeds), np.array(limits))
            data.ctrl[:] = self._torques
            mujoco.mj_step(model, data)
        roll, pitch, _ = Rotation.from_quat(data.qpos[3:7], scalar_first=True).as_euler("xyz")
        return sim.fallen(roll, pitch, data.qpos[2])

    def reset(self, morphology: Morphology, seed: int) -> None:
        """``QuadrupedEnv.reset(seed=seed)`` in MuJoCo: the robot loaded, its servos powered
        on, the CPG started as ``CPGActionWrapper`` starts it, the robot settled on its legs."""
        self.load(morphology)
        self.servos.reset()
        env_random, _ = seeding.np_random(seed)
        self.cpg.reset(seed=int(env_random.integers(2**31)))
        for _ in range(self.sim.settle_steps):
            self.mini_step([0.0] * 4)

    def distance(self, morphology: Morphology, phases: np.ndarray, seed: int, steps: int) -> float:
        """Forward distance (m) after ``steps`` CPG cycles of ``phases`` or at the fall, from
        ``reset(seed=seed)`` (the same CPG start phases as the PyBullet env's)."""
        self.reset(morphology, seed)
        start = self.data.qpos[0]
        low, high = self.robot.joint_lower, self.robot.joint_upper
        for _ in range(steps):
            for targets in np.clip(self.cpg.cycle(phases), low, high).tolist():
                if self.mini_step(targets):
                    return float(self.data.qpos[0] - start)
        return float(self.data.qpos[0] - start)


def setting(substeps: int, contact_time: float) -> study.Setting:
    """The timestep study's setting key for a MuJoCo run (see the module docstring)."""
    return substeps, SOLVER_ITERATIONS, False, contact_time


def label(setting: study.Setting) -> str:
    """A MuJoCo setting's column head: its physics step and contact time constant."""
    substeps, _, _, contact_time = setting
    return f"1/{240 * substeps} s, contact {1e3 * contact_time:g} ms"


def simulate(
    conditions: study.Conditions,
    settings: list[study.Setting],
    seeds: list[int],
    rollouts: dict[tuple, float],
    raw: Path | None,
    bodies: list[str] | None = None,
) -> None:
    """Add every missing (setting, body, gait, seed) rollout of the paper CPG to ``rollouts``
    (settings from :func:`setting`, ``bodies`` of ``BODIES``, default all); saved to ``raw``
    after each seed."""
    robot = RobotSpec(servo=conditions.servo, foot=conditions.foot)
    runners = {}
    for key in settings:
        substeps, _, _, contact_time = key
        sim = SimParams(substeps=substeps)
        cpg = CPGParams(f=study.CPGS["paper"], dt=sim.dt)
        runners[key] = MujocoRollout(robot, sim, cpg, contact_time)
    start = time.perf_counter()
    for seed in seeds:
        for key, runner in runners.items():
            for body_name in bodies or list(study.BODIES):
                for gait, phases in CLASSICAL_GAITS.items():
                    index = ("paper", key, body_name, gait, seed)
                    if index not in rollouts:
                        rollouts[index] = runner.distance(
                            study.BODIES[body_name],
                            np.asarray(phases, dtype=float),
                            seed,
                            conditions.steps,
                        )
        if raw is not None:
            study.write_raw(raw, rollouts, conditions)
        print(f"seed {seed} done, {time.perf_counter() - start:.0f} s", flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=100, help="RL steps per rollout")
    parser.add_argument("--substeps", type=int, nargs="+", default=[5, 10, 20])
    parser.add_argument("--seeds", type=int, default=20, help="rollout seeds per cell")
    parser.add_argument("--first-seed", type=int, default=0, help="the first rollout seed")
    parser.add_argument(
        "--contact-time",
        type=float,
        nargs="+",
        default=[CONTACT_TIME],
        help="s; several with one --substeps: the distances side by side",
    )
    parser.add_argument("--bodies", nargs="+", default=None, choices=list(study.BODIES))
    parser.add_argument("--raw", type=Path, default=None, help="keep every rollout here (CSV)")
    parser.add_argument("--table-from", type=Path, nargs="+", default=None)
    parser.add_argument("--out", type=Path, default=None, help="write the table here too")
    args = parser.parse_args()
    for s in args.substeps:
        if s < 1:
            parser.error(f"--substeps {s}: physics steps per mini-step must be >= 1")
    shortest = 2 * SimParams().dt / min(args.substeps)
    for contact_time in args.contact_time:
        if contact_time < shortest:
            parser.error(
                f"--contact-time {contact_time} s is below two physics steps of the coarsest "
                f"setting ({shortest:.5f} s); MuJoCo would stiffen it"
            )
    if len(args.contact_time) > 1 and len(args.substeps) > 1:
        parser.error(
            f"--contact-time {args.contact_time} with --substeps {args.substeps}: compare "
            "physics steps at one contact time, or contact times at one physics step"
        )
    conditions = study.Conditions(steps=args.steps, engine=ENGINE)
    settings = [
        setting(s, contact_time)
        for contact_time in sorted(args.contact_time)
        for s in sorted(args.substeps)
    ]
    rollouts: dict[tuple, float] = {}
    if args.table_from:
        rollouts = study.read_raw(args.table_from, conditions)
    else:
        if args.raw is not None and args.raw.exists():
            rollouts = study.read_raw([args.raw], conditions)
        seeds = list(range(args.first_seed, args.first_seed + args.seeds))
        simulate(conditions, settings, seeds, rollouts, args.raw, args.bodies)
    text = f"{conditions} (MuJoCo {mujoco.__version__})\n\n"
    text += study.table(study.distances(rollouts, settings), settings, label)
    print(text)
    if args.out is not None:
        args.out.write_text(text)


if __name__ == "__main__":
    main()
