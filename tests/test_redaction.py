"""Credentials written into a server address never reach a file qplan writes."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from qplan.cli.main import app
from qplan.llm.secrets import MARK, redact
from tests.bench_helpers import problem_folder
from tests.fault_server import FaultServer

runner = CliRunner()
PASSWORD = "s3cretPWxyz"
TOKEN = "tok9f8e7d6c5b"


@pytest.mark.parametrize("text, kept", [
    (f"http://alice:{PASSWORD}@127.0.0.1:8000/v1", "http://[redacted]@127.0.0.1:8000/v1"),
    (f"https://{PASSWORD}@host.example/v1", "https://[redacted]@host.example/v1"),
    (f"http://h/v1?key={TOKEN}&x=1", "http://h/v1?key=[redacted]&x=1"),
    (f"http://h/v1?x=1&api_token={TOKEN}", "http://h/v1?x=1&api_token=[redacted]"),
    (f'{{"api_base": "http://h/v1?Token={TOKEN}"}}', '{"api_base": "http://h/v1?Token=[redacted]"}'),
])
def test_credentials_in_urls_are_redacted(text, kept):
    assert redact(text) == kept


def test_urls_without_credentials_and_email_addresses_are_kept():
    for text in ("http://127.0.0.1:8000/v1?model=a&x=1", "write to alice@example.org", "ftp://host/path"):
        assert redact(text) == text


@pytest.mark.slow
def test_a_password_in_api_base_is_in_no_file_a_bench_and_its_report_write(tmp_path, qplan_home, monkeypatch):
    monkeypatch.setenv("OPENAI_API_KEY", "unused-key-for-the-local-server")
    folder = problem_folder(tmp_path, count=1)
    out = tmp_path / "run"
    with FaultServer("ok") as server:
        base = server.url.replace("http://", f"http://alice:{PASSWORD}@") + f"?key={TOKEN}"
        result = runner.invoke(app, ["bench", str(folder), "--planner", "boomerang", "--model", "openai/m",
                                     "--api-base", base, "--out", str(out), "--cache", "on"])
        assert result.exit_code == 0, result.stderr
        assert server.requests >= 1
        solve = runner.invoke(app, ["solve", str(folder / "p001.pddl"), "--planner", "boomerang", "--model", "openai/m2",
                                    "--api-base", base, "--trace", str(tmp_path / "solve.json")])
        assert solve.exit_code in (0, 1), solve.stderr
    report = runner.invoke(app, ["report", str(out), "--html", str(tmp_path / "r.html"),
                                 "--graphs", str(tmp_path / "g")])
    assert report.exit_code == 0, report.stderr
    log = runner.invoke(app, ["llm", "log", "--full", "--limit", "50"])
    assert log.exit_code == 0
    written = [out, qplan_home, tmp_path / "solve.json", tmp_path / "r.html", tmp_path / "g"]
    leaking = [p for folder in written for p in ([folder] if folder.is_file() else folder.rglob("*"))
               if p.is_file() and (PASSWORD.encode() in p.read_bytes() or TOKEN.encode() in p.read_bytes())]
    assert leaking == []
    assert PASSWORD not in log.stdout + result.stdout + result.stderr
    assert MARK in (out / "run.json").read_text()
    assert (qplan_home / "llm.sqlite3").exists()
