"""The parts teachers are built from, one module each: ``environment`` (an encoding and its terrain seeds),
``archive`` (every env admitted), ``population`` (agents and env-agent pairs), ``sources`` (grid, box, region,
mutation), ``criterion``, ``novelty``, ``transfers``, ``open_ended`` (admitting children), ``grid_sampling``,
``progression`` (ladders and ramps), ``level_replay`` and
``level_scores`` (PLR's buffer and scores), ``gaussian_mixture`` (ALP-GMM's fit)."""
