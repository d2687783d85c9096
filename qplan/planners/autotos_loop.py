"""AutoToS's loop: ask for the two functions, unit-test them, feed failures back, then search.

The rules are AutoToS's (Cao et al., 2024): a successor function first (re-asked when no
function can be cut out of the reply), then the goal function until its soundness test passes
(at most 10 tries), then the successor function's soundness test (a checked breadth-first
search on each unit-test instance) and completeness test (every true successor of each test
state must be produced), sharing one limit of 10 tries with the first step. The model's code
runs only in the sandbox (qplan.sandbox); what the true world says — true successors, goal
labels, plan checks — comes from a ``Suite``, which asks it through budgeted oracles.

The loop writes the events AutoToS logs (prompts, replies, status lines) so that a recorded
run can be compared line by line.
"""

from __future__ import annotations

import copy
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

from qplan.core.errors import UsageError
from qplan.planners import autotos_text as say
from qplan.planners.autotos_code import prepared
from qplan.sandbox.codec import NotData, decode
from qplan.sandbox.jail import Reply, Sandbox
from qplan.sandbox.search import KEYS, frame_text, state_key

RULE_TEXTS = {"arm": say.BW_ARM, "no_arm": say.BW_NO_ARM, "towers": say.BW_TOWERS,
              "two_stones": say.SOKOBAN_TWO_STONES, "stone_player": say.SOKOBAN_STONE_PLAYER}
MAX_GOAL_TRIES = 10
MAX_SUCCESSOR_TRIES = 10
CALL_LIMIT_S = 1.0  # AutoToS's per-call limit on the model's functions
TEST_SEARCH_LIMIT_S = 600.0  # its limit on each checked search of the soundness test


@dataclass
class GoalCase:
    state: object
    args: list  # what follows the state in the goal function's call (the goal, or Sokoban's grid)
    label: Callable[[], bool]  # the true world's answer, asked only when the case is reached
    wrap: Callable[[str, list], str] = lambda feedback, args: feedback


@dataclass
class SearchCase:
    start: object
    successor_args: list
    goal_args: list
    wrap: Callable[[str], str] = lambda feedback: feedback


@dataclass
class CompletenessCase:
    state: object
    args: list
    truth: Callable[[], list]  # the true successors, asked only when the case is reached
    wrap: Callable[[str], str] = lambda feedback: feedback


@dataclass
class EvalCase:
    name: str
    start: object
    successor_args: list
    goal_args: list
    optimal: int | None


@dataclass
class Judged:
    success: bool
    lines: list[str] = field(default_factory=list)
    plan: list[str] | None = None


class Suite:
    """One domain's prompts, unit tests, complex validation and final judgement."""

    successor_prompt: str = ""
    goal_prompt: str = ""
    search_timeout_s: float | None = None  # per instance in the final evaluation
    depth_first: bool = False
    identity: str = "sorted"  # how states are compared: qplan.sandbox.search.KEYS
    check_name: str | None = None  # the complex validation's rules: qplan.sandbox.checks.CHECKS

    def rule_text(self, rule: str) -> str:
        """AutoToS's message for a broken rule of the complex validation."""
        return RULE_TEXTS.get(rule, rule)
    outcome_line: Callable[[int, int, int, int], str] = staticmethod(say.outcome)

    def goal_cases(self) -> Iterable[GoalCase]:
        return []

    def soundness_cases(self) -> Iterable[SearchCase]:
        return []

    def completeness_cases(self) -> Iterable[CompletenessCase]:
        return []

    def eval_cases(self) -> Iterable[EvalCase]:
        return []

    def judge(self, case: EvalCase, path: list | None) -> Judged:
        raise NotImplementedError


def checked_list(state: dict, world: list[dict], listed: list[dict], notes: list[str]) -> list[dict]:
    """The true successors a completeness test asks for: AutoToS's own list (its order and
    layout, which its messages print) when the world confirms every state on it, else the
    world's. A world with more successors than the list is noted."""
    true = {state_key(s) for s in world}
    if all(state_key(s) in true for s in listed):
        if len(true) > len({state_key(s) for s in listed}):
            notes.append(f"AutoToS's test lists {len(listed)} of the {len(true)} true successors of {state}")
        return listed
    notes.append(f"AutoToS's test lists successors of {state} that the world does not produce")
    return world


class ModelRaised(Exception):
    """The model's function raised (or misbehaved) inside a test: ``trace`` is AutoToS's text."""

    def __init__(self, trace: str):
        super().__init__(trace)
        self.trace = trace


def trace_of(reply: Reply) -> str:
    """AutoToS's last-frame text for a failed call: the frame, a blank line, the message."""
    data = reply.data
    if reply.status == "error" and data.get("kind") == "exception":
        return "\n".join([*data.get("formatted", []), data.get("message", "")])
    if reply.status == "error" and data.get("kind") == "garbage":
        return f"the function returned something that is not plain data: {data.get('message', '')}"
    if reply.status == "error" and data.get("kind") == "exit":
        return "the function called exit()"
    if reply.status == "jail":
        return f"{data.get('message', 'the sandboxed code failed')}"
    return str(data.get("message", reply.status))


def timed_out(reply: Reply) -> bool:
    return reply.status == "timeout" or (reply.status == "jail" and bool(reply.data.get("timed_out")))


def checked_time_scale(time_scale: float) -> float:
    """The factor on AutoToS's wall-clock limits: a positive, finite number."""
    if not (isinstance(time_scale, (int, float)) and 0 < time_scale < float("inf")):
        raise UsageError(f"the time scale must be a positive number, not {time_scale}")
    return time_scale


@dataclass
class Result:
    stop: str | None  # None when the evaluation ran; else the status line AutoToS stopped with
    success: int = 0
    failure: int = 0
    expansions: int = 0
    generated: int = 0
    judged: list[tuple[EvalCase, Judged, dict]] = field(default_factory=list)
    calls: int = 0
    timed_out: int = 0  # instances whose search hit a time limit (their counts depend on the machine)


class AutoToS:
    """One AutoToS run. ``ask(prompt)`` returns the model's reply (the caller keeps the
    conversation); ``events`` collects (kind, text) with kind prompt, response or system."""

    def __init__(self, suite: Suite, ask: Callable[[str], str], sandbox: Sandbox, complex_validation: bool = False,
                 feedback: bool = True, max_goal_tries: int = MAX_GOAL_TRIES,
                 max_successor_tries: int = MAX_SUCCESSOR_TRIES, clock: Callable[[], float] = time.monotonic,
                 time_scale: float = 1.0, end_on_exception: bool = False):
        checked_time_scale(time_scale)
        self.suite = suite
        self._ask = ask
        self.sandbox = sandbox
        self.complex_validation = complex_validation
        self.feedback = feedback
        self.max_goal = max_goal_tries
        self.max_successor = max_successor_tries
        self.clock = clock
        # AutoToS's wall-clock limits, times time_scale: a machine this many times slower than
        # the one a run was recorded on gets as far before each limit as that one did.
        self.call_limit_s = CALL_LIMIT_S * time_scale
        self.test_search_limit_s = TEST_SEARCH_LIMIT_S * time_scale
        self.time_scale = time_scale
        # AutoToS's evaluation has no handler for an exception the model's code raises there:
        # its run ends on it, with no outcome line. A replay of its logs does the same; qplan's
        # own runs count the instance as failed and go on.
        self.end_on_exception = end_on_exception
        self.events: list[tuple[str, str]] = []
        self.goal_tries = 0
        self.successor_tries = 0
        self.calls = 0
        self._printed = ""

    # -- the conversation -------------------------------------------------
    def log(self, kind: str, text: str) -> None:
        self.events.append((kind, text))

    def ask(self, prompt: str) -> str:
        self.calls += 1
        reply = self._ask(prompt)
        self.log("response", reply)
        return reply

    def load(self, role: str, reply: str) -> str | None:
        """Load the reply's ``role`` function into the sandbox; None, or the message to send back."""
        ask = say.SUCCESSOR_ASK if role == "successor" else say.GOAL_ASK
        code = prepared(reply)
        if code is None:
            return say.not_extracted(ask)
        loaded = self.sandbox.load(role, code, role)
        if loaded.ok:
            return None
        if loaded.status == "syntax_error":
            return say.syntax_error(loaded.data.get("message", ""), ask)
        return say.not_extracted(ask)

    def run(self) -> Result:
        if not self.obtain_successor():
            return Result(stop=self.last_system(), calls=self.calls)
        if not self.feedback:
            return self.tos()
        if not self.goal_rounds(self.suite.goal_prompt):
            return Result(stop=self.last_system(), calls=self.calls)
        if not self.successor_rounds():
            return Result(stop=self.last_system(), calls=self.calls)
        return self.evaluate()

    def last_system(self) -> str:
        return next((text for kind, text in reversed(self.events) if kind == "system"), "stopped")

    def tos(self) -> Result:
        """Thought of Search: one reply per function, no tests, straight to the search."""
        self.log("prompt", self.suite.goal_prompt)
        if self.load("goal", self.ask(self.suite.goal_prompt)) is not None:
            self.log("system", "No goal function could be read from the reply.")
            return Result(stop=self.last_system(), calls=self.calls)
        return self.evaluate()

    def obtain_successor(self) -> bool:
        self.successor_tries = 0
        prompt = self.suite.successor_prompt
        while self.successor_tries < self.max_successor:
            if self.successor_tries == 0:
                self.log("prompt", prompt)
            problem = self.load("successor", self.ask(prompt))
            if problem is None:
                self._pending = None
                return True
            prompt = self._pending = problem
            self.successor_tries += 1
            if self.successor_tries >= self.max_successor or not self.feedback:
                self.log("system", say.EXTRACT_LIMIT)
                return False
        return True

    def goal_rounds(self, prompt: str) -> bool:
        while self.goal_tries < self.max_goal:
            self.log("prompt", prompt)
            problem = self.load("goal", self.ask(prompt))
            if problem is not None:
                prompt = problem
                self.goal_tries += 1
                continue
            prompt = self.tested(self.goal_test, "goal")
            if prompt == "":
                self.log("system", say.GOAL_PASSED)
                return True
            self.goal_tries += 1
            if self.goal_tries >= self.max_goal:
                self.log("system", say.GOAL_LIMIT)
                return False
            self.log("system", say.goal_iteration(self.goal_tries))
        return False

    def successor_rounds(self) -> bool:
        self.log("system", say.SOUNDNESS)
        prompt = getattr(self, "_pending", None) or ""
        while self.successor_tries < self.max_successor:
            if self.successor_tries > 0:
                self.log("system", say.successor_iteration(self.successor_tries))
                self.log("prompt", prompt)
                problem = self.load("successor", self.ask(prompt))
                if problem is not None:
                    prompt = problem
                    self.successor_tries += 1
                    if self.successor_tries >= self.max_successor:
                        self.log("system", say.SUCCESSOR_LIMIT)
                        return False
                    continue
            prompt = self.tested(self.soundness_test, "successor")
            if prompt == "":
                self.log("system", say.SOUNDNESS_PASSED)
            else:
                if say.FIX_GOAL_MARK in prompt:
                    self.log("system", say.restarting(self.successor_tries))
                    self.goal_rounds(prompt)
                self.successor_tries += 1
                if self.successor_tries >= self.max_successor:
                    self.log("system", say.SUCCESSOR_LIMIT)
                    return False
                continue
            self.log("system", say.COMPLETENESS)
            prompt = self.tested(self.completeness_test, "successor")
            if prompt == "":
                self.log("system", say.COMPLETENESS_PASSED)
                return True
            self.successor_tries += 1
            if self.successor_tries >= self.max_successor:
                self.log("system", say.SUCCESSOR_LIMIT)
                return False
        return False

    # -- the tests -------------------------------------------------------------
    def tested(self, test: Callable[[], str], function: str) -> str:
        """Run a test as AutoToS does: what the model's code printed, then an escaped
        exception's message or the test's own feedback."""
        self._printed = ""
        try:
            feedback = test()
            escaped = ""
        except ModelRaised as exc:
            feedback, escaped = "", say.exception_in_test(function, exc.trace)
        return self._printed + escaped + feedback

    def call(self, role: str, args: list, want: str) -> Reply:
        reply = self.sandbox.call(role, args, self.call_limit_s, want)
        self._printed += str(reply.data.get("printed", ""))
        return reply

    @staticmethod
    def after(reply: Reply, args: list) -> list:
        """The arguments as the model's function left them (it may change them in place)."""
        try:
            return [decode(a) for a in reply.data["args_after"]]
        except (KeyError, NotData, TypeError, ValueError):
            return args

    def goal_test(self) -> str:
        for case in self.suite.goal_cases():
            expected = bool(case.label())
            args = [copy.deepcopy(case.state), *copy.deepcopy(case.args)]
            reply = self.call("goal", args, "truth")
            state, *rest = self.after(reply, args)
            if timed_out(reply):
                feedback = say.too_long("goal test function")
            elif not reply.ok:
                feedback = say.goal_crashed(repr(state), trace_of(reply), expected)
            elif bool(reply.data.get("value")) != expected:
                feedback = say.goal_wrong(repr(state), expected)
            else:
                continue
            return case.wrap(feedback, rest)
        return ""

    def soundness_test(self) -> str:
        feedback = ""
        for case in self.suite.soundness_cases():
            found, feedback = self.checked_search(case)
            if not found and feedback:
                return case.wrap(feedback)
        return feedback

    def checked_search(self, case: SearchCase) -> tuple[bool, str]:
        """AutoToS's breadth-first search with checks, run in the sandbox next to the code."""
        check = self.suite.check_name if self.complex_validation else None
        reply = self.sandbox.checked_search(case.start, case.successor_args, case.goal_args, check,
                                            self.test_search_limit_s, self.call_limit_s, self.suite.identity)
        self._printed += str(reply.data.get("printed", ""))
        if reply.status == "jail" and reply.data.get("timed_out"):
            return False, say.SEARCH_TIMEOUT
        if reply.status == "timeout":
            return False, say.too_long("successor function")
        if not reply.ok:
            raise ModelRaised(trace_of(reply))
        data = reply.data
        kind = data.get("kind")
        if data.get("found"):
            return True, ""
        if kind == "search_timeout":
            return False, say.SEARCH_TIMEOUT
        if kind == "goal_timeout":
            return False, say.too_long("goal test function")
        if kind == "successor_timeout":
            return False, say.too_long("successor function")
        if kind == "changed":
            return False, say.input_changed(repr(decode(data["before"])), repr(decode(data["after"])))
        if kind == "invalid":
            return False, say.wrong_successor(self.suite.rule_text(data["rule"]), repr(decode(data["state"])),
                                              repr(decode(data["child"])))
        return False, ""

    @staticmethod
    def successors(reply: Reply) -> list:
        value = decode(reply.data.get("value"))
        return list(value) if isinstance(value, dict) else value

    def key(self, state) -> str:
        try:
            return KEYS[self.suite.identity](state)
        except Exception as exc:  # what AutoToS reports when its own state identity fails on a state
            raise ModelRaised("\n".join([*frame_text(exc), str(exc)])) from None

    def completeness_test(self) -> str:
        for case in self.suite.completeness_cases():
            truth = case.truth()
            args = [copy.deepcopy(case.state), *copy.deepcopy(case.args)]
            reply = self.call("successor", args, "list")
            if timed_out(reply):
                return case.wrap(say.too_long("successor function"))
            if not reply.ok:
                raise ModelRaised(trace_of(reply))
            state = self.after(reply, args)[0]
            produced = {self.key(s) for s in self.successors(reply)}
            missing = [s for s in truth if self.key(s) not in produced]
            if missing:
                return case.wrap(say.missing_successors(repr(state), repr(missing)))
        return ""

    # -- the final evaluation ----------------------------------------------------
    def evaluate(self) -> Result:
        result = Result(stop=None, calls=self.calls)
        limit = self.suite.search_timeout_s
        limit = limit * self.time_scale if limit else limit
        for case in self.suite.eval_cases():
            reply = self.sandbox.search(case.start, case.successor_args, case.goal_args,
                                        depth_first=self.suite.depth_first, timeout_s=limit,
                                        call_timeout_s=self.call_limit_s, identity=self.suite.identity)
            if self.end_on_exception and reply.status == "error" and reply.data.get("kind") == "exception":
                result.stop = (f"(AutoToS) the model's code raised during the evaluation, on {case.name}: "
                               f"{reply.data.get('type', 'Exception')}: {reply.data.get('message', '')}")
                result.calls = self.calls
                return result
            data = reply.data if reply.ok else {}
            result.expansions += int(data.get("expansions", 0))
            result.generated += int(data.get("generated", 0))
            path = None
            if reply.ok and data.get("path") is not None:
                try:
                    path = [decode(s) for s in data["path"]]
                except NotData:
                    path = None
            judged = self.suite.judge(case, path)
            for line in judged.lines:
                self.log("system", line)
            if judged.success:
                result.success += 1
            else:
                result.failure += 1
            timed = not reply.ok or "took too long" in data.get("feedback", "") \
                or "Timeout occurred" in data.get("feedback", "")
            result.timed_out += int(timed)
            result.judged.append((case, judged, {"status": reply.status, "expansions": data.get("expansions", 0),
                                                 "generated": data.get("generated", 0), "timed_out": timed}))
        # The recorded runs write this line after the instances' own lines, just before the outcome.
        self.log("system", say.EVALUATING)
        self.log("system", self.suite.outcome_line(result.success, result.failure, result.expansions,
                                                   result.generated))
        result.calls = self.calls
        return result
