"""`bds backup FILE`: an online copy of the SQLite database, consistent while a writer works."""

from __future__ import annotations

import sqlite3

from app.cli import main


def _count(db, table: str = "wells") -> int:
    with sqlite3.connect(db) as connection:
        return connection.execute(f"SELECT COUNT(*) FROM {table}").fetchone()[0]


def test_backup_copies_committed_rows_while_another_writer_holds_a_transaction(
    tmp_path, monkeypatch, capsys
):
    monkeypatch.setenv("BDS_DATA_DIR", str(tmp_path))
    assert main(["migrate"]) == 0
    db = tmp_path / "bds.sqlite"
    writer = sqlite3.connect(db, isolation_level=None)
    insert = "INSERT INTO wells (name, field, tags, config, version, created_at, updated_at) "
    insert += "VALUES (?, '', '[]', '{}', 1, '2026-01-01', '2026-01-01')"
    for name in ("A", "B"):
        writer.execute(insert, (name,))
    writer.execute("BEGIN IMMEDIATE")  # a write in progress during the backup
    writer.execute(insert, ("uncommitted",))
    try:
        assert main(["backup", str(tmp_path / "copy" / "b.sqlite")]) == 0
    finally:
        writer.rollback()
        writer.close()
    copy = tmp_path / "copy" / "b.sqlite"
    assert _count(copy) == 2  # the committed rows, not the open transaction's
    with sqlite3.connect(copy) as connection:
        assert connection.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
    assert "backed up" in capsys.readouterr().out


def test_backup_refuses_a_database_that_is_not_sqlite(monkeypatch, capsys, tmp_path):
    monkeypatch.setenv("BDS_DATABASE_URL", "postgresql://bds:secret@db/bds")
    assert main(["backup", str(tmp_path / "x.sqlite")]) == 2
    err = capsys.readouterr().err
    assert "copies SQLite files" in err and "secret" not in err  # password hidden
