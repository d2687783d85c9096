"""The qplan command line: wiring in main.py, one module per command."""
