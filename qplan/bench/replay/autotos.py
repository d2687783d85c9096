"""Replaying a recorded AutoToS run (IBM/AutoToS's clean logs) and comparing it with qplan's.

A log holds every prompt (``AutoToS prompt:``), every reply (``Model response:``) and the
status lines AutoToS wrote (``System message:``), ending with the outcome or the stop. The
replay sends the recorded replies, in order, through qplan's own AutoToS loop: qplan cuts the
code out, runs it in the sandbox, runs AutoToS's unit tests with the true answers asked of
qplan's Blocksworld world through budgeted oracles, searches every instance and checks each
plan in the world. Then it compares every feedback prompt and status line, and the outcome.

The unit-test states and goals, the instances and their optimal lengths are AutoToS's own
files, read from ``../shared/autotos/src`` (or the tree the log sits in) at run time.
"""

from __future__ import annotations

import csv
import difflib
import itertools
import json
import math
import re
import tempfile
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path

from qplan.core.errors import InputFileError, QplanError, UsageError
from qplan.core.oracle import BudgetedOracle
from qplan.domains.load import load_problem
from qplan.planners import autotos_text as say
from qplan.planners.autotos_domains import (
    blocks_facts,
    blocks_plan,
    blocks_state,
    fix_blocks,
)
from qplan.planners.autotos_loop import (
    CALL_LIMIT_S,
    AutoToS,
    CompletenessCase,
    EvalCase,
    GoalCase,
    Judged,
    SearchCase,
    Suite,
    checked_list,
    checked_time_scale,
)
from qplan.sandbox.jail import Limits, Sandbox

MARKERS = ("AutoToS prompt:", "Model response:", "System message:")
_SYSTEM_LINE = re.compile(
    r"^(Goal Soundness Test Passed|Goal Iteration \d+ - Goal Soundness Test|Soundness test|Completeness test|"
    r"Successor States Soundness Test Passed|Successor Completeness Test Passed|Successor Iteration \d+.*|"
    r"Maximum .*Process stopped\.|Evaluating the final outcome|(Total )?Success: \d+, failure: \d+.*|"
    r"Failed to validate the plan for problem .*|Plan not optimal: .*|File: .*)$")


def looks_like_autotos_log(path: Path) -> bool:
    """A text file that starts like an AutoToS log (the detector ``qplan replay`` asks)."""
    if path.suffix != ".txt" or not path.is_file():
        return False
    try:
        head = path.read_text(errors="replace")[:200]
    except OSError:
        return False
    return "AutoToS prompt:" in head


@dataclass
class Log:
    path: Path
    domain: str  # "blocks" or "sokoban"
    complex_validation: bool
    replies: list[str]
    prompts: list[str]  # every logged prompt, the two first ones included
    system: list[str]  # every status line, in order
    events: list[tuple[str, str]]  # (prompt|system, text) in order, replies left out
    prompts_before: list[int] = field(default_factory=list)  # for each reply, how many prompts precede it


def read_log(path: Path) -> Log:
    try:
        text = path.read_text()
    except OSError as exc:
        raise InputFileError(f"cannot read {path}: {exc}") from exc
    sections: list[tuple[str, list[str]]] = []
    for line in text.split("\n"):
        if line in MARKERS:
            sections.append((line, []))
        elif sections:
            sections[-1][1].append(line)
    if not sections:
        raise InputFileError(f"{path} is not an AutoToS log (no 'AutoToS prompt:' line)")
    replies, prompts, system, events, before = [], [], [], [], []
    for marker, lines in sections:
        if marker == "Model response:":
            trailing = []
            while lines and (not lines[-1].strip() or _SYSTEM_LINE.match(lines[-1])):
                if lines[-1].strip():
                    trailing.insert(0, lines[-1])
                lines = lines[:-1]
            replies.append("\n".join(lines))
            before.append(len(prompts))
            for line in trailing:
                system.append(line)
                events.append(("system", line))
        elif marker == "AutoToS prompt:":
            body = "\n".join(lines)  # the logger's own newline ends the last line
            prompts.append(body)
            events.append(("prompt", body))
        else:
            for line in lines:
                if line.strip():
                    system.append(line)
                    events.append(("system", line))
    first = prompts[0] if prompts else ""
    domain = "sokoban" if "Sokoban" in first else "blocks" if "blocks" in first else ""
    if not domain:
        raise UsageError(f"{path}: cannot tell the domain from the first prompt (Blocksworld or Sokoban)")
    folder = path.parent.name
    if folder.endswith("-val_logs"):
        complex_validation = True
    elif folder.endswith("-noval_logs"):
        complex_validation = False
    else:
        raise UsageError(f"{path}: the folder must be named <model>-val_logs or <model>-noval_logs "
                         "(it says whether the run used AutoToS's complex validation)")
    return Log(path=path, domain=domain, complex_validation=complex_validation, replies=replies,
               prompts=prompts, system=system, events=events, prompts_before=before)


def reference_tree(log: Path) -> Path:
    """AutoToS's source tree with the unit tests: above the log, else ../shared beside the repo."""
    for folder in log.resolve().parents:
        if (folder / "blocksworld" / "blocks_successors.jsonl").is_file():
            return folder
    here = Path(__file__).resolve().parents[3]
    for base in (Path.cwd(), here):
        candidate = base.parent / "shared" / "autotos" / "src"
        if (candidate / "blocksworld" / "blocks_successors.jsonl").is_file():
            return candidate
    raise InputFileError("AutoToS's unit tests were not found (looked above the log and in ../shared/autotos/src)")


# -- reading AutoToS's instances in file order --------------------------------------------
def _section(text: str, start: str, end: str | None) -> str:
    first = text.find(start) + len(start)
    return text[first:text.find(end, first)].strip() if end else text[first:].strip()


def blocks_problem(path: Path) -> tuple[dict, dict]:
    """Init and goal dictionaries with facts in the order the file lists them (the order the
    model's code sees, which decides the order of its successors)."""
    text = path.read_text()
    goal_text = _section(text, "(:goal", None)[:-1].strip()
    if goal_text.startswith("(and"):
        goal_text = goal_text[4:-1].strip()

    def facts(section: str) -> list[str]:
        return [f"({line.strip().strip('()')})" for line in section.splitlines() if line.strip().strip("()")]

    init = blocks_state(facts(_section(text, "(:init", "(:goal")))
    goal = blocks_state(facts(goal_text))
    del goal["arm-empty"], goal["holding"]
    return init, goal


# -- the true world ------------------------------------------------------------------------
class BlocksWorlds:
    """Qplan's Blocksworld world for any dictionary state: one budgeted oracle per question
    set, their WMQ added up."""

    def __init__(self, domain: Path, scratch: Path):
        self.domain = domain
        self.scratch = scratch
        self.oracles: list[BudgetedOracle] = []
        self._count = 0
        self.plan_wmq: dict[str, int] = {}  # instance file name -> WMQ of its plan's check

    @property
    def wmq(self) -> int:
        return sum(o.wmq for o in self.oracles)

    def _oracle(self, state: dict, goal: dict | None) -> BudgetedOracle:
        blocks = sorted({b for b in state["clear"] + state["on-table"] for b in [b]}
                        | {b for pair in state["on"] for b in pair}
                        | ({state["holding"]} if state.get("holding") else set()))
        goal_facts = blocks_facts(goal) if goal else blocks_facts(state)[:1]
        text = (f"(define (problem q{self._count}) (:domain blocksworld-4ops) (:objects {' '.join(blocks)})\n"
                f"(:init {' '.join(blocks_facts(state))})\n(:goal (and {' '.join(goal_facts)})))\n")
        self._count += 1
        path = self.scratch / f"q{self._count}.pddl"
        path.write_text(text)
        oracle = BudgetedOracle(load_problem(path, self.domain).world, budget=None)
        self.oracles.append(oracle)
        return oracle

    def successors(self, state: dict) -> list[dict]:
        oracle = self._oracle(state, None)
        start = oracle.initial_state
        out = []
        for action in sorted(oracle.valid_actions(start)):
            answer = oracle.query(start, action)
            out.append(blocks_state(oracle.view.state_facts(answer.next_state)))
        return out

    def is_goal(self, state: dict, goal: dict) -> bool:
        oracle = self._oracle(state, goal)
        return oracle.check_goal(oracle.initial_state)

    def plan_reaches_goal(self, problem: Path, actions: list[str]) -> bool:
        oracle = BudgetedOracle(load_problem(problem, self.domain).world, budget=None)
        self.oracles.append(oracle)
        rollout = oracle.rollout(actions)
        reached = rollout.failed_index is None and oracle.check_goal(rollout.final_state)
        self.plan_wmq[problem.name] = self.plan_wmq.get(problem.name, 0) + oracle.wmq
        return reached


class BlocksSuite(Suite):
    """AutoToS's Blocksworld unit tests, with every true answer asked of qplan's world."""

    successor_prompt = say.BLOCKSWORLD_SUCCESSOR
    goal_prompt = say.BLOCKSWORLD_GOAL
    search_timeout_s = 2.0
    check_name = "blocksworld"

    def __init__(self, tree: Path, worlds: BlocksWorlds, instances: Path | None = None):
        self.tree = tree / "blocksworld"
        self.instances = instances
        self.worlds = worlds
        self.disagreements: list[str] = []

    def _json(self, name: str) -> list:
        return json.loads((self.tree / name).read_text())

    def _instance(self, relative: str) -> Path:
        relative = relative.strip()
        if self.instances is not None:
            return self.instances / Path(relative).name
        return self.tree / relative

    def _rows(self, name: str) -> list[tuple[str, int]]:
        with open(self.tree / name, newline="") as handle:
            return [(row[0], int(row[1])) for row in csv.reader(handle) if row]

    def goal_cases(self):
        for name, expected in (("blocks_goals.jsonl", True), ("blocks_non_goals.jsonl", False)):
            for line in self._json(name):
                state, goal = fix_blocks(line["state"]), fix_blocks(line["goal"])
                yield GoalCase(state=state, args=[goal], label=self._label(state, goal, expected),
                               wrap=lambda feedback, rest: feedback + f"Goal: {rest[0]}\n")

    def _label(self, state: dict, goal: dict, expected: bool):
        def ask() -> bool:
            truth = self.worlds.is_goal(state, goal)
            if truth != expected:
                self.disagreements.append(f"the world says goal={truth} for a state AutoToS lists as "
                                          f"{'a goal' if expected else 'not a goal'}: {state} / {goal}")
            return truth
        return ask

    def soundness_cases(self):
        for relative, _cost in self._rows("unittests.csv"):
            init, goal = blocks_problem(self._instance(relative))
            yield SearchCase(start=init, successor_args=[], goal_args=[goal])

    def completeness_cases(self):
        for line in self._json("blocks_successors.jsonl"):
            state = fix_blocks(line["state"])
            listed = [fix_blocks(s) for s in line["successors"]]
            yield CompletenessCase(state=state, args=[], truth=self._truth(state, listed))

    def _truth(self, state: dict, listed: list[dict]):
        def ask() -> list[dict]:
            world = self.worlds.successors(state)
            return checked_list(state, world, listed, self.disagreements)
        return ask

    def eval_cases(self):
        for relative, cost in self._rows("solutions.csv"):
            path = self._instance(relative)
            init, goal = blocks_problem(path)
            yield EvalCase(name=relative.strip(), start=init, successor_args=[], goal_args=[goal], optimal=cost)

    def judge(self, case: EvalCase, path: list | None) -> Judged:
        if path is None:
            return Judged(False)
        plan = blocks_plan(path)
        if None in plan:
            return Judged(False)
        if not self.worlds.plan_reaches_goal(self._instance(case.name), plan):
            return Judged(False, [f"Failed to validate the plan for problem {case.name}", str(plan)], plan)
        if case.optimal == len(path) - 1:
            return Judged(True, plan=plan)
        return Judged(False, [f"Plan not optimal: {len(path) - 1}, optimal cost: {case.optimal}", str(plan)], plan)


# -- the replay ----------------------------------------------------------------------------
@dataclass
class Replayed:
    log: Log
    events: list[tuple[str, str]]
    stop: str | None
    success: int
    failure: int
    expansions: int
    generated: int
    wmq: int
    llm_calls: int
    replies_left: int
    differences: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    prompt_words: int = 0
    reply_words: int = 0
    instances: int = 0
    identity: str = "sorted"
    timed_out: int = 0
    time_scale: float = 1.0
    instance_limit_s: float | None = None  # the evaluation's limit per instance, time scale applied
    # Per searched instance: name (file stem), success, expansions, generated, timed out, and the
    # WMQ of its plan's check.
    per_instance: list[dict] = field(default_factory=list)
    tests_wmq: int | None = None  # the unit tests' share of ``wmq`` (None: built by hand, not replayed)
    requests: list[list[dict]] = field(default_factory=list)  # the messages each model call sent

    @property
    def reproduced(self) -> bool:
        return not self.differences

    def summary(self) -> dict:
        return {"log": str(self.log.path), "domain": self.log.domain, "complex_validation": self.log.complex_validation,
                "reproduced": self.reproduced, "stop": self.stop, "success": self.success, "failure": self.failure,
                "expansions": self.expansions, "generated": self.generated, "wmq": self.wmq,
                "llm_calls": self.llm_calls, "instances": self.instances, "prompt_words": self.prompt_words,
                "reply_words": self.reply_words, "state_identity": self.identity, "timed_out": self.timed_out,
                "time_scale": self.time_scale,
                "differences": len(self.differences)}


class OutOfReplies(QplanError):
    """qplan asked for more replies than the log holds."""


def _words(text: str) -> int:
    return len(text.split())


def tos_from_log(path: str | Path, problems: str | Path | None = None, sandbox: Sandbox | None = None,
                 time_scale: float = 1.0) -> Replayed:
    """Thought of Search on a recorded run: its first successor and goal replies, no tests,
    then the search on every instance (nothing recorded to compare with: figures only)."""
    checked_time_scale(time_scale)
    log = read_log(Path(path))
    own = sandbox is None
    box = sandbox or _sandbox(time_scale)
    try:
        return _replay_once(log, Path(problems) if problems else None, box, "sorted", feedback=False,
                            time_scale=time_scale)
    finally:
        if own:
            box.close()


def replay_log(path: str | Path, problems: str | Path | None = None, sandbox: Sandbox | None = None,
               time_scale: float = 1.0) -> Replayed:
    """Replay one AutoToS log and compare it with what qplan does.

    AutoToS's code has compared states in two ways: its first recorded runs by their text,
    later ones with list values sorted. The replay uses the later rule and, when the recorded
    outcome differs, the earlier one; it says which one reproduced the log.

    ``time_scale`` multiplies AutoToS's wall-clock limits (1 s per call, 600 s per test search,
    the per-instance limit of the evaluation): a log recorded on a machine F times faster than
    this one is replayed as far as it ran there with ``time_scale=F``.
    """
    checked_time_scale(time_scale)
    log = read_log(Path(path))
    instances = Path(problems) if problems else None
    if instances is not None and not instances.is_dir():
        raise InputFileError(f"--problems {instances} is not a folder")
    own = sandbox is None
    box = sandbox or _sandbox(time_scale)
    try:
        order = _unit_order(log, instances, box, time_scale) if log.domain == "sokoban" else None
        replayed = _replay_once(log, instances, box, "sorted", time_scale=time_scale, unit_order=order)
        if order:
            replayed.notes.append("Sokoban's unit-test instances taken in the order " + ", ".join(order)
                                  + ": AutoToS lists their folder in the file system's order, and in sorted "
                                  "order the soundness messages would name other grids than the log does")
        if not replayed.reproduced and replayed.stop is None:
            earlier = _replay_once(log, instances, box, "plain", time_scale=time_scale)
            if earlier.reproduced:
                earlier.notes.append("reproduced with AutoToS's earlier state identity (a state's text, lists "
                                     "unsorted); the later one (lists sorted) gives "
                                     f"{replayed.expansions} expansions, {replayed.generated} generated")
                return earlier
        return replayed
    finally:
        if own:
            box.close()


def _unit_order(log: Log, instances: Path | None, box: Sandbox, time_scale: float) -> list[str] | None:
    """The order of Sokoban's unit-test instances that the log's soundness messages show, or
    None for qplan's sorted order.

    AutoToS lists that folder with ``os.listdir``: the order is the recording file system's,
    and a soundness failure names the grid of the first instance that fails. When the tests
    replayed in sorted order differ from the log, every other order is tried on the tests
    alone (no evaluation), and the first one under which they agree with the log is used."""
    grid_named = say.sokoban_grid("").rstrip("\n")
    if not any(text.startswith(grid_named) for kind, text in log.events if kind == "prompt"):
        return None
    folder = reference_tree(log.path) / "sokoban" / "unittests_instances"
    names = sorted(p.name for p in folder.glob("*.pddl"))
    if len(names) > 4:  # 120 orders and more: not tried (AutoToS ships three files)
        return None
    recorded = _tests_part(log.events)
    for order in map(list, itertools.permutations(names)):  # sorted first
        run = _replay_once(log, instances, box, "sorted", time_scale=time_scale, unit_order=order, probe=True)
        ours = _tests_part(run.events)
        if len(ours) == len(recorded) and _agrees(recorded, ours):
            return None if order == names else order
        if order == names:
            # Only a message naming a grid can change with the order: any other difference
            # would stay in every order (and each try may run the test searches to their limit).
            split = _first_difference(recorded, ours)
            if split is None or not any(kind == "prompt" and text.startswith(grid_named)
                                        for kind, text in (ours[split], recorded[split])):
                return None
    return None


def _tests_part(events: list[tuple[str, str]]) -> list[tuple[str, str]]:
    """The events before the final evaluation."""
    ends = [i for i, (_, text) in enumerate(events) if text == say.EVALUATING or _OUTCOME.match(text)]
    return events[:ends[0]] if ends else events


def _agrees(recorded: list[tuple[str, str]], ours: list[tuple[str, str]]) -> bool:
    """Whether qplan's events so far are the log's first events."""
    return len(ours) <= len(recorded) and _first_difference(recorded, ours) is None


def _first_difference(recorded: list[tuple[str, str]], ours: list[tuple[str, str]]) -> int | None:
    """The first position where the events differ, or None where the shorter list ends."""
    ours = _fixed_prompts_alike(recorded, ours)
    return next((i for i, pair in enumerate(zip(ours, recorded, strict=False)) if pair[0] != pair[1]), None)


def _fixed_prompts_alike(recorded: list[tuple[str, str]], ours: list[tuple[str, str]]) -> list[tuple[str, str]]:
    """``ours`` with its two first prompts, AutoToS's fixed texts, read as the log's when they
    agree word by word: the recorded runs indent one of them differently."""
    ours = list(ours)
    for index in range(min(2, len(ours), len(recorded))):
        (kind_a, a), (kind_b, b) = recorded[index], ours[index]
        if kind_a == kind_b == "prompt" and _same_initial(a, b):
            ours[index] = recorded[index]
    return ours


def _sandbox(time_scale: float) -> Sandbox:
    """A jail whose CPU allowance grows with the limits it must let a search run to."""
    base = Limits()
    return Sandbox(replace(base, cpu_s=math.ceil(base.cpu_s * max(1.0, time_scale))))


def _replay_once(log: Log, instances: Path | None, box: Sandbox, identity: str, feedback: bool = True,
                 time_scale: float = 1.0, unit_order: list[str] | None = None, probe: bool = False) -> Replayed:
    """One replay. ``probe``: the unit tests only, stopped at the first model call after a
    prompt or status line that differs from the log (``Replayed.events`` then ends there)."""
    tree = reference_tree(log.path)
    replies = list(log.replies) if feedback else _first_replies(log)
    conversation: list[str] = [say.SYSTEM]
    counts = {"prompt": 0, "reply": 0}
    requests: list[list[dict]] = []

    def ask(prompt: str) -> str:
        if probe and not _agrees(log.events, [e for e in loop.events if e[0] != "response"]):
            raise OutOfReplies("(probe) differs from the log")
        if not replies:
            raise OutOfReplies("the log has no more model replies")
        conversation.append(prompt)
        counts["prompt"] += sum(_words(m) for m in conversation)  # each call sends the whole conversation
        requests.append(_messages(conversation))
        reply = replies.pop(0)
        conversation.append(reply)
        counts["reply"] += _words(reply)
        return reply

    with tempfile.TemporaryDirectory(prefix="qplan-autotos-") as scratch:
        if log.domain == "sokoban":
            from qplan.bench.replay.autotos_sokoban import SokobanSuite, SokobanWorlds

            worlds = SokobanWorlds(tree / "sokoban" / "domain.pddl", Path(scratch))
            suite = SokobanSuite(tree, worlds, instances, unit_order=unit_order, evaluate=not probe)
        else:
            worlds = BlocksWorlds(tree / "blocksworld" / "domain.pddl", Path(scratch))
            suite = BlocksSuite(tree, worlds, instances)
        suite.identity = identity
        loop = AutoToS(suite, ask, box, complex_validation=log.complex_validation, feedback=feedback,
                       time_scale=time_scale, end_on_exception=feedback)
        try:
            result = loop.run()
            stop = result.stop
        except OutOfReplies as exc:
            result, stop = None, f"(replay) {exc}"
        replayed = Replayed(
            log=log, events=[e for e in loop.events if e[0] != "response"], stop=stop,
            success=result.success if result else 0, failure=result.failure if result else 0,
            expansions=result.expansions if result else 0, generated=result.generated if result else 0,
            wmq=worlds.wmq, llm_calls=loop.calls, replies_left=len(replies), notes=list(suite.disagreements),
            prompt_words=counts["prompt"], reply_words=counts["reply"],
            instances=len(result.judged) if result else 0, identity=identity,
            timed_out=result.timed_out if result else 0, time_scale=time_scale,
            instance_limit_s=suite.search_timeout_s * time_scale if suite.search_timeout_s else None,
            requests=requests)
        for case, judged, data in (result.judged if result else []):
            name = Path(case.name).name
            replayed.per_instance.append({
                "instance": Path(name).stem, "success": judged.success, "expansions": int(data.get("expansions", 0)),
                "generated": int(data.get("generated", 0)), "timed_out": bool(data.get("timed_out")),
                "wmq": worlds.plan_wmq.get(name, 0)})
        replayed.tests_wmq = worlds.wmq - sum(worlds.plan_wmq.values())
    replayed.differences = compare(log, replayed) if feedback else []
    return replayed


def _messages(conversation: list[str]) -> list[dict]:
    """The chat messages of a call: AutoToS's system line, then prompts and replies in turn."""
    return [{"role": "system", "content": conversation[0]},
            *({"role": "user" if i % 2 == 0 else "assistant", "content": text}
              for i, text in enumerate(conversation[1:]))]


def _first_replies(log: Log) -> list[str]:
    """The first reply (the successor function) and the reply to the first goal prompt."""
    goal = next((i for i, p in enumerate(log.prompts) if "tests whether a state is a goal state" in p), None)
    if goal is None:
        return log.replies[:1]
    answer = next((r for r, seen in enumerate(log.prompts_before) if seen == goal + 1), None)
    return log.replies[:1] + ([log.replies[answer]] if answer is not None else [])


def _same_initial(recorded: str, ours: str) -> bool:
    return recorded.split() == ours.split()


_OUTCOME = re.compile(r"(?:Total s|S)uccess: (\d+), failure: (\d+)")


def recorded_outcome(log: Log) -> tuple[int, int] | None:
    """The recorded run's (successes, failures), or None when it stopped before the search."""
    for line in reversed(log.system):
        found = _OUTCOME.match(line)
        if found:
            return int(found[1]), int(found[2])
    return None


def compare(log: Log, replayed: Replayed) -> list[str]:
    """Every way qplan's run differs from the recorded one (empty when it is reproduced)."""
    out = []
    recorded = list(log.events)
    ours = _fixed_prompts_alike(recorded, replayed.events)
    if log.domain == "sokoban":  # AutoToS lists Sokoban's instances in the folder's own order
        recorded, ours = _instances_sorted(recorded), _instances_sorted(ours)
        recorded, ours = _outcome_spelled_alike(recorded, ours)
    if replayed.replies_left:
        out.append(f"{replayed.replies_left} recorded replies were never asked for")
    if ours != recorded and replayed.timed_out:
        out.append(f"{replayed.timed_out} instances hit AutoToS's time limits here ({_limits(replayed)}): their "
                   "counts and verdicts depend on the machine's speed (--time-scale gives a slower machine "
                   "longer limits)")
    outcome = recorded_outcome(log)
    most = replayed.success + replayed.timed_out
    if outcome and replayed.stop is None and replayed.instances and outcome[0] > most:
        out.append(f"no machine's speed explains the recorded {outcome[0]} successes: a time limit can only fail "
                   f"an instance, and with every timed-out instance solved these replies solve at most {most} "
                   "here")
    if ours != recorded:
        a = [f"{k}: {t}" for k, t in recorded]
        b = [f"{k}: {t}" for k, t in ours]
        diff = list(difflib.unified_diff(a, b, "recorded", "qplan", n=1, lineterm=""))
        out.append("the prompts and status lines differ:\n" + "\n".join(diff[:60]))
    return out


def _limits(replayed: Replayed) -> str:
    call = f"{_seconds(CALL_LIMIT_S * replayed.time_scale)} per call"
    if replayed.instance_limit_s is None:
        return call
    return f"{_seconds(replayed.instance_limit_s)} per instance, {call}"


def _seconds(value: float) -> str:
    return f"{value:g} s"


def _outcome_spelled_alike(recorded: list[tuple[str, str]], ours: list[tuple[str, str]]):
    """No Sokoban run is recorded with the code that wrote the Blocksworld logs: its published
    evaluation writes 'Total success: ...' and no 'Evaluating the final outcome' line, the
    Blocksworld logs 'Success: ...' after that line. Either spelling of the outcome is taken as
    the same line (the numbers are still compared), and the heading only where the log has it."""
    def spelled(events, heading):
        return [(kind, "Success" + text[len("Total success"):] if text.startswith("Total success: ") else text)
                for kind, text in events if heading or text != say.EVALUATING]
    heading = any(text == say.EVALUATING for _, text in recorded)
    return spelled(recorded, heading), spelled(ours, heading)


def _instances_sorted(events: list[tuple[str, str]]) -> list[tuple[str, str]]:
    """The per-instance lines of an evaluation (each starting 'File: ...') in sorted order."""
    out, blocks = [], []
    for event in events:
        if event[1].startswith("File: "):
            blocks.append([event])
        elif blocks and event[1] not in (say.EVALUATING,) and not event[1].startswith(("Total success", "Success")):
            blocks[-1].append(event)
        else:
            out += [e for block in sorted(blocks) for e in block]
            blocks = []
            out.append(event)
    return out + [e for block in sorted(blocks) for e in block]


def render(replayed: Replayed) -> list[str]:
    s = replayed
    lines = [f"{s.log.path}: AutoToS on {s.log.domain}, "
             f"{'complex validation' if s.log.complex_validation else 'no complex validation'}"
             + (f"; AutoToS's time limits x {s.time_scale:g}" if s.time_scale != 1 else ""),
             f"  {s.llm_calls} model calls replayed; "
             + (f"stopped: {s.stop}" if s.stop else
                f"{s.instances} instances: success {s.success}, failure {s.failure}, expansions {s.expansions}, "
                f"generated {s.generated}"),
             f"  WMQ {s.wmq} (true successors, goal labels and plan checks asked of the world)"
             + (f"; {s.timed_out} instances hit a time limit" if s.timed_out else "")]
    for note in s.notes:
        lines.append(f"  note: {note}")
    for difference in s.differences:
        lines.append(f"  DIFFERENT: {difference}")
    lines.append("  reproduced" if s.reproduced else "  NOT reproduced")
    return lines


def comparison_row(replays: list[Replayed], keep: set[str] | None = None,
                   count: Callable[[list[dict]], int] | None = None, budget: int = 20,
                   problems_per_run: int = 502) -> dict:
    """A row of the recorded-runs comparison from replayed AutoToS (or ToS) runs, per problem.

    ``keep``: the problems (instance file stems, ``instance-N``) the row is over, so that it sits
    beside other methods on the same problems; by default every problem of every run. A run
    writes its code once for all its problems, so its LLM calls, its prompt tokens and its unit
    tests' WMQ are spread evenly over the ``problems_per_run`` problems it was run on; each
    problem adds its own plan check's WMQ. A run that stopped before its search fails each of
    its problems. ``count`` gives the tokens of one call's messages (words when None, as the logs
    hold no token counts); ``success_within`` is the share solved at a per-problem WMQ of at most
    ``budget``; ``timed_out`` counts the problems whose search hit its time limit (their figures
    depend on the machine's speed).
    """
    tokens_of = count or (lambda messages: sum(_words(m["content"]) for m in messages))
    problems = solved = within = timed_out = 0
    wmq = calls = tokens = expansions = 0.0
    for r in replays:
        if r.tests_wmq is None:
            raise UsageError(f"{r.log.path}: its replay does not tell the plan checks' WMQ from the tests'")
        share = 1 / problems_per_run
        run_tokens = sum(tokens_of(m) for m in r.requests)
        outcomes = {o["instance"]: o for o in r.per_instance}
        if keep is not None:
            names = sorted(keep)
        elif r.stop is None:
            names = sorted(outcomes)
        else:  # stopped before (or during) its search: every problem of the run
            names = sorted(outcomes) + [f"#{i}" for i in range(problems_per_run - len(outcomes))]
        for name in names:
            # A problem the run did not get to (it stopped first) is a failure.
            outcome = outcomes.get(name, {"success": False, "wmq": 0, "expansions": 0})
            cost = outcome["wmq"] + r.tests_wmq * share
            problems += 1
            solved += outcome["success"]
            within += outcome["success"] and cost <= budget
            wmq += cost
            calls += r.llm_calls * share
            tokens += run_tokens * share
            expansions += outcome["expansions"]
            timed_out += bool(outcome.get("timed_out"))
    n = problems or 1
    return {"runs": len(replays), "problems": problems, "success": round(solved / n, 4),
            "success_within": round(within / n, 4), "wmq_per_problem": round(wmq / n, 3),
            "llm_calls_per_problem": round(calls / n, 5), "tokens_per_problem": round(tokens / n, 2),
            "expansions_per_problem": round(expansions / n, 2), "timed_out": timed_out,
            "reproduced": all(r.reproduced for r in replays)}
