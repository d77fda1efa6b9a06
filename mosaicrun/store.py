"""The sweep store: one checksummed file per finished task, safe to share and to kill.

Layout of a store folder ``DIR``::

    DIR/store.json                 marks the folder as a store (format and version)
    DIR/sweeps/<sweep id>.json     one manifest per sweep: function, seed, every task
    DIR/tasks/<key>.json           a finished task (its parameters, seed and result)
    DIR/tasks/<key>.failed.json    a task that raised: its one-line error and traceback
    DIR/claims/<key>.lock          exists only while some runner computes that task

A task's ``key`` is a hash of (function's qualified name, canonical parameters,
task seed, package version), so a new version of the toolkit never reuses old
results. Every file is written under a temporary name in the same folder and
renamed, so a reader sees a whole file or none. A task file holds the SHA-256 of
its record; one that is truncated or altered is detected on reading, reported with
a :class:`StoreWarning` naming it, deleted and recomputed.

Two runners (processes, possibly on different machines sharing the folder) may use
one store at once: before computing a task a runner takes a POSIX record lock on
its claim file, which the operating system releases when the runner dies, however
it dies, so there are no stale locks to time out. A runner that finds a task
claimed waits for the other runner's result instead of computing it again. Where
``fcntl`` is missing (Windows) runners do not lock: they may then compute a task
twice, but the store still never holds a partial or mixed file.

The format is JSON only, with arrays as base64 ``.npy`` read with
``allow_pickle=False`` (see :mod:`mosaicrun._codec`): reading a store runs no code.
"""

from __future__ import annotations

import errno
import json
import os
import secrets
import socket
import warnings
from dataclasses import dataclass, field
from pathlib import Path

from globalchart._io import read_text_bounded
from globalchart.errors import MosaicInputError

from ._codec import canonical_json, decode_json, digest

try:  # POSIX record locks; released by the kernel when the holder dies
    import fcntl
except ImportError:  # pragma: no cover - Windows
    fcntl = None

__all__ = ["SweepStore", "StoreWarning", "TaskStatus", "SweepStatus", "task_key"]

FORMAT = "convex-mosaics sweep store"
FORMAT_VERSION = 1
_PREFIX = '{"sha256":"'
_MIDDLE = '","record":'
_MARKER_BYTES = 4096
#: what a store folder holds at its top (no other output of a run may be one of them)
STORE_PARTS = ("store.json", "tasks", "claims", "sweeps")
_HOST = socket.gethostname().replace("~", "-")


class StoreWarning(UserWarning):
    """Something in a store was damaged and is being repaired (the message names the file)."""


def task_key(function: str, params_json: str, seed: int, version: str) -> str:
    """The store key of one task: 32 hex digits of a SHA-256.

    Examples
    --------
    >>> task_key("pkg.mod:f", '{"n":3}', 7, "0.1.0") == task_key("pkg.mod:f", '{"n":3}', 7, "0.1.0")
    True
    >>> task_key("pkg.mod:f", '{"n":3}', 7, "0.1.0") == task_key("pkg.mod:f", '{"n":3}', 7, "0.2.0")
    False
    """
    text = canonical_json({"function": function, "params": json.loads(params_json),
                           "seed": int(seed), "version": version})
    return digest(text)[:32]


def _pid_alive(pid: int) -> bool:
    if os.name == "nt":  # os.kill(pid, 0) would terminate the process there: assume it lives
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


@dataclass
class _Claim:
    key: str
    path: Path | None
    fd: int | None


@dataclass(frozen=True)
class TaskStatus:
    """One task of a sweep as the store sees it: ``state`` is done, failed, pending or corrupt."""

    index: int
    key: str
    seed: int
    params: dict
    state: str
    error: str | None = None


@dataclass(frozen=True)
class SweepStatus:
    """A sweep manifest with the state of each of its tasks."""

    sweep_id: str
    function: str
    version: str
    seed: int
    desc: str
    tasks: tuple = field(default_factory=tuple)

    def count(self, state: str) -> int:
        return sum(t.state == state for t in self.tasks)


class SweepStore:
    """A store folder (created if missing). See the module docstring for the layout.

    Examples
    --------
    >>> import tempfile
    >>> store = SweepStore(Path(tempfile.mkdtemp()) / "s")
    >>> store.write_done("ab" * 16, {"key": "ab" * 16, "status": "done", "result": {"x": 1}})
    >>> store.load_done("ab" * 16)["result"]
    {'x': 1}
    """

    def __init__(self, path, *, create: bool = True):
        self.path = Path(path)
        self.tasks_dir = self.path / "tasks"
        self.claims_dir = self.path / "claims"
        self.sweeps_dir = self.path / "sweeps"
        marker = self.path / "store.json"
        if self.path.exists() and not self.path.is_dir():
            raise MosaicInputError(f"sweep store {self.path} is a file, not a folder; pick another --store")
        if marker.exists():  # checked before anything is created, so a bad folder is left as it was
            try:
                info = json.loads(read_text_bounded(marker, max_bytes=_MARKER_BYTES, what="store marker"))
            except (OSError, ValueError):  # MosaicInputError (too big, not text) is a ValueError too
                info = {}
            if not isinstance(info, dict) or info.get("format") != FORMAT:
                raise MosaicInputError(f"{marker} does not describe a sweep store")
            if info.get("format_version") != FORMAT_VERSION:
                raise MosaicInputError(f"sweep store {self.path} has format version "
                                       f"{info.get('format_version')}; this toolkit reads {FORMAT_VERSION}")
        elif not create:
            raise MosaicInputError(f"{self.path} is not a sweep store (no store.json in it)")
        # a folder holding only a store's own parts is one being created by a concurrent runner
        elif self.path.is_dir() and any(p.name not in STORE_PARTS and not p.name.startswith(".tmp~")
                                        for p in self.path.iterdir()):
            raise MosaicInputError(f"{self.path} is not a sweep store and not empty; "
                                   "give --store a new or empty folder")
        if not create:
            return
        try:
            for d in (self.tasks_dir, self.claims_dir, self.sweeps_dir):
                d.mkdir(parents=True, exist_ok=True)
            if not marker.exists():
                self._write(marker, canonical_json({"format": FORMAT, "format_version": FORMAT_VERSION}) + "\n")
        except OSError as exc:
            raise MosaicInputError(f"cannot create sweep store {self.path}: {exc.strerror or exc}") from None

    # -- files -------------------------------------------------------------------------------
    def done_path(self, key: str) -> Path:
        return self.tasks_dir / f"{key}.json"

    def failed_path(self, key: str) -> Path:
        return self.tasks_dir / f"{key}.failed.json"

    def claim_path(self, key: str) -> Path:
        return self.claims_dir / f"{key}.lock"

    def _write(self, path: Path, text: str) -> None:
        """Write ``text`` under a temporary name beside ``path``, then rename it onto ``path``.

        No fsync: a killed process loses nothing the kernel already has, and after a
        power cut a file the disk did not get whole fails its checksum and is recomputed,
        so syncing each file (milliseconds each on a busy disk) would buy nothing.
        """
        tmp = path.with_name(f".tmp~{os.getpid()}~{secrets.token_hex(4)}~{_HOST}~{path.name}")
        try:
            with open(tmp, "w", encoding="utf-8") as fh:
                fh.write(text)
            os.replace(tmp, path)
        except BaseException:
            try:
                os.unlink(tmp)
            except OSError:
                pass
            raise

    @staticmethod
    def _seal(record: dict, result_json: str | None = None) -> str:
        body = canonical_json(record, where="record")
        if result_json is not None:  # already canonical (encoded by the worker): splice it in
            body = f'{body[:-1]},"result":{result_json}}}'
        return f"{_PREFIX}{digest(body)}{_MIDDLE}{body}}}\n"

    @staticmethod
    def _unseal(text: str) -> dict | None:
        """The record of a sealed file, or None when the file is truncated or altered."""
        head = len(_PREFIX) + 64 + len(_MIDDLE)
        if (len(text) < head + 3 or not text.startswith(_PREFIX) or text[head - len(_MIDDLE):head] != _MIDDLE
                or not text.endswith("}\n")):
            return None
        body = text[head:-2]
        if digest(body) != text[len(_PREFIX):len(_PREFIX) + 64]:
            return None
        try:
            return decode_json(body)
        except Exception:  # noqa: BLE001 - a hostile or damaged file must not crash the reader
            return None

    def _read(self, path: Path, *, repair: bool) -> dict | None:
        try:
            raw = path.read_bytes()
        except FileNotFoundError:
            return None
        try:
            record = self._unseal(raw.decode("utf-8"))
        except UnicodeDecodeError:
            record = None
        if record is None:
            if repair:
                warnings.warn(f"sweep store: {path} is truncated or corrupt (its checksum or content "
                              "does not hold); deleting it, the task will be recomputed",
                              StoreWarning, stacklevel=3)
                try:
                    os.unlink(path)
                except FileNotFoundError:
                    pass
            return None
        return record

    def load_done(self, key: str, *, repair: bool = True) -> dict | None:
        """The record of a finished task, or None (a damaged file is reported and, if ``repair``, deleted)."""
        return self._read(self.done_path(key), repair=repair)

    def is_corrupt(self, key: str) -> bool:
        return self.done_path(key).exists() and self.load_done(key, repair=False) is None

    def load_failed(self, key: str) -> dict | None:
        return self._read(self.failed_path(key), repair=False)

    def write_done(self, key: str, record: dict, *, result_json: str | None = None) -> None:
        """Store a finished task and drop any earlier failure of it.

        ``result_json`` is the result as canonical JSON, when the caller has it already.
        """
        self._write(self.done_path(key), self._seal(record, result_json))
        try:
            os.unlink(self.failed_path(key))
        except FileNotFoundError:
            pass

    def write_failed(self, key: str, record: dict) -> None:
        if self.done_path(key).exists():  # another runner finished it meanwhile: keep the result
            return
        self._write(self.failed_path(key), self._seal(record))

    # -- sweeps ------------------------------------------------------------------------------
    def write_sweep(self, manifest: dict) -> str:
        """Record a sweep's manifest (idempotent); return its id."""
        keys = [t["key"] for t in manifest["tasks"]]
        sweep_id = digest(canonical_json([manifest["function"], manifest["version"], manifest["seed"], keys]))[:16]
        path = self.sweeps_dir / f"{sweep_id}.json"
        text = self._seal(manifest)
        try:
            same = path.read_text(encoding="utf-8") == text
        except (OSError, UnicodeDecodeError):
            same = False
        if not same:
            self._write(path, text)
        return sweep_id

    def sweeps(self) -> list[tuple[str, dict]]:
        out = []
        for path in sorted(self.sweeps_dir.glob("*.json")):
            manifest = self._read(path, repair=False)
            if manifest is None:
                warnings.warn(f"sweep store: manifest {path} is corrupt; rerun its sweep to rewrite it",
                              StoreWarning, stacklevel=2)
                continue
            out.append((path.stem, manifest))
        return out

    def status(self) -> list[SweepStatus]:
        """Every sweep of the store with the state of each task (reads, never repairs)."""
        out = []
        for sweep_id, m in self.sweeps():
            tasks = []
            for i, t in enumerate(m["tasks"]):
                key, error = t["key"], None
                if self.done_path(key).exists():
                    state = "done" if self.load_done(key, repair=False) is not None else "corrupt"
                elif self.failed_path(key).exists():
                    rec = self.load_failed(key)
                    state, error = "failed", (rec or {}).get("error", "(failure record is corrupt)")
                else:
                    state = "pending"
                tasks.append(TaskStatus(i, key, t["seed"], t["params"], state, error))
            out.append(SweepStatus(sweep_id, m["function"], m["version"], m["seed"], m.get("desc", ""),
                                   tuple(tasks)))
        return out

    # -- claims ------------------------------------------------------------------------------
    def claim(self, key: str) -> _Claim | None:
        """Lock ``key`` for this process, or None if another live runner holds it."""
        if fcntl is None:  # pragma: no cover - no locking available
            return _Claim(key, None, None)
        path = self.claim_path(key)
        for _ in range(5):
            fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.lockf(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as exc:
                os.close(fd)
                if exc.errno in (errno.EACCES, errno.EAGAIN):
                    return None
                raise
            try:  # the holder before us may have released and unlinked it meanwhile
                same = os.fstat(fd).st_ino == os.stat(path).st_ino
            except FileNotFoundError:
                same = False
            if same:  # left empty: freeing a data block on unlink is slow on some disks (discard)
                return _Claim(key, path, fd)
            os.close(fd)
        return None

    def release(self, claim: _Claim) -> None:
        if claim.fd is None:
            return
        try:
            os.unlink(claim.path)  # before unlocking, so a waiter re-checks and sees the result
        except FileNotFoundError:
            pass
        os.close(claim.fd)
        claim.fd = None

    # -- housekeeping ------------------------------------------------------------------------
    def clean_stale(self) -> dict:
        """Remove temporary files of dead runners on this host and claim files nobody holds."""
        removed = {"temporary": 0, "claims": 0}
        for d in (self.tasks_dir, self.sweeps_dir, self.path):
            for path in d.glob(".tmp~*"):
                parts = path.name.split("~")
                try:
                    pid, host = int(parts[1]), parts[3]
                except (IndexError, ValueError):
                    continue
                if host == _HOST and not _pid_alive(pid):
                    try:
                        os.unlink(path)
                        removed["temporary"] += 1
                    except FileNotFoundError:
                        pass
        for path in self.claims_dir.glob("*.lock"):
            claim = self.claim(path.stem)
            if claim is not None:
                self.release(claim)
                removed["claims"] += 1
        return removed

    def remove_failed(self) -> int:
        """Delete every failure record (the tasks become pending); return how many."""
        n = 0
        for path in self.tasks_dir.glob("*.failed.json"):
            try:
                os.unlink(path)
                n += 1
            except FileNotFoundError:
                pass
        return n
