"""Running code a model wrote, away from qplan: a bubblewrap jail with seccomp and limits (jail.py),
a stdlib-only worker inside it (worker.py), plain data across the boundary (codec.py)."""
