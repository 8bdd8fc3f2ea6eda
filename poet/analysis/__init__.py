"""Analysis of run and sweep directories, one module per step of a one-way chain (each imports only the ones
before it): ``statistics`` (bootstrap intervals, probability of improvement), ``metrics`` (what the analysis
shows of an episode; the success rule is ``poet.records.scores``'), ``runs`` (finding and reading runs), ``archives`` (a run's terrain archive),
``curves`` (test-set curves over seeds), ``comparisons`` (algorithms at equal env steps) and ``plots``.
It reads run directories and writes none: scoring a run's agents again is ``poet.commands.final_tests``'."""
