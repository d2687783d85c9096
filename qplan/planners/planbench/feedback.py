"""The messages PlanBench's back-prompting loop sends after a failed plan.

PlanBench runs VAL on the extracted plan and words VAL's repair advice: for the first action
whose preconditions do not hold, the step (1-based), the action in English and its unmet
preconditions; for a plan that runs but misses the goal, the unmet goal facts. Facts are
listed sorted by their ``name_arg_arg`` spelling and joined with commas and a final "and".

The wording keeps PlanBench's spacing: "The above plan is invalid." is followed by a space
before "The following action ... has unmet preconditions" and before either goal sentence,
but not before "The following action ... has an unmet precondition" (one fact).
"""

from __future__ import annotations

import re

from qplan.planners.planbench.vocab import Vocabulary

INVALID = "The above plan is invalid."
_ATOM = re.compile(r"^\s*([A-Za-z][\w\-]*)\s*(?:\(([^()]*)\))?\s*$")


def fact_list(atoms: list[tuple[str, ...]], vocab: Vocabulary) -> str:
    """Facts in English, PlanBench's feedback way: sorted, comma-separated, the last after "and".

    A fact PlanBench has no wording for is skipped; one worded as nothing (a Logistics type
    predicate) still takes its place in the list, as in PlanBench's messages.
    """
    ordered = sorted(atoms, key=lambda a: "_".join(a))
    phrases = [vocab.fact(a) for a in ordered if a[0].lower() in vocab.facts]
    if len(phrases) > 1:
        return ", ".join(phrases[:-1]) + f" and {phrases[-1]}"
    return phrases[0] if phrases else ""


def precondition_message(step: int, action: tuple[str, tuple[str, ...]], unmet: list[tuple[str, ...]],
                         vocab: Vocabulary) -> str:
    """Feedback for a plan whose action at ``step`` (1-based) has ``unmet`` preconditions."""
    name, args = action
    if len(unmet) > 1:
        text = f"{INVALID} The following action at step {step} has unmet preconditions:\n"
    else:
        text = f"{INVALID}The following action at step {step} has an unmet precondition:\n"
    text += vocab.action(name, args) + "\n"
    text += "The unmet preconditions are:\n" if len(unmet) > 1 else "The unmet precondition is:\n"
    return text + fact_list(unmet, vocab)


def goal_message(unmet: list[tuple[str, ...]], vocab: Vocabulary) -> str:
    """Feedback for a plan that runs to its end without reaching the goal."""
    lead = " These are the unmet goal conditions:\n" if len(unmet) > 1 else " This is the unmet goal condition:\n"
    return INVALID + lead + fact_list(unmet, vocab)


def read_atoms(text: str) -> list[tuple[str, ...]]:
    """Atoms written the way qplan's worlds write facts (``on(a,b)``, ``handempty``), comma-separated."""
    atoms = []
    for piece in re.findall(r"[A-Za-z][\w\-]*(?:\([^()]*\))?", text):
        match = _ATOM.match(piece)
        if match:
            args = [a.strip() for a in (match.group(2) or "").split(",") if a.strip()]
            atoms.append((match.group(1).lower(), *(a.lower() for a in args)))
    return atoms


def unmet_preconditions(reason: str | None) -> list[tuple[str, ...]] | None:
    """The unmet preconditions in an oracle's refusal ("... is not applicable: it requires X, Y");
    None when the refusal is of another kind (an unknown object, a wrong arity)."""
    if not reason or "it requires " not in reason:
        return None
    return read_atoms(reason.split("it requires ", 1)[1])
