"""The suite's own schedule: the longest files named in conftest exist and are collected first."""

from types import SimpleNamespace

from tests.conftest import LONGEST_FIRST, ROOT, pytest_collection_modifyitems


def test_every_file_named_longest_first_exists():
    assert [name for name in LONGEST_FIRST if not (ROOT / name).is_file()] == []


def test_named_files_move_first_in_their_order_and_the_rest_keep_theirs():
    names = ["tests/test_a.py::one", LONGEST_FIRST[1] + "::x", "tests/test_b.py::two",
             LONGEST_FIRST[0] + "::y", "tests/test_a.py::three", LONGEST_FIRST[1] + "::z"]
    items = [SimpleNamespace(nodeid=name) for name in names]
    pytest_collection_modifyitems(items)
    assert [item.nodeid for item in items] == [
        LONGEST_FIRST[0] + "::y", LONGEST_FIRST[1] + "::x", LONGEST_FIRST[1] + "::z",
        "tests/test_a.py::one", "tests/test_b.py::two", "tests/test_a.py::three"]


def test_this_run_collected_the_named_files_first(request):
    files = list(dict.fromkeys(item.nodeid.split("::", 1)[0] for item in request.session.items))
    named = [name for name in LONGEST_FIRST if name in files]
    assert files[:len(named)] == named
