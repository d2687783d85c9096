"""PDDL world model grounded by Fast Downward's translator (SAS+)."""
