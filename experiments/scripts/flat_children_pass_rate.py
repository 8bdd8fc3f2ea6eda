"""How often a child of flat ground passes the minimal criterion, by mutation scale.

The shipped policy scores ``CHILDREN`` children of flat ground per scale
(``eval_episodes`` fixed evaluation episodes each, as the criterion does) in
one process; prints one JSON line per scale: the share in [mc_lower,
mc_upper], the mean score and the mean of the children's largest entry.
Usage: python experiments/scripts/flat_children_pass_rate.py [SCALE ...]
"""

import json
import sys
import tempfile

import numpy as np

from poet.curricula import PURPOSES, CurriculumRun, Environment, Mutation, score_agents, teacher
from poet.learner.workers import LocalPool

CHILDREN = 24


def main(scales):
    with tempfile.TemporaryDirectory() as folder:
        run = CurriculumRun(teacher("open-generalist"), folder, budget="quick", seed=0)
    config, criterion, pool = run.config, run.settings.criterion(), LocalPool()
    agent = run.school(pool, None, None).init_agent("pretrained")
    for scale in scales:
        mutation = Mutation(run.settings.mutation_probability, scale)
        children = [encoding for _, encoding in mutation.children([(0.0,) * 8], CHILDREN, np.random.default_rng(0))]
        envs = [Environment.make(1 + k, e, run_seed=0) for k, e in enumerate(children)]
        table = score_agents(pool, [agent], envs, episodes=config.eval_episodes, run_seed=0,
                             purpose=PURPOSES.index("criterion"), settings=config.evaluation_settings(),
                             shaping=config.shaping())
        scores = table.score[0]
        print(json.dumps({"scale": scale, "children": CHILDREN, "pass_share": round(float(criterion.filter(scores).mean()), 3),
                          "below_lower": int((scores < criterion.lower).sum()),
                          "mean_score": round(float(scores.mean()), 2), "min_score": round(float(scores.min()), 2),
                          "mean_largest_entry": round(float(np.max(children, axis=1).mean()), 3)}), flush=True)
    pool.close()


if __name__ == "__main__":
    main([float(s) for s in sys.argv[1:]] or [0.15, 0.3, 0.5])
