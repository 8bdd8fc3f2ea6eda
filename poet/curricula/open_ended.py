"""Open-ended generation, shared by open-ended POET and the open-ended generalist (Algorithms 3 and 5).

Mutate the active envs into children, keep those whose best-agent score
passes the minimal criterion, admit the most novel one.  With several
distinct agents, the best agent on a child is chosen on one set of
evaluation episodes and its criterion score measured on another.
"""

from __future__ import annotations

import numpy as np

from poet.curricula.environment import Environment
from poet.curricula.novelty import novelties


def admit_child(run, pool, state, rng: np.random.Generator, agents: list) -> tuple[Environment | None, int]:
    """Admit at most one child env to the archive; returns (it or None, index of its best agent in ``agents``)."""
    config = run.config
    parents = sorted(set(state.population.env_ids()))
    encodings = [state.archive.env(i).encoding for i in parents]
    first_id = state.archive.next_id()
    children = [Environment.make(first_id + k, encoding, run_seed=run.seed, parent=parents[p], created=state.iteration,
                                 seeds_per_env=config.terrain_seeds_per_env)
                for k, (p, encoding) in enumerate(config.mutation().children(encodings, config.children, rng))]
    table = run.score(pool, state, agents, children, purpose="criterion")
    best_scores, best_agents = table.score.max(axis=0), table.score.argmax(axis=0)
    if len({agent.fingerprint() for agent in agents}) > 1:
        # The largest of many agents' noisy scores overrates the best one (the winner's curse), and by more
        # the more agents there are: choose the best agent on these episodes, score it on fresh ones.
        best_scores = run.score_pairs(pool, state, [agents[int(i)] for i in best_agents], children,
                                      purpose="criterion", fresh=True)
    passing = np.flatnonzero(run.config.criterion().filter(best_scores))
    state.extras["criterion_passed"] = int(len(passing))
    state.extras["criterion_scores"] = [round(float(s), 3) for s in best_scores]
    if len(passing) == 0:
        return None, -1
    novelty = novelties([children[i].encoding for i in passing], state.archive.encodings(), k=config.novelty_k)
    chosen = int(passing[int(np.argmax(novelty))])  # argmax: the first of equals, so ties are deterministic
    child = children[chosen]
    state.archive.add(child, novelty=float(novelty.max()), criterion_score=float(best_scores[chosen]))
    state.archive.record_best(child.id, agents[int(best_agents[chosen])].name, float(best_scores[chosen]))
    return child, int(best_agents[chosen])


def retire_if_unused(state, member) -> None:
    """A member left the population: retire its env unless another member still trains on it."""
    if member is not None and member.env_id not in state.population.env_ids():
        state.archive.retire(member.env_id)
