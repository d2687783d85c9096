from __future__ import annotations

from pathlib import Path

import pytest

from qplan.core.errors import ActionSyntaxError, InvalidAction

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared"
PLANBENCH = SHARED / "planbench"
DOMAINS = ROOT / "domains"


def ctrl_c_works() -> None:
    """``preexec_fn`` of a child a test will send SIGINT, as a terminal's Ctrl-C would.

    A shell starts background jobs with SIGINT ignored, children inherit that, and Python then
    installs no KeyboardInterrupt handler; the child must start with the default disposition.
    """
    import signal

    signal.signal(signal.SIGINT, signal.SIG_DFL)


def need_shared(path: Path) -> Path:
    """Skip, saying why, when the shared benchmark folder is not beside the checkout."""
    if not path.exists():
        pytest.skip(f"{path} is absent: the PlanBench/paper files live in ../shared beside the checkout")
    return path


def unsolvable_problem(folder: Path) -> Path:
    """A Blocksworld problem whose goal (a on b and b on a) no plan reaches."""
    (folder / "domain.pddl").write_text((DOMAINS / "blocksworld" / "domain.pddl").read_text())
    problem = folder / "cycle.pddl"
    problem.write_text("(define (problem cycle) (:domain blocksworld) (:objects a b)"
                       " (:init (ontable a) (ontable b) (clear a) (clear b) (handempty))"
                       " (:goal (and (on a b) (on b a))))")
    return problem


# The order files are handed out in (seconds per file in a two-worker run). With
# --no-loadscope-reorder (make test) xdist's loadfile schedule hands files out in collection
# order, to whichever worker is free. First the Ray files (one unit, see ONE_RAY_HEAD; they
# mostly wait on Ray's processes), and beside them the files that keep a core busy; then files
# that mostly wait (servers, timeouts, retries' backoff), each followed by a busy one, so that
# two waits seldom meet; the short files last, so the run ends evenly. (xdist's own order, most
# tests first, sent the two-test VAL file, about a minute, out near the end.) A file not named
# here keeps its usual place, after these.
FILE_ORDER = [
    "tests/test_benchmarks_smoke.py",  # 70-80 s, Ray
    "tests/test_ray_executor.py",  # 38, Ray
    "tests/e2e/test_ray_faults.py",  # 57, Ray
    "tests/test_val_agreement.py",  # 35-42, busy
    "tests/test_planners_local_model.py",  # 43, busy
    "tests/test_planbench_replay.py",  # 20-25, busy
    "tests/test_cooking.py",  # 22-24, busy
    "tests/test_sas_world.py",  # 17-26, busy
    "tests/test_problem_sets.py",  # 19, busy
    "tests/e2e/test_example_package.py",  # 19-29, waits
    "tests/test_report_tables.py",  # 16-17, busy
    "tests/test_model_server_faults.py",  # 27, waits
    "tests/test_bench.py",  # 16-17, busy
    "tests/e2e/test_ray_cluster_stop.py",  # 19-25, waits
    "tests/test_local_model.py",  # 11-13, busy
    "tests/test_served_world.py",  # 18, waits
    "tests/test_replay_cli.py",  # 9-10, busy
    "tests/e2e/test_bench_process_faults.py",  # 15-17
    "tests/test_usage_errors.py",  # 9-10
    "tests/e2e/test_bench_interrupt_local.py",  # 8
    "tests/test_autotos_replay.py",  # 7
    "tests/e2e/test_ray_not_a_cluster.py",  # 9, waits
]


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    rank = {name: place for place, name in enumerate(FILE_ORDER)}
    items.sort(key=lambda item: rank.get(item.nodeid.split("::", 1)[0], len(rank)))  # stable


# The files whose tests join the `ray_cluster` head: one work unit for pytest-xdist, so they
# run on one worker, one after the other, and share one head (a head costs about 5 CPU-seconds
# and 5-10 s to start). Their Ray waits then overlap the other worker's CPU-bound files.
ONE_RAY_HEAD = ("tests/test_benchmarks_smoke.py", "tests/test_ray_executor.py", "tests/e2e/test_ray_faults.py")


@pytest.hookimpl(optionalhook=True)  # a run without pytest-xdist has no such hook
def pytest_xdist_make_scheduler(config, log):
    """``--dist loadfile`` (make test), with the ONE_RAY_HEAD files as a single unit."""
    if config.getoption("dist") != "loadfile":
        return None  # xdist's own scheduler for any other mode
    from xdist.scheduler import LoadFileScheduling

    class OneRayHead(LoadFileScheduling):
        def _split_scope(self, nodeid: str) -> str:
            return work_unit(nodeid)

    return OneRayHead(config, log)


def work_unit(nodeid: str) -> str:
    """The test's file, or one name for all the ONE_RAY_HEAD files."""
    path = nodeid.split("::", 1)[0]
    return "ray head: " + ", ".join(ONE_RAY_HEAD) if path in ONE_RAY_HEAD else path


@pytest.fixture(scope="session")
def ray_cluster():
    """A throwaway Ray head on 127.0.0.1 (tests.ray_head), started on first use and shared by
    every test of this pytest process that needs a running cluster it does not stop."""
    pytest.importorskip("ray", reason="the ray extra is not installed")
    from tests.ray_head import HeadFailed, head_node

    try:
        with head_node(cpus=2, object_store_mb=200, env={"PYTHONPATH": str(ROOT)}) as head:
            yield head
    except HeadFailed as exc:
        pytest.fail(str(exc))


@pytest.fixture
def planbench() -> Path:
    return need_shared(PLANBENCH)


class LineWorld:
    """A fake integer world: states 0..size, 'inc' and 'dec' move by one, goal is ``size``."""

    name = "line"

    def __init__(self, size: int = 5):
        self.size = size
        self.steps = 0

    def initial_state(self) -> int:
        return 0

    def is_goal(self, state: int) -> bool:
        return state == self.size

    def valid_actions(self, state: int) -> list[str]:
        actions = []
        if state < self.size:
            actions.append("inc()")
        if state > 0:
            actions.append("dec()")
        return actions

    def parse_action(self, text: str) -> str:
        word = text.strip().lower().rstrip("()")
        if word not in ("inc", "dec"):
            raise ActionSyntaxError(f"cannot read {text!r}")
        return word + "()"

    def step(self, state: int, action: str) -> int:
        if action not in self.valid_actions(state):
            raise InvalidAction(f"{action} is not possible in {state}")
        self.steps += 1
        return state + (1 if action == "inc()" else -1)

    def state_facts(self, state: int) -> list[str]:
        return [f"at({state})"]

    def unmet_goals(self, state: int) -> list[str]:
        return [] if self.is_goal(state) else [f"at({self.size})"]

    def describe_state(self, state: int) -> str:
        return f"At {state}."

    def describe_goal(self) -> str:
        return f"Reach {self.size}."


@pytest.fixture
def line_world() -> LineWorld:
    return LineWorld()


@pytest.fixture(autouse=True)
def qplan_home(tmp_path_factory, monkeypatch):
    """Every test gets its own QPLAN_HOME, so no test reads or writes the user's cache."""
    home = tmp_path_factory.mktemp("qplan_home")
    monkeypatch.setenv("QPLAN_HOME", str(home))
    from qplan.llm import fake

    fake.reset()
    yield home
    fake.reset()


@pytest.fixture(autouse=True)
def runtime_planners():
    """Planner classes a test hands to the Python API stay registered for that test only."""
    from qplan.planners import registry

    saved = dict(registry._RUNTIME), dict(registry._CLASSES)
    yield
    for table, before in zip((registry._RUNTIME, registry._CLASSES), saved, strict=True):
        table.clear()
        table.update(before)


@pytest.fixture
def secret_env(monkeypatch):
    """A provider key the tests look for in every file a run writes (tests.integrity_helpers.SECRET)."""
    from tests.integrity_helpers import SECRET

    monkeypatch.setenv("OPENAI_API_KEY", SECRET)
    return SECRET
