"""qplan-tiles: an example plugin for qplan (a sliding-tile puzzle and a greedy planner)."""
