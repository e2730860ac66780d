"""The analyses that drive the solver: the solve's front door (the mesh chosen, the form picked),
Campbell sweeps and critical speeds with their margins, unbalance response, UCS maps,
sensitivities and tune, the rigid/elastic comparison and the paper's tables."""
