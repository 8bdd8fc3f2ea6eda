"""Curricula: the thesis's five outer loops (and baselines), teachers built from a few shared parts.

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
* ``teacher``      the interface every curriculum implements (start, ask, tell, agents);
* ``school``       what a teacher may use, and the ARS learner that runs its lessons;
* ``stepping``     how one agent trains on an env list (sequential or batched);
* ``state``        a teacher's typed state to and from the checkpoint;
* ``run_config``   the engine's settings, each teacher's section, the budgets;
* ``heldout``      the test sets;
* ``engine``       the loop: lessons, tests, logs, checkpoints, resume;
* ``algorithms``   the registry of teachers;
* ``gym_wrapper``  a teacher behind a gymnasium env, for other learners.

``docs/curricula.md`` has the table of which parts make each algorithm.
"""
