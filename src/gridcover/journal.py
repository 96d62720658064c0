"""The mission journal: a crash-safe record of a :class:`~gridcover.mission.Mission` in SQLite.

A journal is one SQLite file (the standard library's :mod:`sqlite3`, write-ahead logging)
with two tables:

* ``meta(key, value)`` — ``schema`` (:data:`SCHEMA`), ``gridcover`` (the version that wrote
  it: a mission is replayed through the planner's compiled kernel, so only the same version
  may carry it on), ``mission`` (the mission's parameters as JSON), ``check`` (the CRC-32 of
  that JSON), ``durable`` and ``created``;
* ``events(seq, kind, cell, value, at, t, crc)`` — one row per reading, move, arrival and
  failed move, in the order they happened: ``kind`` is :data:`READING` (``value`` 1 for an
  obstacle, 0 for free), :data:`MOVE` (a move issued), :data:`ARRIVED` (confirmed),
  :data:`FAILED` (the robot could not enter it), :data:`DONE` (``value`` the run code),
  :data:`GAVE_UP` (a cell never read, given up after ``value`` asks);
  ``cell`` a flat index; ``at`` the robot's cell when it happened; ``t`` the Unix time.
  ``crc`` chains every row to the one before it (CRC-32 of the row's fields, seeded with
  the previous row's, the first with the ``check``): a changed, missing or reordered row
  breaks the chain.

The mission writes each step's rows in **one transaction**, committed before the move is
handed out (:meth:`Journal.write`), so a process killed at any instant leaves a journal
that ends after a whole step. ``synchronous=NORMAL`` (the default) is safe against a
process crash — SQLite's write-ahead log survives the process; ``durable`` (``FULL``) also
against a power loss, at the cost of an ``fsync`` a step (``benchmarks/RESULTS.md``).

:func:`read` opens a journal **read-only** and checks all of it — SQLite's own
``quick_check``, the schema, the version, the parameters' checksum, every row's place in the
chain — so a journal that fails is reported in one line
(:class:`~gridcover.errors.GridcoverError`) and left exactly as it was. Only then does
:meth:`Journal.reopen` open it for writing.
"""

from __future__ import annotations

import contextlib
import json
import os
import sqlite3
import struct
import tempfile
import time
import zlib
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any, NamedTuple
from urllib.parse import quote

from gridcover.errors import GridcoverError

__all__ = [
    "ARRIVED",
    "DONE",
    "FAILED",
    "GAVE_UP",
    "KINDS",
    "MOVE",
    "READING",
    "SCHEMA",
    "Contents",
    "Event",
    "Journal",
    "JournalError",
    "read",
]

SCHEMA = "gridcover.journal/1"

READING = 1  #: a reading of ``cell``: ``value`` 1 obstacle, 0 free
MOVE = 2  #: a move into ``cell`` handed out by ``next_move``
ARRIVED = 3  #: the robot confirmed it stands on ``cell``
FAILED = 4  #: the robot could not enter ``cell``, the move handed out
DONE = 5  #: the mission ended; ``value`` is the run code (``gridcover.trace.RUN_*``)
#: the mission gave ``cell`` up: asked for ``value`` times, never read (``give_up``)
GAVE_UP = 6
KINDS = {
    READING: "reading",
    MOVE: "move",
    ARRIVED: "arrived",
    FAILED: "failed",
    DONE: "done",
    GAVE_UP: "gave up",
}

_ROW = struct.Struct("<qqqqqd")


class JournalError(GridcoverError):
    """A journal that cannot be used: missing, of another format or version, corrupt, or
    disagreeing with the parameters given. The message is one line and names the file."""


class Event(NamedTuple):
    """One row of the ``events`` table."""

    seq: int  #: 1, 2, 3, … in the order written
    kind: int  #: :data:`READING`, :data:`MOVE`, :data:`ARRIVED` or :data:`DONE`
    cell: int  #: a flat index (``row * W + col``)
    value: int  #: a reading's value (1 obstacle), a DONE's run code; 0 otherwise
    at: int  #: the robot's cell (flat) when it happened
    t: float  #: Unix time


def _crc(prev: int, seq: int, kind: int, cell: int, value: int, at: int, t: float) -> int:
    return zlib.crc32(_ROW.pack(seq, kind, cell, value, at, t), prev)


def _uri(path: Path) -> str:
    """Read-only; and without a write-ahead log beside it (a journal closed cleanly) as an
    immutable file, so that reading it creates no ``-wal`` and ``-shm`` files either."""
    wal = path.with_name(path.name + "-wal")
    immutable = "" if wal.exists() else "&immutable=1"
    return "file:" + quote(str(path.resolve())) + "?mode=ro" + immutable


def _exists(p: Path) -> JournalError:
    return JournalError(
        f"journal {p} exists: resume it (Mission.resume, gridcover resume) or choose another file"
    )


def _link(tmp: Path, p: Path) -> None:
    """Give the whole file ``tmp`` the name ``p`` in one step, never over a file there."""
    try:
        os.link(tmp, p)
    except FileExistsError:
        raise _exists(p) from None
    except OSError:  # a file system without hard links: rename, if nothing is there
        if os.path.lexists(p):
            raise _exists(p) from None
        os.rename(tmp, p)


def _sync_dir(d: Path) -> None:
    """The directory's entries on the disk (the new name survives a power loss)."""
    with contextlib.suppress(OSError):
        fd = os.open(d, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


class Journal:
    """A journal open for writing: :meth:`create` a new one, or :meth:`reopen` one that
    :func:`read` has checked. Rows go in with :meth:`write`, one transaction a call."""

    def __init__(self, path: Path, con: sqlite3.Connection, seq: int, crc: int) -> None:
        self.path = path
        self._con = con
        self._seq = seq  # the last row's seq (0: none)
        self._crc = crc  # the last row's crc (the check before the first row)

    @classmethod
    def create(
        cls, path: str | Path, mission: dict[str, Any], version: str, durable: bool = False
    ) -> Journal:
        """A new journal at ``path`` for the mission described by ``mission`` (JSON-ready).
        Refuses to touch a file that exists (resume it instead)."""
        p = Path(path)
        if os.path.lexists(p):
            raise _exists(p)
        text = json.dumps(mission, sort_keys=True, separators=(",", ":"))
        check = zlib.crc32(text.encode())
        # made whole under a temporary name beside it, then linked to its name in one step:
        # a process killed at any instant leaves no journal, or a whole one with no rows —
        # never an empty or half-made file (a kill may leave the temporary file: ".new")
        try:
            fd, name = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".new", dir=p.parent)
        except OSError as e:
            raise JournalError(f"journal {p}: cannot create it: {e.strerror}") from None
        try:
            os.fchmod(fd, 0o644)  # as a file the user makes (mkstemp's is theirs alone)
        finally:
            os.close(fd)
        tmp = Path(name)
        try:
            con = cls._connect(tmp, durable)
            try:
                con.execute("BEGIN")
                con.execute("CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT NOT NULL)")
                con.execute(
                    "CREATE TABLE events(seq INTEGER PRIMARY KEY, kind INTEGER NOT NULL, "
                    "cell INTEGER NOT NULL, value INTEGER NOT NULL, at INTEGER NOT NULL, "
                    "t REAL NOT NULL, crc INTEGER NOT NULL)"
                )
                con.executemany(
                    "INSERT INTO meta VALUES (?, ?)",
                    [
                        ("schema", SCHEMA),
                        ("gridcover", version),
                        ("mission", text),
                        ("check", str(check)),
                        ("durable", "1" if durable else "0"),
                        ("created", time.strftime("%Y-%m-%dT%H:%M:%S%z")),
                    ],
                )
                con.execute("COMMIT")
            finally:
                con.close()  # the last connection: SQLite folds the log into the file
            if durable:
                with open(tmp, "rb") as fh:
                    os.fsync(fh.fileno())
            _link(tmp, p)
        except sqlite3.Error as e:
            raise JournalError(f"journal {p}: cannot write it: {e}") from None
        except OSError as e:
            raise JournalError(f"journal {p}: cannot create it: {e.strerror}") from None
        finally:
            for left in (tmp, *(tmp.with_name(tmp.name + x) for x in ("-wal", "-shm"))):
                with contextlib.suppress(FileNotFoundError):
                    left.unlink()
        if durable:
            _sync_dir(p.parent)
        try:
            con = cls._connect(p, durable)
        except sqlite3.Error as e:
            raise JournalError(f"journal {p}: cannot open it for writing: {e}") from None
        return cls(p, con, 0, check)

    @classmethod
    def reopen(cls, path: str | Path, seq: int, crc: int, durable: bool = False) -> Journal:
        """The journal :func:`read` checked, open for writing after its last row (``seq``,
        ``crc``: :attr:`Contents.seq`, :attr:`Contents.crc`)."""
        p = Path(path)
        try:
            con = cls._connect(p, durable)
        except sqlite3.Error as e:
            raise JournalError(f"journal {p}: cannot open it for writing: {e}") from None
        return cls(p, con, seq, crc)

    @staticmethod
    def _connect(p: Path, durable: bool) -> sqlite3.Connection:
        con = sqlite3.connect(p, isolation_level=None, check_same_thread=False)
        con.execute("PRAGMA journal_mode=WAL")
        con.execute(f"PRAGMA synchronous={'FULL' if durable else 'NORMAL'}")
        return con

    def write(self, rows: Iterable[tuple[int, int, int, int, float]]) -> None:
        """Append ``(kind, cell, value, at, t)`` rows in one transaction, committed (and with
        ``durable``, on the disk) when this returns."""
        seq = self._seq
        crc = self._crc
        out = []
        for kind, cell, value, at, t in rows:
            seq += 1
            crc = _crc(crc, seq, kind, cell, value, at, t)
            out.append((seq, kind, cell, value, at, t, crc))
        if not out:
            return
        con = self._con
        try:
            con.execute("BEGIN")
            con.executemany("INSERT INTO events VALUES (?, ?, ?, ?, ?, ?, ?)", out)
            con.execute("COMMIT")
        except sqlite3.IntegrityError:
            con.execute("ROLLBACK")
            raise JournalError(
                f"journal {self.path}: another process has written to it (one mission, one process)"
            ) from None
        except sqlite3.Error as e:
            if con.in_transaction:
                con.execute("ROLLBACK")
            raise JournalError(f"journal {self.path}: cannot write to it: {e}") from None
        self._seq = seq
        self._crc = crc

    def close(self) -> None:
        """Close the connection (SQLite folds the write-ahead log into the file)."""
        self._con.close()


class Contents(NamedTuple):
    """What :func:`read` found in a journal that passed every check."""

    version: str  #: the gridcover version that wrote it
    mission: dict[str, Any]  #: the mission's parameters
    durable: bool
    created: str
    events: list[Event]
    seq: int  #: the last row's seq (0: none)
    crc: int  #: the last row's chained crc


def read(path: str | Path) -> Contents:
    """Open the journal at ``path`` read-only and check all of it (the module docstring).

    Raises :class:`JournalError` (one line) for a missing file, a file that is not a
    readable SQLite database, a journal of another schema, a damaged row or parameters."""
    p = Path(path)
    if not p.is_file():
        raise JournalError(f"journal {p}: no such file")
    wal = p.with_name(p.name + "-wal")
    if p.stat().st_size == 0 and (not wal.exists() or wal.stat().st_size == 0):
        # what a process killed while making its journal left, before gridcover made them
        # whole under a temporary name: the mission never started
        raise JournalError(
            f"journal {p} is empty: its mission never started (remove it and start the "
            "mission again)"
        )
    try:
        con = sqlite3.connect(_uri(p), uri=True, isolation_level=None)
    except sqlite3.Error as e:
        raise JournalError(f"journal {p}: cannot open it: {e}") from None
    try:
        return _read(p, con)
    except sqlite3.Error as e:
        raise JournalError(f"journal {p}: not a readable gridcover journal ({e})") from None
    finally:
        con.close()


def _read(p: Path, con: sqlite3.Connection) -> Contents:
    ok = con.execute("PRAGMA quick_check").fetchall()
    if ok != [("ok",)]:
        first = str(ok[0][0]).splitlines()[0] if ok and ok[0] else "failed"
        raise JournalError(f"journal {p} is damaged (SQLite's check: {first})")
    tables = {r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type='table'")}
    if not {"meta", "events"} <= tables:
        raise JournalError(f"journal {p}: not a gridcover journal (no meta and events tables)")
    meta = dict(con.execute("SELECT key, value FROM meta").fetchall())
    if meta.get("schema") != SCHEMA:
        raise JournalError(
            f"journal {p}: format {meta.get('schema')!r}, this gridcover reads {SCHEMA!r}"
        )
    try:
        text = meta["mission"]
        check = int(meta["check"])
        version = meta["gridcover"]
        if zlib.crc32(text.encode()) != check:
            raise ValueError("the parameters fail their checksum")
        mission = json.loads(text)
        if not isinstance(mission, dict):
            raise ValueError("the parameters are not an object")
    except (KeyError, ValueError, TypeError) as e:
        raise JournalError(f"journal {p} is damaged: {e}") from None
    crc = check
    events: list[Event] = []
    rows: Sequence[Any] = con.execute(
        "SELECT seq, kind, cell, value, at, t, crc FROM events ORDER BY seq"
    ).fetchall()
    for n, row in enumerate(rows, 1):
        try:
            seq, kind, cell, value, at, t, stored = row
            ok_types = all(isinstance(v, int) for v in (seq, kind, cell, value, at, stored))
            if not ok_types or not isinstance(t, float):
                raise ValueError
            crc = _crc(crc, seq, kind, cell, value, at, t)
        except (ValueError, TypeError, struct.error):
            raise JournalError(f"journal {p} is damaged: record {n} is malformed") from None
        if seq != n or stored != crc or kind not in KINDS:
            raise JournalError(f"journal {p} is damaged: record {n} fails its check")
        events.append(Event(seq, kind, cell, value, at, t))
    return Contents(
        version,
        mission,
        meta.get("durable") == "1",
        meta.get("created", ""),
        events,
        len(events),
        crc,
    )
