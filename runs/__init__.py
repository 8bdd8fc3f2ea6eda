"""The shipped inputs, installed as the package poet_runs: the grid, the test sets, the configs."""
