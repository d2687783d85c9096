"""qplan: query-efficient planning with language models."""

__version__ = "0.1.0"
