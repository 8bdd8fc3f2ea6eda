"""The engine that runs a teacher: the loop (``loop``: lessons, tests, logs, checkpoints, resume), the learner
and services a teacher is given (``school``), rollout scoring (``scoring``), the checkpointed state
(``state``), the held-out tests (``heldout``), the budget (``budget``), the settings (``run_config``) and a
teacher behind a gymnasium env (``gym_wrapper``)."""
