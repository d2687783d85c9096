"""How PlanBench words a domain in English: object names, facts and actions.

Blocksworld objects are letters read as colours (``a`` is the red block); Logistics objects are
a kind letter and digits (``l1-0`` is ``location_1_0``). A fact or an action is a template with
one ``{}`` per argument; a fact whose template is empty (Logistics' type predicates) is left out
of a description.
"""

from __future__ import annotations

from dataclasses import dataclass

BLOCK_COLOURS = {"a": "red", "b": "blue", "c": "orange", "d": "yellow", "e": "white", "f": "magenta",
                 "g": "black", "h": "cyan", "i": "green", "j": "violet", "k": "silver", "l": "gold"}

LOGISTICS_KINDS = {"p": "package_{}", "t": "truck_{}", "a": "airplane_{}", "l": "location_{}_{}", "c": "city_{}"}


@dataclass(frozen=True)
class Vocabulary:
    domain: str  # "blocksworld" or "logistics"
    facts: dict[str, str]
    actions: dict[str, str]

    def object_name(self, obj: str) -> str:
        """The English name of a PDDL object."""
        obj = obj.lower()
        if self.domain == "blocksworld":
            return f"{BLOCK_COLOURS[obj]} block"
        # PlanBench fills the kind's template with the object's digits one by one, so a
        # template with fewer slots than digits keeps only the first ones (p12 -> package_1).
        digits = [ch for ch in obj if ch.isdigit()]
        return LOGISTICS_KINDS[obj[0]].format(*digits)

    def fact(self, atom: tuple[str, ...]) -> str:
        template = self.facts.get(atom[0].lower())
        if template is None:
            raise KeyError(atom[0])
        return template.format(*(self.object_name(a) for a in atom[1:]))

    def action(self, name: str, args: list[str] | tuple[str, ...]) -> str:
        return self.actions[name.lower()].format(*(self.object_name(a) for a in args))


BLOCKSWORLD = Vocabulary(
    domain="blocksworld",
    facts={"ontable": "the {} is on the table", "clear": "the {} is clear", "handempty": "the hand is empty",
           "holding": "the hand is currently holding {}", "on": "the {} is on top of the {}"},
    actions={"pick-up": "pick up the {}", "put-down": "put down the {}", "stack": "stack the {} on top of the {}",
             "unstack": "unstack the {} from on top of the {}"},
)

LOGISTICS = Vocabulary(
    domain="logistics",
    facts={"airplane": "", "airport": "{} is an airport", "city": "", "location": "", "obj": "", "truck": "",
           "at": "{} is at {}", "in": "{} is in {}", "in-city": "{} is in the city {}"},
    actions={"load-truck": "load {} into {} at {}", "load-airplane": "load {} into {} at {}",
             "unload-truck": "unload {} from {} at {}", "unload-airplane": "unload {} from {} at {}",
             "drive-truck": "drive {} from {} to {} in {}", "fly-airplane": "fly {} from {} to {}"},
)

VOCABULARIES = {"blocksworld": BLOCKSWORLD, "logistics": LOGISTICS}


def vocabulary(domain: str) -> Vocabulary | None:
    """PlanBench's wording for a domain, by the name qplan's world gives it; None when PlanBench
    has no natural-language form of the domain."""
    name = domain.lower()
    for key, vocab in VOCABULARIES.items():
        if key in name:
            return vocab
    return None
