"""Curricula: the thesis's five outer loops (and baselines) built from a few shared parts.

Parts, one module each:

* ``environment``  an encoding plus the fixed terrain seeds its episodes use;
* ``sources``      where envs come from: the hand-made grid, mutation;
* ``criterion``    the minimal criterion (score between two bounds);
* ``novelty``      mean distance to the k nearest archived encodings;
* ``archive``      every env ever admitted, active or retired;
* ``population``   (env, agent) pairs with a capacity;
* ``scoring``      one batch of evaluation episodes, scores per (agent, env);
* ``transfers``    an env takes another agent only if it beats the incumbent by a margin;
* ``grid_sampling`` start agent and destination cell for Algorithms 1 and 2;
* ``budget``       env steps counted by purpose;
* ``engine``       the run directory, checkpoints, resume, the test set.

``docs/curricula.md`` has the table of which parts make each algorithm.
"""
