"""The cooking world: a simulator with Robotouille's mechanics, used directly as the world model."""
