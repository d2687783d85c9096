"""The suite's own schedule: the files named in conftest's FILE_ORDER exist and are collected first, in that order."""

from types import SimpleNamespace

from tests.conftest import (
    FILE_ORDER,
    ONE_RAY_HEAD,
    ROOT,
    pytest_collection_modifyitems,
    work_unit,
)


def test_every_file_named_in_the_order_exists():
    assert [name for name in FILE_ORDER if not (ROOT / name).is_file()] == []


def test_named_files_move_first_in_their_order_and_the_rest_keep_theirs():
    names = ["tests/test_a.py::one", FILE_ORDER[1] + "::x", "tests/test_b.py::two",
             FILE_ORDER[0] + "::y", "tests/test_a.py::three", FILE_ORDER[1] + "::z"]
    items = [SimpleNamespace(nodeid=name) for name in names]
    pytest_collection_modifyitems(items)
    assert [item.nodeid for item in items] == [
        FILE_ORDER[0] + "::y", FILE_ORDER[1] + "::x", FILE_ORDER[1] + "::z",
        "tests/test_a.py::one", "tests/test_b.py::two", "tests/test_a.py::three"]


def test_this_run_collected_the_named_files_first(request):
    files = list(dict.fromkeys(item.nodeid.split("::", 1)[0] for item in request.session.items))
    named = [name for name in FILE_ORDER if name in files]
    assert files[:len(named)] == named


def test_the_files_that_share_a_ray_head_are_one_work_unit_and_others_one_each():
    assert [name for name in ONE_RAY_HEAD if not (ROOT / name).is_file()] == []
    assert len({work_unit(name + "::t") for name in ONE_RAY_HEAD}) == 1
    others = ["tests/test_cli.py::a", "tests/test_cli.py::b[x]", "tests/e2e/test_ray_cluster_stop.py::c"]
    assert [work_unit(name) for name in others] == ["tests/test_cli.py", "tests/test_cli.py",
                                                     "tests/e2e/test_ray_cluster_stop.py"]
    # in FILE_ORDER, so each file's tests stay together inside the unit (its module fixtures set up once)
    assert set(ONE_RAY_HEAD) <= set(FILE_ORDER)
