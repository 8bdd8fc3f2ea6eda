"""What a run writes and reads, below the learner and everything above it: settings from JSON (``config``),
the run directory's files and atomic checkpoints (``rundir``), its TensorBoard event files (``run_events``),
its charged env steps by purpose (``budget``) and what its test episodes score (``scores``)."""
