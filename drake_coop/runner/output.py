"""Output folders of a run: replaced only when drake-coop wrote them, never anything else.

A run writes into a fresh temporary folder next to ``--out`` and renames it onto ``--out`` at
the end (:func:`prepare_output`, :func:`commit_output`), so a folder never mixes two runs. Every
folder a run writes holds the marker file :data:`MARKER`, which lists the files the run wrote;
a folder is replaced only when it is empty or holds that marker and nothing else than the
files it lists. Anything else (a folder of the user's files, even one holding a
``metrics.json``; a run folder the user added a file to) is refused with one line, and nothing
is deleted. The check is made again just before the replacement (the folder may have changed
during the run):

* a symlink is followed and its real target used (a dangling one is refused);
* the current folder, one of its ancestors, the home folder, the file-system root and the
  installed package (``drake_coop/`` and its models) are refused;
* the folder gets the mode of the user's umask (``mkdtemp`` alone would give 0700);
* no ``.tmp-``/``.old-`` folder survives an error, SIGINT or SIGTERM: the temporary folder is
  renamed onto ``--out`` or removed; only when the final rename itself fails (``--out`` a mount
  point, another file system) is the finished run kept in the temporary folder, named in the
  error. (A SIGKILL cannot be cleaned up after: its ``.<name>.tmp-*`` folder is left.)

:func:`safe_name` turns a scenario's ``name:`` into a file name (no path separators, no
``..``, no leading dot).
"""

from __future__ import annotations

import json
import os
import pathlib
import re
import shutil
import tempfile

from drake_coop.errors import ConfigError

__all__ = [
    "MARKER",
    "check_output",
    "commit_output",
    "discard_output",
    "prepare_output",
    "safe_name",
]

#: The file every run folder holds; only a folder with it (or an empty one) is replaced.
MARKER = ".drake-coop-run"

_UNSAFE = re.compile(r"[^A-Za-z0-9_.+-]+")


def safe_name(name) -> str:
    """``name`` as one file-name component: characters other than letters, digits, ``_.+-``
    become ``_``, leading dots and underscores are stripped (no hidden files, no ``..``), at
    most 100 characters; "scenario" when nothing is left."""
    s = _UNSAFE.sub("_", str(name)).lstrip("._")[:100]
    s = re.sub(r"\.{2,}", ".", s)
    return s or "scenario"


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _protected() -> list[tuple[pathlib.Path, str]]:
    import drake_coop

    pkg = pathlib.Path(drake_coop.__file__).resolve().parent
    return [(pkg, "the installed drake_coop package"), (pkg.parent / "models", "shipped models")]


def _is_within(path: pathlib.Path, root: pathlib.Path) -> bool:
    try:
        path.relative_to(root)
        return True
    except ValueError:
        return False


def resolve_out(out_dir, flag: str = "--out") -> pathlib.Path:
    """The real folder a run writes to: ``out_dir`` with symlinks followed.

    Raises:
        ConfigError: a dangling symlink, a file, the current folder or one of its ancestors,
            the home folder or root, or a folder inside the installed package.
    """
    given = pathlib.Path(out_dir).expanduser()
    if given.is_symlink() and not given.exists():
        raise ConfigError(
            f"{flag} {given}: a symlink to {os.readlink(given)}, which does not exist"
        )
    real = given.resolve()
    if real.exists() and not real.is_dir():
        raise ConfigError(f"{flag} {given}: exists and is not a folder")
    cwd = pathlib.Path.cwd().resolve()
    if _is_within(cwd, real):
        what = "the current folder" if real == cwd else f"an ancestor of the current folder {cwd}"
        raise ConfigError(f"{flag} {given}: is {what}; a run replaces its folder as a whole")
    if real == pathlib.Path(real.anchor) or real == pathlib.Path.home().resolve():
        raise ConfigError(f"{flag} {given}: is the home folder or the file-system root")
    for root, what in _protected():
        if _is_within(real, root):
            raise ConfigError(f"{flag} {given}: is inside {what} ({root}); choose another folder")
    return real


def _foreign(real: pathlib.Path) -> list[str]:
    """The entries of ``real`` a run did not write (all of them without a readable marker)."""
    entries = sorted(p.name for p in real.iterdir())
    try:
        listed = set(json.loads((real / MARKER).read_text()).get("files", []))
    except (OSError, ValueError, AttributeError):
        return entries
    if not (real / MARKER).is_file():
        return entries
    return [e for e in entries if e != MARKER and e not in listed]


def check_output(out_dir, flag: str = "--out") -> pathlib.Path:
    """The real folder of ``out_dir`` if a run may write it (see :func:`prepare_output`);
    nothing is created.

    Raises:
        ConfigError: as :func:`prepare_output`.
    """
    real = resolve_out(out_dir, flag)
    if real.is_dir() and any(real.iterdir()):
        foreign = _foreign(real)
        if foreign:
            marked = (real / MARKER).is_file()
            what = (
                f"holds files the run did not write ({', '.join(foreign[:3])})"
                if marked
                else f"was not written by drake-coop (no {MARKER} file; an older drake-coop "
                "run? delete it yourself)"
            )
            raise ConfigError(
                f"{flag} {out_dir}: the folder is not empty and {what}; nothing was deleted - "
                "choose a new or empty folder"
            )
    return real


def prepare_output(out_dir, *, flag: str = "--out") -> pathlib.Path:
    """Checks that ``out_dir`` can receive a run's outputs before anything is simulated and
    returns a fresh temporary folder next to it (renamed onto it by :func:`commit_output`,
    removed by :func:`discard_output`).

    ``out_dir`` may be absent, empty, or a folder drake-coop wrote (it holds :data:`MARKER`):
    it is replaced as a whole. Anything else is refused; nothing is deleted.

    Raises:
        ConfigError: see :func:`resolve_out`; a non-empty folder without the marker; a parent
            folder that cannot be written.
    """
    real = check_output(out_dir, flag)
    parent = real.parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
        tmp = pathlib.Path(tempfile.mkdtemp(prefix=f".{real.name}.tmp-", dir=parent))
    except OSError as err:
        raise ConfigError(f"{flag} {out_dir}: cannot write into {parent}: {err.strerror}") from None
    os.chmod(tmp, 0o777 & ~_umask())
    if real.exists() and not os.access(real, os.W_OK | os.X_OK):
        shutil.rmtree(tmp, ignore_errors=True)
        raise ConfigError(f"{flag} {out_dir}: the folder is not writable")
    _write_marker(tmp)
    return tmp


def _write_marker(folder: pathlib.Path) -> None:
    files = sorted(p.name for p in folder.iterdir() if p.name != MARKER)
    (folder / MARKER).write_text(json.dumps({"written_by": "drake-coop", "files": files}) + "\n")


def commit_output(tmp: pathlib.Path, out_dir) -> pathlib.Path:
    """Replaces ``out_dir`` (its real target) by the finished folder ``tmp``: the folder is
    checked again (:func:`check_output`: it may have changed during the run), then two renames,
    never a mix of an old and a new run. If the replacement fails, the previous folder is put
    back and the finished run stays in ``tmp``, named in the error. Returns the real folder.

    Raises:
        ConfigError: the folder now holds files no run wrote (the run is kept in ``tmp``).
        OSError: a rename failed (the message names ``tmp``).
    """
    _write_marker(tmp)
    try:
        real = check_output(out_dir)
    except ConfigError as err:
        raise ConfigError(f"{err}; the finished run is kept in {tmp}") from None
    old = None
    if real.exists():
        old = pathlib.Path(tempfile.mkdtemp(prefix=f".{real.name}.old-", dir=real.parent))
        os.rmdir(old)
        try:
            os.rename(real, old)
        except OSError as err:
            raise OSError(
                err.errno,
                f"{out_dir}: cannot be replaced ({err.strerror}); the finished run is "
                f"kept in {tmp}",
            ) from None
    try:
        os.rename(tmp, real)
    except OSError as err:
        if old is not None:
            os.rename(old, real)  # the previous run back in place
        raise OSError(
            err.errno,
            f"{out_dir}: cannot be written ({err.strerror}); the finished run is kept in {tmp}",
        ) from None
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)
    return real


def discard_output(tmp: pathlib.Path) -> None:
    """Removes an unfinished temporary folder."""
    shutil.rmtree(tmp, ignore_errors=True)
