"""Files: atomic writes, sets of files, output-path checks, and where the notebooks and data are.

The file contract (data/README.md, "The file contract"):

- ``atomic_write`` never leaves a half-written or empty file at the target: it is either the
  old file (or absent) or the complete new one. It writes a temporary sibling
  ``.NAME.PID.RANDOM.tmp`` (PID: the writer's process id) and renames it over the target.
  After an error, Ctrl-C or SIGTERM the temporary file is removed; after SIGKILL (or a power
  cut) it stays behind, and ``clean_leftovers`` (which every ``atomic_write`` calls on its
  folder) deletes it once its writer is gone. Readers ignore such names (``is_leftover``).
- ``write_set`` writes several files as one set: all of them are written to temporary names
  first, then, under a lock, the old manifest is removed, the files are renamed into place and
  a manifest naming the set and each file's sha256 is written last. A manifest may name
  ``parts``: sets in subfolders (by their set id) that belong with it, so that a set of sets
  (``reproduce --method both``) is complete only when every part is the one it names. ``is_complete`` and
  ``read_set`` treat a folder whose files do not match its manifest as incomplete. Two writers
  at once: the last complete set wins, never a mix; a run that fails before the renames
  leaves the older set whole.
- ``check_out_dir`` and ``check_out_file`` check an output path (the parent a folder, the
  folder writable, a file not a folder) before any computation, in one line naming the flag.
- ``exit_on_sigterm`` makes SIGTERM a clean exit (143) that runs every cleanup, as Ctrl-C does.
- ``fault`` is a test hook: ``DISCRETE_ACTIONS_FAULT=STAGE:ACTION`` pauses, raises or kills the
  process at a named stage, or has it signal itself half a second later (inside the compiled
  clustering), so that the tests can interrupt a write or a computation at a known point.
- ``signal_exit`` finds the Ctrl-C or SIGTERM inside an exception that wraps it (numba's
  ``SystemError: ... returned a result with an exception set``), so the CLI exits 130 or 143.

The notebooks and the shipped experience set live in the repository's ``notebooks/`` and
``data/``; a wheel carries them as ``discrete_actions._notebooks`` and ``discrete_actions._data``
(pyproject.toml). ``package_dir`` finds them either way.
"""

from __future__ import annotations

import contextlib
import errno
import hashlib
import importlib.resources
import json
import os
import re
import secrets
import signal
import sys
import time
from collections.abc import Callable, Iterator, Mapping
from pathlib import Path
from typing import BinaryIO

from .checks import DiscreteActionsError

# A temporary file of ``atomic_write``: ".NAME.PID.RANDOM.tmp".
_LEFTOVER = re.compile(r"^\.(?P<name>.+)\.(?P<pid>[0-9]+)\.(?P<rand>[0-9a-f]{8})\.tmp$")
SET_SCHEMA = "discrete-actions/set/1"
FAULT_ENV = "DISCRETE_ACTIONS_FAULT"  # test hook: STAGE:pause|raise|kill|interrupt|terminate
FAULT_DELAY = 0.5  # s: ``interrupt`` and ``terminate`` signal the process this long after the stage
_NAME_MAX = 255  # bytes in one path component (Linux, macOS)
_TMP_OVERHEAD = len(".") + len(".4194304.") + 8 + len(".tmp")  # what the temporary name adds


# -- the fault-injection hook (tests only) ----------------------------------------------------
def fault(stage: str) -> None:
    """The test hook: act if ``$DISCRETE_ACTIONS_FAULT`` is ``STAGE:ACTION`` for this stage.

    ``pause`` prints ``fault: paused at STAGE`` on stderr and waits for a signal (a test then
    sends SIGINT, SIGTERM or SIGKILL); ``raise`` raises OSError (a failure halfway); ``kill``
    sends the process SIGKILL; ``interrupt`` and ``terminate`` print ``fault: signal at STAGE``
    and send the process SIGINT or SIGTERM ``FAULT_DELAY`` seconds later from a thread, while
    the main thread goes on (into compiled code: the clustering). Unset (always, outside the
    tests), it does nothing.
    """
    value = os.environ.get(FAULT_ENV)
    if not value:
        return
    want, _, action = value.partition(":")
    if want != stage:
        return
    if action == "pause":
        print(f"fault: paused at {stage}", file=sys.stderr, flush=True)
        # Until a signal: its handler raises here, or, where ``_signals_deferred`` holds it back
        # (a set's renames), the pause ends once it is pending and the write goes on.
        while not _HELD:
            time.sleep(0.05)
    elif action == "raise":
        raise OSError(f"fault injected at {stage} ({FAULT_ENV})")
    elif action == "kill":
        os.kill(os.getpid(), signal.SIGKILL)
    elif action in ("interrupt", "terminate"):
        import threading

        sig = signal.SIGINT if action == "interrupt" else signal.SIGTERM
        print(f"fault: signal at {stage}", file=sys.stderr, flush=True)
        timer = threading.Timer(FAULT_DELAY, os.kill, (os.getpid(), sig))
        timer.daemon = True
        timer.start()
    else:
        raise DiscreteActionsError(
            f"{FAULT_ENV} must be STAGE:pause, STAGE:raise, STAGE:kill, STAGE:interrupt or STAGE:terminate, "
            f"got {value!r}"
        )


# -- signals ----------------------------------------------------------------------------------
def _terminate(signum: int, frame: object) -> None:
    raise SystemExit(128 + signum)


def signal_exit(e: BaseException) -> int | None:
    """The exit code of the signal behind ``e`` (130 for Ctrl-C, 128 + n for a signal that
    ``exit_on_sigterm`` turned into SystemExit), or None if no signal is behind it.

    Compiled code (numba) that is interrupted returns with the KeyboardInterrupt set, and
    numba raises ``SystemError: ... returned a result with an exception set`` from it: the
    signal is the exception's cause (or context)."""
    seen: set[int] = set()
    cur: BaseException | None = e
    while cur is not None and id(cur) not in seen:
        seen.add(id(cur))
        if isinstance(cur, KeyboardInterrupt):
            return 128 + signal.SIGINT
        if isinstance(cur, SystemExit) and isinstance(cur.code, int) and cur.code > 128:
            return cur.code
        cur = cur.__cause__ or cur.__context__
    return None


def exit_on_sigterm() -> None:
    """Make SIGTERM exit with 143 (128 + 15) the way Ctrl-C exits with 130: by raising in the
    main thread, so that every ``finally`` and ``atomic_write``'s cleanup runs and no partial
    file is left. Call it once at the start of the command line's ``main``; outside the main
    thread (where Python cannot set handlers) it does nothing."""
    import threading

    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGTERM, _terminate)


# -- atomic writes ----------------------------------------------------------------------------
def is_leftover(name: str) -> bool:
    """Is ``name`` the temporary file of an ``atomic_write`` (``.NAME.PID.RANDOM.tmp``)?

    Readers that list a folder skip such names: they are never a result."""
    return _LEFTOVER.match(name) is not None


def _pid_alive(pid: int) -> bool:
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True  # another user's process: alive
    except OverflowError:
        return False  # no such pid can exist
    return True


def clean_leftovers(folder: str | os.PathLike) -> list[Path]:
    """Delete the temporary files of writers that are gone (killed mid-write); return them.

    A leftover whose PID is a live process (another writer, right now) is left alone; so is
    every other file. A folder that cannot be listed has nothing to clean."""
    folder = Path(folder)
    removed: list[Path] = []
    try:
        names = os.listdir(folder)
    except OSError:
        return removed
    for name in names:
        m = _LEFTOVER.match(name)
        if m is None or _pid_alive(int(m["pid"])):
            continue
        path = folder / name
        with contextlib.suppress(FileNotFoundError):  # another cleaner got there first
            if path.is_file() and not path.is_symlink():
                path.unlink()
                removed.append(path)
    return removed


def _temp_path(path: Path) -> tuple[int, Path]:
    """Create the temporary sibling ``.NAME.PID.RANDOM.tmp`` of ``path`` (exclusively)."""
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0) | getattr(os, "O_NOFOLLOW", 0)
    for _ in range(100):
        tmp = path.parent / f".{path.name}.{os.getpid()}.{secrets.token_hex(4)}.tmp"
        try:
            umask = os.umask(0)
            os.umask(umask)
            return os.open(tmp, flags, 0o666 & ~umask), tmp
        except FileExistsError:
            continue
    raise FileExistsError(errno.EEXIST, "no free temporary name", str(path))  # pragma: no cover


@contextlib.contextmanager
def atomic_write(path: str | os.PathLike) -> Iterator[BinaryIO]:
    """Open a temporary file for writing bytes; on success it replaces ``path``.

    The temporary file ``.NAME.PID.RANDOM.tmp`` is removed whatever stops the write (an error,
    Ctrl-C, SIGTERM with ``exit_on_sigterm``). Leftovers of killed writers in the same folder
    are deleted first (``clean_leftovers``)."""
    path = Path(path)
    clean_leftovers(path.parent)
    fd, tmp = _temp_path(path)
    try:
        with os.fdopen(fd, "wb") as f:
            yield f
            f.flush()
            os.fsync(f.fileno())
        fault("write")
        os.replace(tmp, path)
    except BaseException:
        # Whatever stopped us (an error, Ctrl-C, SIGTERM), never leave the temporary file behind.
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def write_text(path: str | os.PathLike, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    with atomic_write(path) as f:
        f.write(text.encode("utf-8"))
    return Path(path)


# -- output-path checks -----------------------------------------------------------------------
def _short(text: str) -> str:
    """A path short enough for one line."""
    return text if len(text) <= 160 else f"{text[:100]}...{text[-40:]}"


def _why(e: OSError) -> str:
    if isinstance(e, PermissionError):
        return "permission denied"
    if e.errno == errno.ENAMETOOLONG:
        return "the name is too long"
    if e.errno == errno.EROFS:
        return "read-only file system"
    return e.strerror or type(e).__name__


def describe_os_error(e: OSError) -> str:
    """An OSError as one line: what failed, on which path, and why (the command line's
    message for a write that fails after the checks, e.g. a full disk)."""
    where = " and ".join(repr(_short(str(f))) for f in (e.filename, e.filename2) if f is not None)
    why = _why(e)
    if e.errno == errno.ENOSPC:
        why = "no space left on the device"
    elif e.errno == errno.EDQUOT:
        why = "disk quota exceeded"
    return f"cannot write {where}: {why}" if where else f"{why} ({type(e).__name__})"


def _probe(folder: Path, flag: str, value: str, name: str = "probe") -> None:
    """Write and delete a temporary file in ``folder``: the one sure test that it is writable
    (root may write in a read-only folder, nobody in /proc)."""
    try:
        fd, tmp = _temp_path(folder / name)
    except OSError as e:
        # ENOENT in a folder that exists: a virtual file system (/proc, /sys) that makes no files
        why = "the system makes no files there" if isinstance(e, FileNotFoundError) else _why(e)
        shown = f"{flag} {_short(value)!r}"
        raise DiscreteActionsError(f"{shown}: cannot write in {_short(str(folder))!r} ({why})") from None
    os.close(fd)
    with contextlib.suppress(FileNotFoundError):
        os.unlink(tmp)


def _check_name(flag: str, value: str, path: Path) -> None:
    if value == "":
        raise DiscreteActionsError(f"{flag} must be a path, got an empty string")
    if "\0" in value:
        raise DiscreteActionsError(f"{flag} must be a path without NUL characters, got {_short(value)!r}")
    for part in path.parts:
        if len(os.fsencode(part)) > _NAME_MAX - _TMP_OVERHEAD:
            raise DiscreteActionsError(
                f"{flag} {_short(value)!r}: the name {part[:20]!r}... is too long "
                f"(at most {_NAME_MAX - _TMP_OVERHEAD} bytes per name)"
            )


def _stat(path: Path) -> os.stat_result | None:
    """``os.stat`` or None if nothing is there; other errors propagate."""
    try:
        return os.stat(path)
    except (FileNotFoundError, NotADirectoryError):
        return None


def check_out_dir(path: str | os.PathLike, flag: str = "--out") -> Path:
    """``path`` as a Path if the package can write its files in it: an existing writable
    folder, or one that can be created (its nearest existing ancestor a writable folder).

    Call it before computing, so that a bad ``--out`` fails in one line at once, not after the
    work. Nothing is created."""
    value = os.fspath(path)
    p = Path(value)
    _check_name(flag, value, p)
    try:
        st = _stat(p)
        if st is not None:
            if not os.path.isdir(p):
                raise DiscreteActionsError(f"{flag} {_short(value)!r} exists and is not a folder")
            _probe(p, flag, value)
            return p
        parent = p.absolute().parent
        while _stat(parent) is None and parent != parent.parent:
            parent = parent.parent
        if not parent.is_dir():
            raise DiscreteActionsError(
                f"{flag} {_short(value)!r} cannot be created: {_short(str(parent))!r} is a file, not a folder"
            )
        _probe(parent, flag, value)
    except OSError as e:
        raise DiscreteActionsError(f"{flag} {_short(value)!r}: {_why(e)}") from None
    return p


def check_out_file(path: str | os.PathLike, flag: str = "--out", suffix: str | None = None) -> Path:
    """``path`` as a Path if a file can be written there atomically: the suffix ``suffix``
    (if given), not a folder, in an existing writable folder. Call it before computing."""
    value = os.fspath(path)
    p = Path(value)
    _check_name(flag, value, p)
    if suffix is not None and p.suffix != suffix:
        raise DiscreteActionsError(f"{flag} must end in {suffix}, got {_short(value)!r}")
    try:
        if os.path.isdir(p):
            raise DiscreteActionsError(f"{flag} {_short(value)!r} is a folder; a file must go there")
        parent = p.parent
        st = _stat(parent)
        if st is None:
            raise DiscreteActionsError(f"{flag} {_short(value)!r}: the folder {_short(str(parent))!r} does not exist")
        if not parent.is_dir():
            raise DiscreteActionsError(f"{flag} {_short(value)!r}: {_short(str(parent))!r} is a file, not a folder")
        _probe(parent, flag, value, p.name)
    except OSError as e:
        raise DiscreteActionsError(f"{flag} {_short(value)!r}: {_why(e)}") from None
    return p


# -- sets of files ----------------------------------------------------------------------------
Content = bytes | Callable[[BinaryIO], object]


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def _check_set_name(name: object, manifest_name: str) -> str:
    if not isinstance(name, str) or not name or name != Path(name).name or name in (".", ".."):
        raise DiscreteActionsError(f"a set's file names must be plain file names, got {name!r}")
    if name.startswith(".") or name == manifest_name:
        raise DiscreteActionsError(f"a set's file names must not start with '.' or be {manifest_name!r}, got {name!r}")
    return name


_HELD: list[int] = []  # the signals ``_signals_deferred`` is holding back, in order


@contextlib.contextmanager
def _signals_deferred() -> Iterator[None]:
    """Hold Ctrl-C and SIGTERM back while a set's files are renamed into place, so that a
    signal there lands after the manifest: the set then appears whole, and the process exits
    (130, 143) right after. Python runs signal handlers in the main thread only, so this swaps
    them there (blocking the signal would not do: another thread, numba's or BLAS's, would take
    it); elsewhere nothing is held back."""
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    held = (signal.SIGINT, signal.SIGTERM)
    old = {s: signal.signal(s, lambda signum, frame: _HELD.append(signum)) for s in held}
    try:
        yield
    finally:
        for s, handler in old.items():
            signal.signal(s, handler)
        if _HELD:
            signum = _HELD[0]
            _HELD.clear()
            signal.raise_signal(signum)  # handled now, by the handler it was meant for


@contextlib.contextmanager
def _lock(folder: Path, manifest_name: str) -> Iterator[None]:
    """An exclusive lock on the folder's set (released when the process dies, even by SIGKILL)."""
    import fcntl

    fd = os.open(folder / f".{manifest_name}.lock", os.O_RDWR | os.O_CREAT | getattr(os, "O_CLOEXEC", 0), 0o666)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)  # closing releases the lock


def read_manifest(folder: str | os.PathLike, manifest_name: str = "MANIFEST.json") -> dict | None:
    """The folder's manifest as written by ``write_set``, or None if there is none or it is not
    one (unreadable, not JSON, another schema). Says nothing about the files: see ``read_set``."""
    path = Path(folder) / manifest_name
    try:
        if path.stat().st_size > 1 << 20:
            return None
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError, RecursionError):
        return None
    if not isinstance(doc, dict) or doc.get("schema") != SET_SCHEMA or not isinstance(doc.get("set"), str):
        return None
    files = doc.get("files")
    if not isinstance(files, dict) or not all(
        isinstance(k, str) and isinstance(v, str) and is_plain(k, manifest_name) for k, v in files.items()
    ):
        return None
    return doc


def check_own_set(folder: str | os.PathLike, command: str, flag: str = "--out") -> None:
    """Refuse a folder whose set another command wrote (``reproduce --out`` over ``plan``'s
    results): replacing that set would delete the other command's files. Call it before the work."""
    doc = read_manifest(folder)
    other = None if doc is None else doc.get("command")
    if other is not None and other != command:
        raise DiscreteActionsError(
            f"{flag} {_short(os.fspath(folder))!r} holds the results of {other!r} (MANIFEST.json); "
            f"{command} would replace them: choose another folder"
        )


def is_plain(name: str, manifest_name: str = "MANIFEST.json") -> bool:
    """Is ``name`` a file name a set may hold (no folder, not hidden, not the manifest)?"""
    try:
        _check_set_name(name, manifest_name)
    except DiscreteActionsError:
        return False
    return True


def read_set(folder: str | os.PathLike, manifest_name: str = "MANIFEST.json") -> dict:
    """The manifest of the complete set in ``folder``: ``{"set", "files": {name: sha256}, ...}``.

    Raises if there is no manifest or a file it names is missing or differs from its sha256
    (a set being written, or one whose writer was killed halfway): such a set is incomplete."""
    folder = Path(folder)
    doc = read_manifest(folder, manifest_name)
    if doc is None:
        raise DiscreteActionsError(f"{str(folder)!r} holds no complete set of results (no valid {manifest_name})")
    for name, digest in doc["files"].items():
        try:
            ok = _sha256(folder / name) == digest
        except OSError:
            ok = False
        if not ok:
            raise DiscreteActionsError(
                f"{str(folder)!r} holds an incomplete set: {name} is missing or does not match {manifest_name}"
            )
    parts = doc.get("parts", {})  # sets in subfolders that belong with this one (reproduce --method both)
    if not isinstance(parts, dict):
        raise DiscreteActionsError(f"{str(folder)!r}: {manifest_name} has malformed parts")
    for name, set_id in parts.items():
        part = read_manifest(folder / name, manifest_name) if is_plain(name, manifest_name) else None
        if part is None or part["set"] != set_id or not is_complete(folder / name, manifest_name):
            raise DiscreteActionsError(
                f"{str(folder)!r} holds an incomplete set: its part {name}/ is not the complete set it names"
            )
    return doc


def is_complete(folder: str | os.PathLike, manifest_name: str = "MANIFEST.json") -> bool:
    """Does ``folder`` hold a complete set: a manifest whose every file is there, unchanged?"""
    try:
        read_set(folder, manifest_name)
    except DiscreteActionsError:
        return False
    return True


def write_set(
    folder: str | os.PathLike,
    files: Mapping[str, Content],
    manifest_name: str = "MANIFEST.json",
    info: Mapping[str, object] | None = None,
) -> list[Path]:
    """Write ``files`` (name -> bytes, or a function that writes to a binary file) into
    ``folder`` as one set; return the paths written, the manifest last.

    Every file is first written whole to a temporary name beside its target; then, holding the
    folder's lock, the old manifest is removed, the new files are renamed into place, the old
    set's files that the new one lacks are deleted (only those its manifest names: never a file
    the package did not write), and the manifest (``{"schema", "set", "files": {name:
    sha256}}`` and ``info``) is written last, atomically. A failure before the renames leaves
    the older set whole; one during them (SIGKILL) leaves files that do not match any
    manifest, which ``is_complete`` reports as incomplete (Ctrl-C and SIGTERM are held back
    during the renames, so they never do that). Concurrent writers take turns at the
    renames, so the last complete set wins and sets never mix. ``folder`` is created if needed;
    a target that is a folder is an error before anything is written.
    """
    folder = Path(folder)
    names = [_check_set_name(n, manifest_name) for n in files]
    for name in [*names, manifest_name]:
        if (folder / name).is_dir():
            raise DiscreteActionsError(f"cannot write {name} in {str(folder)!r}: a folder of that name is in the way")
    folder.mkdir(parents=True, exist_ok=True)
    clean_leftovers(folder)
    staged: dict[str, Path] = {}
    digests: dict[str, str] = {}
    try:
        for name in names:
            fd, tmp = _temp_path(folder / name)
            staged[name] = tmp
            with os.fdopen(fd, "wb") as f:
                content = files[name]
                if isinstance(content, (bytes, bytearray, memoryview)):
                    f.write(content)
                else:
                    content(f)
                f.flush()
                os.fsync(f.fileno())
            digests[name] = _sha256(tmp)
            fault("set-staged")
        doc = dict(info or {}) | {"schema": SET_SCHEMA, "set": secrets.token_hex(8), "files": digests}
        with _lock(folder, manifest_name), _signals_deferred():
            old = read_manifest(folder, manifest_name)
            with contextlib.suppress(FileNotFoundError):
                os.unlink(folder / manifest_name)
            for i, name in enumerate(names):
                os.replace(staged.pop(name), folder / name)
                if i == 0:
                    fault("set-replacing")
            for name in (old or {}).get("files", {}):
                if name not in digests:
                    with contextlib.suppress(FileNotFoundError):
                        os.unlink(folder / name)
            write_text(folder / manifest_name, json.dumps(doc, indent=2, sort_keys=True) + "\n")
    except BaseException:
        for tmp in staged.values():
            with contextlib.suppress(FileNotFoundError):
                os.unlink(tmp)
        raise
    return [folder / n for n in names] + [folder / manifest_name]


PACKAGE_DIRS = {"notebooks": "notebooks", "data": "data", "study": "docs/study", "docs": "docs"}  # as in pyproject.toml


def package_dir(name: str) -> Path:
    """The folder of the package's ``notebooks``, ``data``, ``study`` (the committed study
    results notebook 10 reads) or ``docs`` (the method notes the course copies as pages):
    inside an installed wheel, or in the source checkout this module
    belongs to (an editable install)."""
    if name not in PACKAGE_DIRS:
        raise DiscreteActionsError(f"name must be one of {', '.join(map(repr, PACKAGE_DIRS))}, got {name!r}")
    try:
        return Path(str(importlib.resources.files(f"discrete_actions._{name}")))
    except ModuleNotFoundError:
        return Path(__file__).resolve().parents[1] / PACKAGE_DIRS[name]
