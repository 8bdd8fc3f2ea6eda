"""Analysis of run and sweep directories, one module per step of a one-way chain (each imports only the ones
before it): ``statistics`` (bootstrap intervals, probability of improvement), ``metrics`` (what an episode
scores, the one success rule), ``runs`` (finding and reading runs), ``archives`` (a run's terrain archive),
``curves`` (test-set curves over seeds), ``final_tests`` (agents at their budget on many episodes),
``comparisons`` (algorithms at equal env steps) and ``plots``.  Nothing here writes to a run directory but
``final_tests``, which adds its own file."""
