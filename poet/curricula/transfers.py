"""Transfers: an env takes another agent only if that agent beats the incumbent by a margin.

Scores are means over several evaluation episodes (``scoring.score_agents``),
and the margin keeps noise from swapping agents back and forth.
"""

from __future__ import annotations

import numpy as np


def choose_transfers(scores, incumbents, *, margin: float) -> list[int]:
    """New incumbent per env.  ``scores`` (n_agents, n_envs); ``incumbents`` (n_envs,) agent index per env.

    Env j takes the best agent i only if scores[i, j] > scores[incumbents[j], j] + margin.
    """
    scores = np.asarray(scores, dtype=np.float64)
    chosen = []
    for env, incumbent in enumerate(incumbents):
        best = int(np.argmax(scores[:, env]))
        chosen.append(best if scores[best, env] > scores[incumbent, env] + margin else int(incumbent))
    return chosen


def attempt_transfers(run, pool, state) -> list[dict]:
    """POET's transfer step: every agent on every active env in one batch.

    Returns one record per active env: ``env_id``, its ``incumbent`` agent
    and ``incumbent_score``, the best ``challenger`` and ``challenger_score``
    (the incumbent itself when no other agent scores higher), and ``taken``
    (whether the env changed agent).  An env that changes agent gets a copy
    of the winner (its pair keeps its own agent name); the archive records
    each env's best agent and score.  The engine writes the records to
    ``transfers.csv``.
    """
    members = state.population.members
    agents = [m.agent for m in members]
    envs = [state.archive.env(m.env_id) for m in members]
    table = run.score(pool, state, agents, envs, purpose="transfer", episodes=run.config.transfer_episodes)
    chosen = choose_transfers(table.score, list(range(len(members))), margin=run.config.transfer_margin)
    winners = [agents[c].copy() for c in chosen]  # copies first: a winner may itself be replaced
    records = []
    for index, (member, winner, c) in enumerate(zip(members, winners, chosen)):
        best = int(np.argmax(table.score[:, index]))
        records.append({"env_id": member.env_id, "incumbent": agents[index].name,
                        "incumbent_score": float(table.score[index, index]), "challenger": agents[best].name,
                        "challenger_score": float(table.score[best, index]), "taken": int(c != index)})
        state.archive.record_best(member.env_id, agents[c].name, float(table.score[c, index]))
        if c != index:
            member.agent = winner.copy(name=member.agent.name,
                                       origin=f"transfer from {agents[c].name} at iteration {state.iteration}")
    return records
