"""Database engine (SQLite pragmas via a connect listener) and the request session dependency."""

from __future__ import annotations

import functools
from collections.abc import AsyncIterator
from pathlib import Path

from fastapi import Request
from sqlalchemy import event
from sqlalchemy.engine import Engine, make_url
from sqlmodel import Session, create_engine

# Wait this long for a competing writer (the coordinator vs. the API) before "database is locked".
SQLITE_BUSY_TIMEOUT_MS = 10_000


def _sqlite_pragmas(dbapi_connection, _record) -> None:
    cursor = dbapi_connection.cursor()
    cursor.execute("PRAGMA journal_mode=WAL")
    cursor.execute(f"PRAGMA busy_timeout={SQLITE_BUSY_TIMEOUT_MS}")
    cursor.execute("PRAGMA foreign_keys=ON")
    cursor.execute("PRAGMA synchronous=NORMAL")
    cursor.close()


def make_engine(url: str) -> Engine:
    """An engine for ``url``; SQLite files get WAL, a busy timeout and foreign keys."""
    parsed = make_url(url)
    is_sqlite = parsed.get_backend_name() == "sqlite"
    connect_args = {"check_same_thread": False, "timeout": SQLITE_BUSY_TIMEOUT_MS / 1000}
    if is_sqlite and parsed.database and parsed.database != ":memory:":
        Path(parsed.database).parent.mkdir(parents=True, exist_ok=True)
    # A request holds its session while it waits for a worker thread (40 in AnyIO), so the
    # default pool of 5 + 10 made 100 concurrent readers time out (bench/load_test.py).
    pool = {"pool_size": 20, "max_overflow": 80} if is_sqlite else {}
    engine = create_engine(url, connect_args=connect_args if is_sqlite else {}, **pool)
    if is_sqlite:
        event.listen(engine, "connect", _sqlite_pragmas)
    return engine


async def get_session(request: Request) -> AsyncIterator[Session]:
    """FastAPI dependency: one session per request on the app's engine.

    Async, so opening and closing it cost no hop to the thread pool. The routes themselves are
    plain ``def`` and run in the pool: SQLite releases the GIL while it reads, so the event
    loop keeps serving sockets meanwhile, and a writer waiting on the busy timeout blocks no
    one. Measured on 2 shared cores (docs/performance.md), this beat routes on the event loop
    (no hop at all) by 1.5-3x in requests per second and p99 at 20 connections, at the same
    CPU time per request.
    """
    with Session(request.app.state.engine) as session:
        yield session


def backup_sqlite(url: str, destination: Path) -> int:
    """Copy the SQLite database at ``url`` to ``destination`` with SQLite's online backup API.

    Safe while the service writes: one step under WAL reads a consistent snapshot and does not
    block the writer. Returns the pages copied [-]. Raises ``ValueError`` for a non-SQLite URL
    (back those up with their own tools).
    """
    import sqlite3

    parsed = make_url(url)
    if parsed.get_backend_name() != "sqlite" or parsed.database in (None, "", ":memory:"):
        raise ValueError(f"bds backup copies SQLite files; {parsed.render_as_string()} is not one")
    if not Path(parsed.database).is_file():
        raise ValueError(f"no database at {parsed.database}; run `bds migrate` first")
    destination.parent.mkdir(parents=True, exist_ok=True)
    source = sqlite3.connect(parsed.database, timeout=SQLITE_BUSY_TIMEOUT_MS / 1000)
    target = sqlite3.connect(destination)
    try:
        with target:
            source.backup(target)
        return target.execute("PRAGMA page_count").fetchone()[0]
    finally:
        target.close()
        source.close()


# ---- migrations -------------------------------------------------------------------------------
ALEMBIC_INI = Path(__file__).resolve().parents[1] / "alembic.ini"


def alembic_config(url: str):
    """Alembic configuration of the repository's ``migrations/`` bound to ``url``."""
    from alembic.config import Config

    config = Config(str(ALEMBIC_INI))
    config.set_main_option("sqlalchemy.url", url.replace("%", "%%"))
    config.attributes["configure_logger"] = False
    return config


def migrate(url: str, revision: str = "head") -> None:
    """Upgrade the database at ``url`` to ``revision`` (creates the SQLite file if needed)."""
    from alembic import command

    make_engine(url).dispose()  # creates the data directory of a SQLite file
    command.upgrade(alembic_config(url), revision)


@functools.cache
def head_revision() -> str | None:
    """The newest migration of this code (read once: the scripts do not change at runtime)."""
    from alembic.script import ScriptDirectory

    return ScriptDirectory.from_config(alembic_config("sqlite://")).get_current_head()


def is_migrated(engine: Engine) -> bool:
    """The database is at the newest migration."""
    from alembic.runtime.migration import MigrationContext

    with engine.connect() as connection:
        return MigrationContext.configure(connection).get_current_revision() == head_revision()
