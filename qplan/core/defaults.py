"""Defaults every command and the library share, defined once."""

DEFAULT_BUDGET = 20  # world-model queries; a run succeeds only with WMQ <= budget
DEFAULT_MAX_STEPS = 20  # decisions of an LLM planner
