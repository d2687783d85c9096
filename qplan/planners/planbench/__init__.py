"""PlanBench's plan-generation prompts, plan extraction and VAL feedback, as qplan planners.

PlanBench (Valmeekam et al., NeurIPS 2023 Datasets and Benchmarks) asks a model for a whole plan
in natural language or PDDL, one-shot or zero-shot, reads the plan out of the reply with fixed
rules and judges it with VAL; its LLM-Modulo "back-prompting" loop feeds VAL's first complaint
back until the plan is valid or 15 rounds have passed. The modules here rebuild those rules:

- ``vocab``: how PlanBench names objects, facts and actions in English, per domain;
- ``pddl_text``: the few facts of a PDDL problem file the prompts need (init, goal, objects);
- ``prompts``: the prompt text, byte for byte as PlanBench sent it;
- ``extract``: the reply -> PDDL plan rules (``text_to_pddl``);
- ``feedback``: the messages the back-prompting loop sends after a failed plan;
- ``planner``: the ``planbench`` (one call) and ``backprompt`` (LLM-Modulo) planners.

The fixed paragraphs of the prompts (``texts/``) are PlanBench's own wording (MIT licence,
its repository karthikv792/LLMs-Planning); docs/planbench.md says which file holds which.
"""
