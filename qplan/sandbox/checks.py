"""AutoToS's checks of one transition, run next to the model's code in the checked search.

Each check takes the parent and the successor a model's function produced and returns None
when the successor passes, or the name of the rule it breaks; qplan's side turns the name
into AutoToS's message (qplan.planners.autotos_domains). Stdlib only: the worker loads it.

A malformed successor (no 'holding' key, stones as lists) makes the check itself raise, and
AutoToS's feedback then names the line of its own check that failed. So each check is
compiled from source text that has AutoToS's statements at AutoToS's lines
(blocksworld/blocksworld_experiments.py from line 123, sokoban/sokoban_experiment.py from
line 42), under a file name that qplan.sandbox.search.frame_text reports as "<string>".
"""

from __future__ import annotations

import linecache
from collections.abc import Callable

_BLOCKSWORLD = """def validate_transition_complex(parent, state):







        arm_empty = state['arm-empty']
        holding_block = state['holding']





        if holding_block:
            if arm_empty:
                return "arm"


        elif not arm_empty:
            return "no_arm"


        if len(state.get('clear')) != len(state.get('on-table')):
            return "towers"
        return None
"""

_SOKOBAN = """def validate_transition_complex(s, t):

        locations = set(t['at-stone'])
        if len(locations) < len(t['at-stone']):
            return "two_stones"



        if t['at-player'] in locations:
            return "stone_player"
        return None
"""


def _compiled(file: str, first_line: int, source: str) -> Callable[[object, object], str | None]:
    text = "\n" * (first_line - 1) + source
    namespace: dict = {}
    exec(compile(text, file, "exec"), namespace)
    linecache.cache[file] = (len(text), None, text.splitlines(True), file)
    return namespace["validate_transition_complex"]


blocksworld = _compiled("<autotos-blocksworld>", 123, _BLOCKSWORLD)
sokoban = _compiled("<autotos-sokoban>", 42, _SOKOBAN)

CHECKS = {"blocksworld": blocksworld, "sokoban": sokoban}
