"""PlanBench's plan-generation prompts, rebuilt from its rules.

A natural-language prompt is the domain's introduction, then a ``[STATEMENT]`` block per
problem: the initial facts and the goal in English, then either the example's plan between
``[PLAN]`` and ``[PLAN END]`` (one-shot) or, for the problem asked about, an empty ``[PLAN]``
(one-shot) or the question "What is the plan to achieve my goal?" (zero-shot). Facts are
listed in PlanBench's order: sorted by predicate name and then arguments, joined with commas
and a final "and". In Blocksworld every hyphen of a statement becomes a space.

A PDDL prompt is a one-line instruction, the domain file under ``[DOMAIN]``, the example
problem under ``[PROBLEM]`` with its plan between ``[PLAN]`` and ``[PLAN_END]`` (one-shot),
and the problem asked about under ``[QUERY PROBLEM]``; each file is stripped of surrounding
blank lines and followed by one empty line.

The recorded GPT-4 runs of the I/O prompts end with one more newline than the back-prompting
run (``final_newline``). The introductions come in the variants PlanBench used (``INTROS``).
"""

from __future__ import annotations

from functools import cache
from pathlib import Path

from qplan.core.errors import UsageError
from qplan.planners.planbench.feedback import fact_list
from qplan.planners.planbench.pddl_text import ProblemFacts, Schema
from qplan.planners.planbench.vocab import Vocabulary

TEXTS = Path(__file__).parent / "texts"
# Blocksworld's last restriction, which PlanBench's first recorded runs did not have yet.
CLEAR_RULE = "Once you stack a block on top of a second block, the second block is no longer clear.\n"

# domain -> introduction variant -> what it is
INTROS = {
    "blocksworld": {
        "base": "the ten restrictions of PlanBench's recorded one-shot runs",
        "clear_rule": "with the eleventh restriction (a block stacked on is no longer clear), as in "
                      "PlanBench's configuration and its back-prompting run",
        "clear_rule_space": "clear_rule with the space PlanBench's zero-shot runs have after it",
        "state_tracking": "clear_rule and PlanBench's definition of plan correctness (state-tracking prompt)",
    },
    "logistics": {
        "base": "the actions without examples, as in the recorded one-shot run",
        "examples": "every action with a worked example, as in the recorded zero-shot run",
        "config": "base with the trailing spaces four action lines have in PlanBench's configuration",
        "state_tracking": "examples and PlanBench's definition of plan correctness (state-tracking prompt)",
    },
}
INTRO_NAMES = ("auto", "base", "clear_rule", "clear_rule_space", "examples", "config", "state_tracking")
# The action lines of the Logistics introduction that PlanBench's configuration ends with a space.
SPACED_LINES = ("Load a package into a truck.", "Unload a package from a truck.", "Unload a package from an airplane.",
                "Drive a truck from one location to another location.")
# PDDL prompt layouts: "runs" as in PlanBench's recorded GPT-4 runs, "code" as its current code builds them.
LAYOUTS = ("runs", "code")


@cache
def _text(name: str) -> str:
    return (TEXTS / f"{name}.txt").read_text(encoding="utf-8")


def default_intro(domain: str, prompt: str, loop: bool = False) -> str:
    """The introduction PlanBench's recorded runs used for this prompt type."""
    if prompt == "state_tracking":
        return "state_tracking"
    if domain == "blocksworld":
        if loop:
            return "clear_rule"
        return "base" if prompt == "one_shot" else "clear_rule_space"
    return "examples" if prompt == "zero_shot" and not loop else "base"


def intro(domain: str, variant: str) -> str:
    """The introduction text, ending with a newline."""
    if variant not in INTROS.get(domain, {}):
        choices = ", ".join(INTROS.get(domain, {})) or "none"
        raise UsageError(f"PlanBench has no {variant!r} introduction for {domain} (choose from {choices})")
    if variant == "state_tracking":
        return intro(domain, "clear_rule" if domain == "blocksworld" else "examples") + "\n" + _text("correctness")
    if domain == "logistics":
        if variant == "config":
            return "".join(line + " \n" if line in SPACED_LINES else line + "\n"
                           for line in _text("logistics").split("\n")[:-1])
        return _text("logistics_examples" if variant == "examples" else "logistics")
    full = _text("blocksworld")
    if variant == "base":
        return full.removesuffix(CLEAR_RULE)
    if variant == "clear_rule_space":
        return full[:-1] + " \n"
    return full


def sort_key(atom: tuple[str, ...]) -> str:
    return atom[0] + " " + " ".join(atom[1:])


def describe(atoms: list[tuple[str, ...]], vocab: Vocabulary) -> str:
    """Facts in English, PlanBench's way: sorted, comma-separated, the last after "and".

    Facts worded as nothing (type predicates) are dropped only when there are several facts,
    as PlanBench does; with one fact left after dropping, it still gets its " and".
    """
    phrases = [vocab.fact(a) for a in sorted(atoms, key=sort_key)]
    if len(phrases) > 1:
        phrases = [p for p in phrases if p]
        return ", ".join(phrases[:-1]) + f" and {phrases[-1]}"
    return phrases[0] if phrases else ""


def plan_lines(plan: list[tuple[str, tuple[str, ...]]], vocab: Vocabulary) -> str:
    """The example's plan as the prompt shows it: one English action a line, then ``[PLAN END]``."""
    return "\n" + "".join(vocab.action(name, args) + "\n" for name, args in plan) + "[PLAN END]\n"


def statement(problem: ProblemFacts, vocab: Vocabulary, plan: str | None = None, ask: bool = False) -> str:
    """One ``[STATEMENT]`` block; ``plan`` is the example's plan text (``plan_lines``), None for
    the problem asked about; ``ask`` puts the zero-shot question instead of ``[PLAN]``."""
    init = describe(problem.init, vocab)
    goal = describe(problem.goal, vocab)
    text = f"\n[STATEMENT]\nAs initial conditions I have that, {init.strip()}.\nMy goal is to have that {goal}."
    if ask:
        text += "\n\nWhat is the plan to achieve my goal? Just give the actions in the plan."
    else:
        text += f"\n\nMy plan is as follows:\n\n[PLAN]{plan or ''}"
    if vocab.domain == "blocksworld":
        text = text.replace("-", " ").replace("ontable", "on the table")
    return text


def nl_prompt(intro_text: str, problem: ProblemFacts, vocab: Vocabulary,
              example: tuple[ProblemFacts, list[tuple[str, tuple[str, ...]]]] | None,
              final_newline: bool) -> str:
    """A natural-language prompt: one-shot with ``example`` (its facts and plan), else zero-shot."""
    text = intro_text
    if example is not None:
        facts, plan = example
        text += statement(facts, vocab, plan_lines(plan, vocab))
        text += statement(problem, vocab)
    else:
        text += statement(problem, vocab, ask=True)
    return text + ("\n" if final_newline else "")


def tracked_plan(init: list[tuple[str, ...]], plan: list[tuple[str, tuple[str, ...]]],
                 schemas: dict[str, Schema], vocab: Vocabulary) -> str:
    """The example's plan with the state tracked, PlanBench's state-tracking way: per step the
    current state, the action, why it applies (its preconditions) and the resulting state, then
    the final state and the verdict. States are worded as in PlanBench's feedback (sorted by
    ``name_arg`` spelling)."""
    state = frozenset(init)
    text = ""
    for number, (name, args) in enumerate(plan, start=1):
        pre, add, delete = schemas[name].ground(tuple(args))
        text += f"\n{number}. Current State: {fact_list(list(state), vocab)}\n"
        state = (state - delete) | add
        text += f"   Action: {vocab.action(name, args)}\n"
        text += (f"   Reason: The above action is applicable in the current state because its preconditions; "
                 f"{fact_list(list(pre), vocab)}, are satisfied in the current state.\n")
        text += f"   Resulting State: {fact_list(list(state), vocab)}\n"
    text += f"\nFinal State: {fact_list(list(state), vocab)}\n"
    return text + "The goal conditions are satisfied in the final state. Hence, the above plan is valid.\n[PLAN END]\n"


def tracked_statement(problem: ProblemFacts, vocab: Vocabulary, plan_text: str | None) -> str:
    """A ``[STATEMENT]`` of PlanBench's state-tracking prompt (no full stop after the initial
    facts, no blank line before "My plan"; ``plan_text`` from ``tracked_plan`` for the example)."""
    init = fact_list(problem.init, vocab)
    goal = fact_list(problem.goal, vocab)
    return (f"\n[STATEMENT]\nAs initial conditions I have that, {init.strip()}\nMy goal is to have that {goal}.\n"
            f"My plan is as follows:\n\n[PLAN]{plan_text or ''}")


def tracked_prompt(intro_text: str, problem: ProblemFacts, vocab: Vocabulary, example: ProblemFacts,
                   plan: list[tuple[str, tuple[str, ...]]], schemas: dict[str, Schema], final_newline: bool) -> str:
    text = intro_text + tracked_statement(example, vocab, tracked_plan(example.init, plan, schemas, vocab))
    text += tracked_statement(problem, vocab, None)
    return text + ("\n" if final_newline else "")


def pddl_instruction(one_shot: bool, layout: str = "runs") -> str:
    """The first line of a PDDL prompt."""
    if one_shot:
        return _text("pddl_one_shot")
    return _text("pddl_zero_shot_code" if layout == "code" else "pddl_zero_shot")


def pddl_prompt(domain_text: str, problem_text: str, example: tuple[str, list[str]] | None,
                final_newline: bool, layout: str = "runs") -> str:
    """A PDDL prompt: one-shot with ``example`` (its problem file text and plan lines).

    ``layout="code"`` is what PlanBench's current code sends: the example's plan as Fast
    Downward's plan file, its cost line included; zero-shot, a longer instruction, the problem
    cut to its ``(define`` form with its last character replaced by a closing line, and an empty
    ``[PLAN]`` at the end.
    """
    text = pddl_instruction(example is not None, layout)
    text += "[DOMAIN]\n" + domain_text.strip() + "\n\n"
    if example is not None:
        example_text, plan = example
        lines = list(plan) + ([f"; cost = {len(plan)} (unit cost)"] if layout == "code" else [])
        text += "[PROBLEM]\n" + example_text.strip() + "\n\n"
        text += "[PLAN]\n" + "\n".join(lines).strip() + "\n[PLAN_END]\n\n"
        text += "[QUERY PROBLEM]\n" + problem_text.strip() + "\n\n"
    elif layout == "code":
        cut = "(define" + problem_text.split("(define", 1)[1][:-1].strip() + "\n)"
        text += "[QUERY PROBLEM]\n" + cut.strip() + "\n\n[PLAN]"
    else:
        text += "[QUERY PROBLEM]\n" + problem_text.strip() + "\n\n"
    return text + ("\n" if final_newline else "")
