"""Transfers: an env takes another agent only if that agent beats the incumbent by a margin.

Scores are means over several evaluation episodes (``scoring.score_agents``),
and the margin keeps noise from swapping agents back and forth.
"""

from __future__ import annotations

import dataclasses

import numpy as np

TRANSFER_COLUMNS = ("env_id", "incumbent", "incumbent_score", "challenger", "challenger_score", "taken")


@dataclasses.dataclass
class TransferSettings:
    """Every ``transfer_every`` iterations, each env takes the best agent if it beats the incumbent by
    ``transfer_margin``, judged on ``transfer_episodes`` episodes per (agent, env) (0 = ``eval_episodes``)."""

    transfer_every: int = 3
    transfer_margin: float = 2.0
    # At 2 episodes the paired difference of two agents has a std of 7.7, so a margin of 2.0 lets an equal
    # challenger through 40% of the time (docs/curricula.md, transfers); more episodes cost env steps.
    transfer_episodes: int = 0

    def __post_init__(self):
        if self.transfer_every < 1 or self.transfer_margin < 0 or self.transfer_episodes < 0:
            raise ValueError("transfer_every must be at least 1, transfer_margin and transfer_episodes at least 0")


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


def attempt_transfers(school, population, settings: TransferSettings) -> list[dict]:
    """POET's transfer step: every agent of ``population``'s members on every member's env in one batch.

    Returns one record per member (``TRANSFER_COLUMNS``): ``env_id``, its
    ``incumbent`` agent and ``incumbent_score``, the best ``challenger`` and
    ``challenger_score`` (the incumbent itself when no other agent scores
    higher), and ``taken`` (whether the env changed agent).  An env that
    changes agent gets a copy of the winner (its pair keeps its own agent
    name); the archive records each env's best agent and score.
    """
    members = population.members
    agents = [m.agent for m in members]
    envs = [school.archive.env(m.env_id) for m in members]
    table = school.score(agents, envs, purpose="transfer", episodes=settings.transfer_episodes)
    chosen = choose_transfers(table.score, list(range(len(members))), margin=settings.transfer_margin)
    winners = [agents[c].copy() for c in chosen]  # copies first: a winner may itself be replaced
    records = []
    for index, (member, winner, c) in enumerate(zip(members, winners, chosen)):
        best = int(np.argmax(table.score[:, index]))
        records.append({"env_id": member.env_id, "incumbent": agents[index].name,
                        "incumbent_score": float(table.score[index, index]), "challenger": agents[best].name,
                        "challenger_score": float(table.score[best, index]), "taken": int(c != index)})
        school.archive.record_best(member.env_id, agents[c].name, float(table.score[c, index]))
        if c != index:
            member.agent = winner.copy(name=member.agent.name,
                                       origin=f"transfer from {agents[c].name} at iteration {school.iteration}")
    return records


def transfers_due(school, population, settings: TransferSettings) -> list[dict]:
    """``attempt_transfers`` in the iterations it is due (every ``transfer_every``), else no records."""
    if (school.iteration + 1) % settings.transfer_every != 0:
        return []
    return attempt_transfers(school, population, settings)
