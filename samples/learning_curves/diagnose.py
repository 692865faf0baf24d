"""Why the learned gait falls short: what a trained DualSAC does, and what its critic believes.

Trains DualSAC (``--agent``, a conf/agent name) from scratch on one body for ``--steps`` RL
steps (200-step episodes and 1/1200 s physics, ``SAMPLE_SIM``, as ``learning_curves.py``),
then, under the evaluation protocol (5 rollout seeds training never used), prints for each
network (pi_ind, pi_pop):

- the closed-loop distance: the deterministic policy itself drives the rollout;
- the learned gait (``cpgquad.gaits.learned``: circular mean of its phases over 20 RL steps)
  and that constant gait's distance;
- the phase concentration R per leg over the first 20 closed-loop steps of all 5 rollouts (1:
  one constant gait, 0: phases spread all round the circle), which says whether "the learned
  gait" is something the policy does;

and the classical gaits' distances, and the critic's Q (min of the twin critics of pi_ind) of
each classical gait and the learned gait at the state reached by holding pace for 10 RL steps.
``--body-only`` masks all of e_t for both networks (they see xi only), which makes the policy
one constant gait per body: a probe of whether state feedback is what spreads the phases.

    python samples/learning_curves/diagnose.py --body front_longer --steps 1000 [--body-only]
"""

from __future__ import annotations

import argparse
import dataclasses

import gymnasium as gym
import numpy as np
import torch as th
from learning_curves import _setup
from stable_baselines3.common.monitor import Monitor

from cpgquad.agents import DualSAC, DualSACConfig
from cpgquad.envs import CPG_ENV_ID
from cpgquad.gaits import CLASSICAL_GAITS
from cpgquad.gaits.learned import learned_gait, policy_phases
from cpgquad.gaits.search import score_gait
from cpgquad.observation import MORPHOLOGY_SLICE
from cpgquad.rollouts import CandidateEvaluator, EvaluationProtocol

GAIT_STEPS, STEPS, HOLD = 20, 100, 10


class BodyOnly(DualSACConfig):
    """The agent config, with every e_t entry masked for both networks (``--body-only``)."""

    def learner_kwargs(self, *args) -> dict:
        kwargs = super().learner_kwargs(*args)
        kwargs["policy_kwargs"]["features_extractor_kwargs"]["masked"] = tuple(
            range(MORPHOLOGY_SLICE.start)
        )
        return kwargs


def critic_values(model: DualSAC, agent, env_kwargs: dict, gaits: dict) -> dict[str, float]:
    """min-of-twins Q of each gait at the state after holding pace for :data:`HOLD` steps."""
    env = agent.learner_env(gym.make(CPG_ENV_ID, **env_kwargs))
    obs, _ = env.reset(seed=EvaluationProtocol().seeds[0])
    for _ in range(HOLD):
        obs, *_ = env.step(CLASSICAL_GAITS["pace"])
    env.close()
    state = model.policy.obs_to_tensor(obs)[0]
    values = {}
    with th.no_grad():
        for name, phases in gaits.items():
            # the critic takes SB3's scaled action: phases / (phase_range pi) in [-1, 1]
            scaled = np.asarray(phases, np.float32)[None] / (agent.phase_range * np.pi)
            action = th.as_tensor(scaled)
            values[name] = float(th.min(th.cat(model.critic(state, action), dim=1)))
    return values


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--agent", default="dual_sac")
    parser.add_argument("--body", default="front_longer")
    parser.add_argument("--cpg", default="mg90s")
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--body-only", action="store_true")
    args = parser.parse_args()
    th.set_num_threads(1)
    agent, env_kwargs = _setup(args.agent, args.cpg, args.body)
    env = Monitor(gym.make(CPG_ENV_ID, max_episode_steps=200, **env_kwargs))
    if args.body_only:
        agent = BodyOnly(**dataclasses.asdict(agent))
    model = agent.build(env, seed=args.seed)
    model.learn(agent.learner_steps(args.steps))
    returns = [round(r) for r in env.get_episode_rewards()[-5:]]
    print(f"{args.agent} on {args.body}, {args.steps} RL steps; last episode returns {returns}")

    protocol = EvaluationProtocol(training_seeds=(args.seed,))
    body = env_kwargs["morphology"]
    rollout_kwargs = {k: v for k, v in env_kwargs.items() if k != "morphology"}
    gaits = dict(CLASSICAL_GAITS)
    with CandidateEvaluator(rollout_kwargs, STEPS, 1.0, workers=0) as evaluator:
        for network in ("individual", "population"):
            record: list[np.ndarray] = []
            closed = protocol.evaluate(evaluator, policy_phases(model, network, record), body)
            spread = np.abs(np.exp(1j * np.concatenate(record[:GAIT_STEPS])).mean(axis=0))
            gait = learned_gait(model, evaluator, body, protocol, network, GAIT_STEPS)
            constant = score_gait(evaluator, body, gait, protocol, STEPS)
            gaits[f"learned ({network})"] = gait
            print(f"{network}: closed loop {closed.mean():.3f} +- {closed.sd():.3f} m; learned "
                  f"gait {np.round(gait, 2)} {constant.mean():.3f} +- {constant.sd():.3f} m; "
                  f"phase concentration R {np.round(spread, 2)}")  # fmt: skip
        for name, phases in CLASSICAL_GAITS.items():
            summary = score_gait(evaluator, body, phases, protocol, STEPS)
            print(f"{name}: {summary.mean():.3f} +- {summary.sd():.3f} m")
    values = critic_values(model, agent, env_kwargs, gaits)
    print("critic Q after holding pace:", {k: round(v, 2) for k, v in values.items()})


if __name__ == "__main__":
    main()
