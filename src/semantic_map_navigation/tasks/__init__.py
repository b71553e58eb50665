"""Task compiler: PDDL domains, action transition graphs and the state machine that runs them."""
