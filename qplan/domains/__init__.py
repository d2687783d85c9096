"""World models (PDDL via pddlgym, ...), text rendering and seeded problem generators."""
