"""Open-ended generation, shared by open-ended POET and the open-ended generalist (Algorithms 3 and 5).

Mutate the active envs into children, keep those whose best-agent score
passes the minimal criterion, admit the most novel one.  With several
distinct agents, the best agent on a child is chosen on one set of
evaluation episodes and its criterion score measured on another.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from poet.curricula.parts.criterion import MinimalCriterion
from poet.curricula.parts.environment import Environment
from poet.curricula.parts.novelty import novelties
from poet.curricula.parts.sources import MutationSettings


@dataclasses.dataclass
class OpenEndedSettings(MutationSettings):
    """``population`` envs (or pairs) at once; ``children`` mutated per iteration (``mutation()``); the minimal
    criterion's bounds (``MinimalCriterion``); novelty against the ``novelty_k`` nearest archived envs."""

    population: int = 8
    children: int = 8
    mc_lower: float = 15.0
    mc_upper: float = 35.0
    novelty_k: int = 5

    def __post_init__(self):
        if self.population < 1 or self.children < 1 or self.novelty_k < 1:
            raise ValueError("population, children and novelty_k must be at least 1")
        self.criterion()
        super().__post_init__()

    def criterion(self) -> MinimalCriterion:
        return MinimalCriterion(self.mc_lower, self.mc_upper)


@dataclasses.dataclass
class Admission:
    """What the last admission attempt saw: how many children passed, and every child's criterion score."""

    passed: int = 0
    scores: list[float] = dataclasses.field(default_factory=list)


def admit_child(school, rng: np.random.Generator, agents: list, parents: list[int],
                settings: OpenEndedSettings) -> tuple[Environment | None, int, Admission]:
    """Admit at most one child of the envs ``parents`` (ids) to the archive.

    Returns (the child or None, index of its best agent in ``agents`` or -1, what the attempt saw).
    """
    archive = school.archive
    parents = sorted(set(parents))
    encodings = [archive.env(i).encoding for i in parents]
    children = [school.make_env(encoding, parent=parents[p])
                for p, encoding in settings.mutation().children(encodings, settings.children, rng)]
    table = school.score(agents, children, purpose="criterion")
    best_scores, best_agents = table.score.max(axis=0), table.score.argmax(axis=0)
    if len({agent.fingerprint() for agent in agents}) > 1:
        # The largest of many agents' noisy scores overrates the best one (the winner's curse), and by more
        # the more agents there are: choose the best agent on these episodes, score it on fresh ones.
        best_scores = school.score_pairs([agents[int(i)] for i in best_agents], children, purpose="criterion",
                                         fresh=True)
    passing = np.flatnonzero(settings.criterion().filter(best_scores))
    seen = Admission(int(len(passing)), [round(float(s), 3) for s in best_scores])
    if len(passing) == 0:
        for rejected in children:
            archive.release(rejected.id)
        return None, -1, seen
    novelty = novelties([children[i].encoding for i in passing], archive.encodings(), k=settings.novelty_k)
    chosen = int(passing[int(np.argmax(novelty))])  # argmax: the first of equals, so ties are deterministic
    child = children[chosen]
    for rejected in children:
        if rejected is not child:
            archive.release(rejected.id)
    archive.add(child, novelty=float(novelty.max()), criterion_score=float(best_scores[chosen]))
    archive.record_best(child.id, agents[int(best_agents[chosen])].name, float(best_scores[chosen]))
    return child, int(best_agents[chosen]), seen


def retire_if_unused(archive, population, member) -> None:
    """A member left the population: retire its env unless another member still trains on it."""
    if member is not None and member.env_id not in population.env_ids():
        archive.retire(member.env_id)
