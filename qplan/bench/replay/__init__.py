"""Replays: saved traces run again, and other people's recorded runs run through qplan's planners."""
