"""The LLM layer: one client (litellm), retries, usage and cost, a cache and call log,
the bundled local model, and test doubles. Planners talk to models only through here."""
