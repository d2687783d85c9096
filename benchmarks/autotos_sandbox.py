"""AutoToS: sandboxed calls per second of a model-written successor function against the same
function in-process (trusted code, here only), and the time to replay one 502-instance log.

    PYTHONPATH=. .venv/bin/python benchmarks/autotos_sandbox.py [--log LOG.txt] [--smoke]
"""

from __future__ import annotations

import json
import time
from pathlib import Path

from common import options, record, size

from qplan.planners.autotos_code import prepared
from qplan.sandbox.jail import Sandbox

# A correct Blocksworld successor function as a model writes it (trusted: written for this benchmark).
REPLY = '''```python
def successor_states(state):
    out = []
    def copy(s):
        return {k: (list(v) if isinstance(v, list) else v) for k, v in s.items()}
    if state['arm-empty']:
        for b in state['clear']:
            t = copy(state)
            t['clear'].remove(b)
            t['arm-empty'], t['holding'] = False, b
            if b in state['on-table']:
                t['on-table'].remove(b)
                out.append(t)
                continue
            for top, below in state['on']:
                if top == b:
                    t['on'].remove((top, below))
                    t['clear'].append(below)
                    out.append(t)
    else:
        b = state['holding']
        t = copy(state)
        t['clear'].append(b); t['on-table'].append(b)
        t['arm-empty'], t['holding'] = True, None
        out.append(t)
        for c in state['clear']:
            t = copy(state)
            t['clear'].remove(c); t['clear'].append(b); t['on'].append((b, c))
            t['arm-empty'], t['holding'] = True, None
            out.append(t)
    return out
```'''
STATE = {"clear": ["b", "e"], "on-table": ["d", "e"], "arm-empty": True, "holding": None,
         "on": [("a", "c"), ("b", "a"), ("c", "d")]}
LOG = Path(__file__).resolve().parents[1].parent / "shared/autotos/src/clean_logs/blocks/gpt4-noval_logs/" \
    "script_log_20240802_134849.txt"


def rate(fn, seconds: float | None = None) -> float:
    seconds = seconds if seconds is not None else size(3.0, 0.5)
    calls, started = 0, time.perf_counter()
    while time.perf_counter() - started < seconds:
        fn()
        calls += 1
    return calls / (time.perf_counter() - started)


def main() -> None:
    import argparse

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--log", type=Path, default=LOG, help="the recorded log to replay (not at --smoke)")
    args = options(__doc__, parser)
    code = prepared(REPLY)
    namespace = {"exit_after": lambda _s: (lambda f: f)}
    exec(code, namespace)  # trusted code, in-process only for the comparison
    own = namespace["successor_states"]
    figures = {"in_process_calls_per_s": round(rate(lambda: own(STATE)))}
    with Sandbox() as box:
        box.load("successor", code, "successor")
        figures["sandboxed_calls_per_s"] = round(rate(lambda: box.call("successor", [STATE], 1.0, "list")))
        box.load("goal", "def is_goal(s, g):\n    return all(all(x in s[k] for x in v) for k, v in g.items())\n",
                 "goal")
        never = [{"on": [("z", "y")], "clear": [], "on-table": []}]  # no such block: the whole space is searched
        started = time.perf_counter()
        found = box.search(STATE, [], never)
        seconds = time.perf_counter() - started
        figures["in_sandbox_search"] = {"expansions": found.data["expansions"], "seconds": round(seconds, 3),
                                        "expansions_per_s": round(found.data["expansions"] / seconds)}
    from qplan.sandbox.search import search

    goal = lambda s, g: all(all(x in s[k] for x in v) for k, v in g.items())  # noqa: E731
    started = time.perf_counter()
    done = search(STATE, own, lambda s: goal(s, never[0]))
    seconds = time.perf_counter() - started
    figures["in_process_search"] = {"expansions": done["expansions"], "seconds": round(seconds, 3),
                                    "expansions_per_s": round(done["expansions"] / seconds)}
    figures["slowdown_per_call"] = round(figures["in_process_calls_per_s"] / figures["sandboxed_calls_per_s"], 1)
    record("sandboxed model-written successor calls per second", figures["sandboxed_calls_per_s"], "/s",
           "the same function in-process", baseline=figures["in_process_calls_per_s"])
    record("search over model-written code in the sandbox, expansions per second",
           figures["in_sandbox_search"]["expansions_per_s"], "/s", "the same search in-process",
           baseline=figures["in_process_search"]["expansions_per_s"])
    log = args.log
    if log.is_file() and not size(False, True):
        from qplan.bench.replay.autotos import replay_log

        started = time.perf_counter()
        replayed = replay_log(log)
        figures["replay"] = {"log": log.name, "seconds": round(time.perf_counter() - started, 1),
                             "reproduced": replayed.reproduced, "instances": replayed.instances,
                             "expansions": replayed.expansions, "wmq": replayed.wmq}
        record("AutoToS 502-instance log replay", figures["replay"]["seconds"], "s",
               note=f"{log.name}, reproduced {replayed.reproduced}")
    print(json.dumps(figures, indent=1))


if __name__ == "__main__":
    main()
