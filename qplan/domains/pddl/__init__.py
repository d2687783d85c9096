"""PDDL: reading STRIPS(+typing) files, grounding, and the pddlgym-backed world model."""
