"""SQLite cache of model replies and log of every call, safe for many threads and processes.

WAL mode and a busy timeout let bench workers write at once; the schema grows by an
ordered list of named migrations, each applied once inside an immediate transaction.
"""

from __future__ import annotations

import functools
import json
import shutil
import sqlite3
import threading
import time
from dataclasses import dataclass
from pathlib import Path

from qplan.core.errors import InputFileError
from qplan.llm.paths import store_path
from qplan.llm.secrets import redact

MIGRATIONS: list[tuple[str, str]] = [
    (
        "001_cache",
        """CREATE TABLE cache (
               key TEXT PRIMARY KEY,
               model TEXT NOT NULL,
               text TEXT NOT NULL,
               prompt_tokens INTEGER NOT NULL,
               completion_tokens INTEGER NOT NULL,
               cost_usd REAL,
               created_at REAL NOT NULL)""",
    ),
    (
        "002_calls",
        """CREATE TABLE calls (
               id INTEGER PRIMARY KEY AUTOINCREMENT,
               at REAL NOT NULL,
               run_id TEXT,
               model TEXT NOT NULL,
               params TEXT NOT NULL,
               messages TEXT NOT NULL,
               response TEXT,
               prompt_tokens INTEGER NOT NULL DEFAULT 0,
               completion_tokens INTEGER NOT NULL DEFAULT 0,
               cost_usd REAL,
               latency_s REAL NOT NULL DEFAULT 0,
               cached INTEGER NOT NULL DEFAULT 0,
               cache_key TEXT,
               error TEXT)""",
    ),
    ("003_calls_by_run", "CREATE INDEX calls_by_run ON calls (run_id, at)"),
    ("004_calls_attempts", "ALTER TABLE calls ADD COLUMN attempts INTEGER NOT NULL DEFAULT 1"),
]


@dataclass
class CachedReply:
    text: str
    prompt_tokens: int
    completion_tokens: int
    cost_usd: float | None


@dataclass
class CallRow:
    id: int
    at: float
    run_id: str | None
    model: str
    params: dict
    messages: list
    response: str | None
    prompt_tokens: int
    completion_tokens: int
    cost_usd: float | None
    latency_s: float
    cached: bool
    cache_key: str | None
    error: str | None
    attempts: int


def damaged(path: Path, exc: Exception) -> InputFileError:
    """A cache file SQLite cannot use: name it and say how to start over."""
    reason = " ".join(str(exc).split())[:120]
    if isinstance(exc, sqlite3.OperationalError) and "readonly" in reason:
        return InputFileError(f"the LLM cache {path} is read-only ({reason}); set QPLAN_HOME to a writable folder")
    # A full disk or a failing one makes SQLite say "disk I/O error" about a healthy file:
    # advice to delete it would destroy the cached replies for nothing.
    if "full" in reason or "disk i/o error" in reason.lower() or _disk_full(path):
        if _disk_full(path) or "full" in reason:
            return InputFileError(f"cannot write the LLM cache {path}: its disk is full ({reason}); free some "
                                  "space or set QPLAN_HOME to another disk (the cache itself is not damaged)")
        return InputFileError(f"cannot write the LLM cache {path}: {reason}; check the disk that holds it "
                              "(keep the file: an I/O error does not mean it is damaged)")
    return InputFileError(f"the LLM cache {path} is damaged or not a qplan cache ({reason}); move it away "
                          f"(or delete it, losing the cached replies) and qplan starts a fresh one")


def _disk_full(path: Path) -> bool:
    try:
        return shutil.disk_usage(path.parent).free < 1 << 20
    except OSError:
        return False


def _guarded(method):
    """SQLite's errors on a damaged file become one clear line naming the file."""

    @functools.wraps(method)
    def wrapper(self, *args, **kwargs):
        try:
            return method(self, *args, **kwargs)
        except sqlite3.DatabaseError as exc:
            if "locked" in str(exc) or "busy" in str(exc):
                raise
            raise damaged(self.path, exc) from None

    return wrapper


def _when_unlocked(action, timeout_s: float = 60.0):
    """``action()``, tried again while SQLite says the file is locked.

    Switching a new file to WAL needs the file to itself, and SQLite answers "database is
    locked" at once, without waiting in its busy handler, when another process opens the same
    new file at that moment (benches started side by side on a fresh QPLAN_HOME).
    """
    deadline = time.monotonic() + timeout_s
    delay = 0.01
    while True:
        try:
            return action()
        except sqlite3.OperationalError as exc:
            if not ("locked" in str(exc) or "busy" in str(exc)) or time.monotonic() > deadline:
                raise
        time.sleep(delay)
        delay = min(delay * 2, 0.5)


class Store:
    """One database file; a connection per thread."""

    def __init__(self, path: str | Path | None = None):
        self.path = Path(path) if path else store_path()
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise InputFileError(f"cannot create {self.path.parent} for the LLM cache: {exc.strerror}; "
                                 "set QPLAN_HOME to a writable folder") from None
        self._local = threading.local()
        try:
            _when_unlocked(self._migrate)
        except sqlite3.DatabaseError as exc:
            if "locked" in str(exc) or "busy" in str(exc):
                raise InputFileError(f"the LLM cache {self.path} stayed locked by another process for 60 s; "
                                     "try again when it is done") from None
            raise damaged(self.path, exc) from None

    def _conn(self) -> sqlite3.Connection:
        conn = getattr(self._local, "conn", None)
        if conn is None:
            conn = sqlite3.connect(self.path, timeout=60, isolation_level=None)
            conn.execute("PRAGMA busy_timeout = 60000")
            _when_unlocked(lambda: conn.execute("PRAGMA journal_mode = WAL"))
            conn.execute("PRAGMA synchronous = NORMAL")
            self._local.conn = conn
        return conn

    def _migrate(self) -> None:
        conn = self._conn()
        conn.execute("BEGIN IMMEDIATE")
        try:
            conn.execute("CREATE TABLE IF NOT EXISTS migrations (name TEXT PRIMARY KEY, applied_at REAL NOT NULL)")
            done = {row[0] for row in conn.execute("SELECT name FROM migrations")}
            for name, sql in MIGRATIONS:
                if name not in done:
                    conn.execute(sql)
                    conn.execute("INSERT INTO migrations VALUES (?, ?)", (name, time.time()))
            conn.execute("COMMIT")
        except BaseException:
            conn.execute("ROLLBACK")
            raise

    @_guarded
    def applied_migrations(self) -> list[str]:
        return [row[0] for row in self._conn().execute("SELECT name FROM migrations ORDER BY name")]

    # -- cache ----------------------------------------------------------------
    @_guarded
    @_guarded
    def holds_model(self, model: str) -> bool:
        """Whether any cached reply is from ``model`` (a run without its key may still be replayed)."""
        return self._conn().execute("SELECT 1 FROM cache WHERE model = ? LIMIT 1", (model,)).fetchone() is not None

    def get(self, key: str) -> CachedReply | None:
        row = self._conn().execute(
            "SELECT text, prompt_tokens, completion_tokens, cost_usd FROM cache WHERE key = ?", (key,)
        ).fetchone()
        return CachedReply(*row) if row else None

    @_guarded
    def put(self, key: str, model: str, reply: CachedReply) -> None:
        self._conn().execute(
            "INSERT OR REPLACE INTO cache VALUES (?, ?, ?, ?, ?, ?, ?)",
            (key, model, redact(reply.text), reply.prompt_tokens, reply.completion_tokens, reply.cost_usd, time.time()),
        )

    # -- call log -------------------------------------------------------------
    @_guarded
    def log_call(self, *, run_id: str | None, model: str, params: dict, messages: list, response: str | None,
                 prompt_tokens: int, completion_tokens: int, cost_usd: float | None, latency_s: float,
                 cached: bool, cache_key: str | None, error: str | None, attempts: int) -> None:
        self._conn().execute(
            "INSERT INTO calls (at, run_id, model, params, messages, response, prompt_tokens, completion_tokens,"
            " cost_usd, latency_s, cached, cache_key, error, attempts) VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?)",
            (time.time(), run_id, model, redact(json.dumps(params, sort_keys=True)), redact(json.dumps(messages)),
             None if response is None else redact(response), prompt_tokens, completion_tokens, cost_usd, latency_s,
             int(cached), cache_key, None if error is None else redact(error), attempts),
        )

    @_guarded
    def calls(self, limit: int = 20, run_id: str | None = None, model: str | None = None) -> list[CallRow]:
        where, args = [], []
        if run_id:
            where.append("run_id = ?")
            args.append(run_id)
        if model:
            where.append("model = ?")
            args.append(model)
        sql = ("SELECT id, at, run_id, model, params, messages, response, prompt_tokens, completion_tokens, cost_usd,"
               " latency_s, cached, cache_key, error, attempts FROM calls")
        if where:
            sql += " WHERE " + " AND ".join(where)
        sql += " ORDER BY id DESC LIMIT ?"
        rows = self._conn().execute(sql, (*args, limit)).fetchall()
        return [CallRow(r[0], r[1], r[2], r[3], json.loads(r[4]), json.loads(r[5]), r[6], r[7], r[8], r[9], r[10],
                        bool(r[11]), r[12], r[13], r[14]) for r in rows]

    @_guarded
    def stats(self, run_id: str | None = None) -> list[dict]:
        """Per model: calls, cache hits, errors, tokens and cost (cost is None if any call's is unknown)."""
        sql = ("SELECT model, COUNT(*), SUM(cached), SUM(error IS NOT NULL), SUM(prompt_tokens), SUM(completion_tokens),"
               " SUM(cost_usd), SUM(cost_usd IS NULL AND cached = 0 AND error IS NULL), SUM(latency_s) FROM calls")
        args: tuple = ()
        if run_id:
            sql += " WHERE run_id = ?"
            args = (run_id,)
        sql += " GROUP BY model ORDER BY model"
        out = []
        for model, n, hits, errors, prompt, completion, cost, unknown, latency in self._conn().execute(sql, args):
            out.append({"model": model, "calls": n, "cache_hits": hits or 0, "errors": errors or 0,
                        "prompt_tokens": prompt or 0, "completion_tokens": completion or 0,
                        "cost_usd": None if unknown else (cost or 0.0), "latency_s": latency or 0.0})
        return out
