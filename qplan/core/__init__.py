"""Records, errors, the world-model protocol and the budgeted oracle."""
