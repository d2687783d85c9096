"""qplan report on run folders that are damaged, edited or shared by someone else, and on
outputs it cannot write: one line and exit 2, nothing half-written, no other file read."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from qplan.cli.main import app
from tests.bench_helpers import problem_folder
from tests.conftest import ROOT
from tests.integrity_helpers import private_tmpfs_available

runner = CliRunner()


@pytest.fixture(scope="module")
def bench(tmp_path_factory):
    base = tmp_path_factory.mktemp("bench")
    folder = problem_folder(base, count=2)
    out = base / "run"
    done = runner.invoke(app, ["bench", str(folder), "--planner", "bfs", "--out", str(out)])
    assert done.exit_code == 0, done.stderr
    return out


def copy_of(bench, tmp_path) -> Path:
    run = tmp_path / "run"
    shutil.copytree(bench, run)
    return run


def edit_rows(run: Path, change) -> None:
    path = run / "results.jsonl"
    rows = [json.loads(line) for line in path.read_text().splitlines()]
    change(rows)
    path.write_text("".join(json.dumps(r) + "\n" for r in rows))


def one_line(result, code: int, *words: str) -> str:
    lines = result.stderr.strip().splitlines()
    assert result.exit_code == code, result.stderr
    assert len(lines) == 1 and lines[0].startswith("qplan: "), result.stderr
    assert "internal error" not in lines[0]
    for word in words:
        assert word in lines[0], lines[0]
    return lines[0]


def test_a_trace_path_outside_the_run_folder_is_never_read(bench, tmp_path):
    run = copy_of(bench, tmp_path)
    secret = tmp_path / "elsewhere" / "token"
    secret.parent.mkdir()
    secret.write_text("TOPSECRET-4242")

    def point_out(rows):
        rows[0]["trace_file"] = "../elsewhere/token"
        rows[1]["trace_file"] = str(secret)

    edit_rows(run, point_out)
    done = runner.invoke(app, ["report", str(run), "--graphs", str(tmp_path / "g"), "--html", str(tmp_path / "r.html")])
    assert done.exit_code == 0, done.stderr
    written = [p for p in (tmp_path / "g").rglob("*") if p.is_file()] + [tmp_path / "r.html"]
    assert not [p for p in written if b"TOPSECRET" in p.read_bytes()]
    assert "points outside the run folder" in (tmp_path / "g" / "index.html").read_text() + "".join(
        p.read_text() for p in (tmp_path / "g").glob("*.html"))


def test_a_trace_that_is_not_json_is_reported_without_its_contents(bench, tmp_path):
    run = copy_of(bench, tmp_path)
    trace = run / json.loads((run / "results.jsonl").read_text().splitlines()[0])["trace_file"]
    trace.write_text("TOPSECRET-4242 not json")
    done = runner.invoke(app, ["report", str(run), "--graphs", str(tmp_path / "g")])
    assert done.exit_code == 0, done.stderr
    pages = "".join(p.read_text() for p in (tmp_path / "g").glob("*.html"))
    assert "TOPSECRET" not in pages and "not JSON" in pages


@pytest.mark.parametrize("manifest, words", [("[1, 2]", "holds a JSON list"),
                                             ('{"sessions": 5}', "its sessions is not a list"),
                                             ('{"sessions": [{"command": 7}]}', "command is not a list")])
def test_a_run_json_of_the_wrong_shape_is_one_line(bench, tmp_path, manifest, words):
    run = copy_of(bench, tmp_path)
    (run / "run.json").write_text(manifest)
    one_line(runner.invoke(app, ["report", str(run), "--html", str(tmp_path / "r.html")]), 2,
             f"{run / 'run.json'} is not a bench manifest", words)
    assert not (tmp_path / "r.html").exists()


def test_outputs_in_the_way_are_one_line_before_anything_is_drawn(bench, tmp_path):
    (tmp_path / "d.html").mkdir()
    (tmp_path / "afile").write_text("")
    one_line(runner.invoke(app, ["report", str(bench), "--html", str(tmp_path / "d.html")]), 2, "is a folder")
    one_line(runner.invoke(app, ["report", str(bench), "--graphs", str(tmp_path / "afile")]), 2, "is a file")
    one_line(runner.invoke(app, ["report", str(bench), "--plots", str(tmp_path / "afile" / "p")]), 2, "is a file")
    assert (tmp_path / "afile").read_text() == ""


def test_a_nul_byte_in_a_row_is_one_line(bench, tmp_path):
    run = copy_of(bench, tmp_path)
    edit_rows(run, lambda rows: rows[0].update(domain="block\u0000sworld"))
    for extra in (["--plots", str(tmp_path / "p")], ["--html", str(tmp_path / "r.html")]):
        one_line(runner.invoke(app, ["report", str(run), *extra]), 2, "control characters", "block\\x00sworld")


@pytest.mark.slow
def test_problems_whose_names_slug_alike_get_a_graph_page_each(tmp_path):
    folder = problem_folder(tmp_path, count=1)
    source = (folder / "p001.pddl").read_text()
    (folder / "p001.pddl").unlink()
    for name in ("a b", "a_b", "a&b"):
        (folder / f"{name}.pddl").write_text(source + f"; {name}\n")  # three problems, three digests
    out = tmp_path / "run"
    assert runner.invoke(app, ["bench", str(folder), "--planner", "bfs", "--out", str(out)]).exit_code == 0
    done = runner.invoke(app, ["report", str(out), "--graphs", str(tmp_path / "g")])
    assert done.exit_code == 0, done.stderr
    pages = sorted(p.name for p in (tmp_path / "g").glob("*.html") if p.name != "index.html")
    assert len(pages) == 3, pages
    index = (tmp_path / "g" / "index.html").read_text()
    assert all(f'href="{page}"' in index for page in pages)
    for page in pages:
        shown = (tmp_path / "g" / page).read_text()
        assert sum(f"{name}.pddl" in shown for name in ("a b", "a_b", "a&amp;b")) == 1, page


def test_a_row_pasted_from_another_bench_is_flagged(bench, tmp_path):
    run = copy_of(bench, tmp_path)
    assert "not from this bench" not in runner.invoke(app, ["report", str(run)]).stderr

    def paste(rows):
        row = dict(rows[0], problem="other/p009.pddl", problem_path="other/p009.pddl", run_id="abcdef123456",
                   trace_file="traces/bfs-blocksworld-p009-s0-0123456789.json")
        rows.append(row)

    edit_rows(run, paste)
    done = runner.invoke(app, ["report", str(run)])
    assert done.exit_code == 0
    assert "1 row not from this bench (other/p009.pddl" in done.stderr


def test_a_pddl_link_to_itself_or_to_nothing_is_one_line(tmp_path):
    for name, target in (("self.pddl", "self.pddl"), ("gone.pddl", "nowhere.pddl")):
        folder = problem_folder(tmp_path / name, count=1)
        (folder / name).symlink_to(target)
        done = runner.invoke(app, ["bench", str(folder), "--planner", "bfs", "--out", str(tmp_path / name / "run")])
        one_line(done, 2, str(folder / name), "symbolic link")
        assert not (tmp_path / name / "run").exists()


@pytest.mark.skipif(not private_tmpfs_available(), reason="needs root and unshare to mount a private 1 MB tmpfs; "
                    "test_a_failed_write_leaves_no_file_behind covers the same code with a simulated ENOSPC")
@pytest.mark.slow
def test_report_on_a_full_disk_is_one_line_and_leaves_no_empty_file(bench, tmp_path):
    disk = tmp_path / "disk"
    disk.mkdir()
    script = (f"mount -t tmpfs -o size=64k tmpfs '{disk}' && head -c 60000 /dev/zero > '{disk}/filler' ; "
              f"'{sys.executable}' -m qplan report '{bench}' --html '{disk}/r.html' --plots '{disk}/plots' ; "
              f"echo rc=$? ; find '{disk}' -type f -size 0 | sed 's/^/empty: /'")
    done = subprocess.run(["unshare", "--mount", "--propagation", "private", "sh", "-c", script],
                          capture_output=True, text=True, env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin",
                                                               "HOME": str(tmp_path), "QPLAN_HOME": str(tmp_path)},
                          timeout=300)
    assert "rc=2" in done.stdout, done.stdout + done.stderr
    assert "empty:" not in done.stdout, done.stdout
    errors = [line for line in done.stderr.splitlines() if line.startswith("qplan:")]
    assert len(errors) == 1 and "No space left on device" in errors[0], done.stderr
    assert "internal error" not in done.stderr and "Traceback" not in done.stderr


def test_a_failed_write_leaves_no_file_behind(tmp_path, monkeypatch):
    import errno

    from qplan.core.errors import UsageError
    from qplan.core.files import write_atomic

    real = Path.write_text

    def full(self, data, *args, **kwargs):
        real(self, data[: len(data) // 2], *args, **kwargs)
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(Path, "write_text", full)
    with pytest.raises(UsageError, match="cannot write .*r.html: No space left on device"):
        write_atomic(tmp_path / "r.html", "<html>" * 100)
    assert list(tmp_path.iterdir()) == []
