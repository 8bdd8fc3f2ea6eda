"""Tests through the command line and between processes: poet in subprocesses, tiny runs, sweeps, Ray."""
