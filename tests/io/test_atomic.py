"""All-or-nothing saves: failures before and during the commit, kills, leftovers, signals."""

import errno
import os
import signal
import stat
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from laughsynth.errors import InputError
from laughsynth.io.atomic import (
    Terminated,
    atomic_paths,
    recover,
    replace_directory,
    terminate_as_exception,
)

NAMES = ("laugh.fap", "laugh.bap", "laugh.wav")
ROOT = Path(__file__).resolve().parents[2]


def old_outputs(folder: Path) -> dict:
    contents = {name: f"old {name}\n".encode() for name in NAMES}
    for name, data in contents.items():
        (folder / name).write_bytes(data)
    return contents


def new_contents() -> dict:
    return {name: f"new {name}\n".encode() for name in NAMES}


def contents(folder: Path) -> dict:
    return {name: (folder / name).read_bytes() for name in NAMES if (folder / name).exists()}


def write_new(temps) -> None:
    for temp, (_name, data) in zip(temps, new_contents().items()):
        Path(temp).write_bytes(data)


def save_new(folder: Path) -> None:
    with atomic_paths([folder / n for n in NAMES]) as temps:
        write_new(temps)


def listing(folder: Path) -> list:
    return sorted(os.listdir(folder))


def failing_on_call(real, n: int, exc: BaseException):
    """A stand-in for ``real`` that raises ``exc`` on its n-th call (1-based)."""
    calls = []

    def wrapper(*args, **kwargs):
        calls.append(args)
        if len(calls) == n:
            raise exc
        return real(*args, **kwargs)

    return wrapper


def no_links(*args, **kwargs):
    raise PermissionError(errno.EPERM, os.strerror(errno.EPERM))


def test_success_replaces_all_and_leaves_ordinary_files_only(tmp_path):
    old_outputs(tmp_path)
    (tmp_path / "notes.txt").write_text("mine")
    save_new(tmp_path)
    assert contents(tmp_path) == new_contents()
    assert listing(tmp_path) == sorted([*NAMES, "notes.txt"])
    mask = os.umask(0)
    os.umask(mask)
    for name in NAMES:  # not the 0600 of a private temporary file
        assert stat.S_IMODE((tmp_path / name).stat().st_mode) == 0o666 & ~mask


def test_missing_folders_are_made_and_removed_again_on_failure(tmp_path):
    deep = tmp_path / "a" / "b"
    with pytest.raises(RuntimeError, match="boom"), atomic_paths([deep / "x.fap"]) as (temp,):
        temp.write_text("half")
        raise RuntimeError("boom")
    assert listing(tmp_path) == []
    with atomic_paths([deep / "x.fap"]) as (temp,):
        temp.write_text("whole")
    assert (deep / "x.fap").read_text() == "whole" and listing(deep) == ["x.fap"]


@pytest.mark.parametrize("exc", [RuntimeError("boom"), KeyboardInterrupt(), Terminated(15)])
def test_failure_in_the_block_keeps_the_old_files(tmp_path, exc):
    old = old_outputs(tmp_path)
    with pytest.raises(type(exc)), atomic_paths([tmp_path / n for n in NAMES]) as temps:
        Path(temps[0]).write_bytes(b"partial")
        raise exc
    assert contents(tmp_path) == old and listing(tmp_path) == sorted(NAMES)


@pytest.mark.parametrize("use_links", [True, False])
@pytest.mark.parametrize("exc", [OSError(errno.EIO, "Input/output error"), KeyboardInterrupt()])
def test_failure_in_mid_commit_restores_every_old_file(tmp_path, monkeypatch, exc, use_links):
    old = old_outputs(tmp_path)
    (tmp_path / "laugh.wav").unlink()  # a target that did not exist must be gone again
    del old["laugh.wav"]
    if not use_links:  # e.g. a FAT file system: backups are renames
        monkeypatch.setattr(os, "link", no_links)
    # second rename: laugh.fap is already new, laugh.bap and laugh.wav are not
    monkeypatch.setattr(os, "replace", failing_on_call(os.replace, 2, exc))
    with pytest.raises((InputError, KeyboardInterrupt)) as raised:
        save_new(tmp_path)
    monkeypatch.undo()
    assert contents(tmp_path) == old and listing(tmp_path) == ["laugh.bap", "laugh.fap"]
    if isinstance(exc, OSError):
        assert isinstance(raised.value, InputError)
        assert str(raised.value) == (f"{tmp_path / 'laugh.bap'}: cannot write the output "
                                     "(Input/output error)")
    else:
        assert type(raised.value) is KeyboardInterrupt


def test_full_disk_in_the_block_names_the_file_being_written(tmp_path):
    old = old_outputs(tmp_path)
    with pytest.raises(InputError) as raised, atomic_paths([tmp_path / n for n in NAMES]) as t:
        Path(t[0]).write_bytes(b"fap")
        Path(t[1]).write_bytes(b"half of the bap")
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))  # as a buffered flush raises it
    assert str(raised.value) == (f"{tmp_path / 'laugh.bap'}: cannot write the output "
                                 f"({os.strerror(errno.ENOSPC)})")
    assert contents(tmp_path) == old and listing(tmp_path) == sorted(NAMES)


def test_errors_that_name_the_temporary_file_name_the_target_instead(tmp_path):
    with pytest.raises(InputError) as raised, atomic_paths([tmp_path / "a.wav"]) as (temp,):
        raise InputError("cannot write audio (System error)", temp)
    assert str(raised.value) == f"{tmp_path / 'a.wav'}: cannot write audio (System error)"
    with pytest.raises(InputError) as raised, atomic_paths([tmp_path / "a.wav"]) as (temp,):
        temp.write_text("x")
        os.mkdir(temp)  # FileExistsError naming the temporary file
    assert str(raised.value) == (f"{tmp_path / 'a.wav'}: cannot write the output "
                                 f"({os.strerror(errno.EEXIST)})")
    assert listing(tmp_path) == []


def test_unrelated_errors_pass_through_unchanged(tmp_path):
    missing = tmp_path / "input.csv"
    with pytest.raises(FileNotFoundError) as raised, atomic_paths([tmp_path / "a.csv"]):
        missing.read_text()
    assert raised.value.filename == str(missing)


def test_targets_must_be_files_in_one_folder(tmp_path):
    (tmp_path / "d").mkdir()
    with pytest.raises(InputError, match="is a directory"), atomic_paths([tmp_path / "d"]):
        pass
    with pytest.raises(ValueError), atomic_paths([tmp_path / "a", tmp_path / "d" / "b"]):
        pass
    with pytest.raises(RuntimeError, match="wrote no file"), atomic_paths([tmp_path / "a"]):
        pass
    assert listing(tmp_path) == ["d"]


def test_paths_the_system_cannot_take_are_one_line_errors(tmp_path):
    with pytest.raises(InputError, match="bytes long"), atomic_paths([tmp_path / ("x" * 300)]):
        pass
    with pytest.raises(InputError, match="NUL"), atomic_paths([tmp_path / "a\0b"]):
        pass
    assert listing(tmp_path) == []


def test_an_unwritable_folder_is_one_line_naming_the_target(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(InputError) as raised, atomic_paths([blocker / "x.fap"]):
        pass
    assert str(raised.value).startswith(f"{blocker / 'x.fap'}: cannot write the output (")


def test_sigint_during_the_commit_is_delivered_after_it(tmp_path, monkeypatch):
    old_outputs(tmp_path)
    # Python's own Ctrl-C handler, whatever an earlier test in this process left installed (in
    # CI, under xdist, this test failed after others had run in its worker, never alone)
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    request_restore = previous if previous is not None else signal.default_int_handler

    def interrupting_replace(src, dst, _real=os.replace):
        # raise_signal, not os.kill: a signal sent to the process may land on another thread
        # (a progress bar's monitor left by an earlier test) and be handled later
        signal.raise_signal(signal.SIGINT)  # handled at once unless held back
        _real(src, dst)

    monkeypatch.setattr(os, "replace", interrupting_replace)
    with pytest.raises(KeyboardInterrupt):
        save_new(tmp_path)
    monkeypatch.undo()
    assert contents(tmp_path) == new_contents() and listing(tmp_path) == sorted(NAMES)
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    signal.signal(signal.SIGINT, request_restore)


CHILD = textwrap.dedent("""
    import os, signal, sys
    from pathlib import Path
    from laughsynth.io.atomic import atomic_paths

    stage, folder = sys.argv[1], Path(sys.argv[2])
    names = sys.argv[3:]

    def die():
        os.kill(os.getpid(), signal.SIGKILL)

    def dying_on(name, n):
        real, calls = getattr(os, name), []
        def wrapper(*args, **kwargs):
            calls.append(1)
            if len(calls) == n:
                die()
            return real(*args, **kwargs)
        setattr(os, name, wrapper)

    if stage.endswith("-renamed"):  # no hard links: backups are renames
        def no_link(*args, **kwargs):
            raise OSError(1, "Operation not permitted")
        os.link = no_link
    if stage.startswith("before-replace"):
        dying_on("replace", 1)
    elif stage.startswith("mid-commit"):
        dying_on("replace", 2)
    elif stage == "after-done":
        dying_on("unlink", 1)
    with atomic_paths([folder / n for n in names]) as temps:
        for temp, name in zip(temps, names):
            Path(temp).write_bytes(f"new {name}\\n".encode())
        if stage == "writing":
            die()
    """)


def killed_save(folder: Path, stage: str) -> None:
    """Run a save of NAMES in a child process that SIGKILLs itself at ``stage``."""
    proc = subprocess.run([sys.executable, "-c", CHILD, stage, str(folder), *NAMES],
                          capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == -signal.SIGKILL, proc.stderr


@pytest.mark.parametrize("stage, expected", [
    ("writing", "old"), ("before-replace", "old"), ("mid-commit", "old"),
    ("before-replace-renamed", "old"), ("mid-commit-renamed", "old"), ("after-done", "new"),
])
def test_the_next_save_resolves_what_a_killed_save_left(tmp_path, stage, expected):
    old = old_outputs(tmp_path)
    (tmp_path / "laugh.wav").unlink()  # absent before: a roll-back must remove it again
    del old["laugh.wav"]
    killed_save(tmp_path, stage)
    left = [n for n in listing(tmp_path) if n not in NAMES]
    assert len(left) == 1 and left[0].startswith(".laugh.fap.laughsynth-")
    if stage.startswith("mid-commit"):  # the kill really left a mixed state
        assert contents(tmp_path)["laugh.fap"] == new_contents()["laugh.fap"]
        if stage.endswith("-renamed"):  # laugh.bap is in its backup
            assert "laugh.bap" not in contents(tmp_path)
        else:
            assert contents(tmp_path)["laugh.bap"] == old["laugh.bap"]
    assert recover([tmp_path / n for n in NAMES]) == [tmp_path / left[0]]
    assert contents(tmp_path) == (old if expected == "old" else new_contents())
    assert listing(tmp_path) == sorted(contents(tmp_path))
    save_new(tmp_path)
    assert contents(tmp_path) == new_contents() and listing(tmp_path) == sorted(NAMES)


def test_a_save_resolves_leftovers_itself(tmp_path):
    old_outputs(tmp_path)
    killed_save(tmp_path, "mid-commit")
    with atomic_paths([tmp_path / n for n in NAMES]) as temps:
        for temp in temps:
            Path(temp).write_bytes(b"third")
    assert set(contents(tmp_path).values()) == {b"third"}
    assert listing(tmp_path) == sorted(NAMES)


def test_a_live_save_is_not_touched(tmp_path):
    import fcntl

    old_outputs(tmp_path)
    killed_save(tmp_path, "mid-commit")
    (work,) = [tmp_path / n for n in listing(tmp_path) if n.startswith(".")]
    before = sorted(os.listdir(work))
    with open(work / "journal", "rb") as held:  # as the save's own process holds it
        fcntl.flock(held, fcntl.LOCK_EX)
        assert recover([tmp_path / n for n in NAMES]) == []
        assert sorted(os.listdir(work)) == before
    assert recover([tmp_path / n for n in NAMES]) == [work]


def test_leftovers_of_other_files_are_left_for_their_own_save(tmp_path):
    old_outputs(tmp_path)
    killed_save(tmp_path, "mid-commit")
    (work,) = [n for n in listing(tmp_path) if n.startswith(".")]
    assert recover([tmp_path / "other.fap"]) == []
    assert work in listing(tmp_path)


def test_files_named_like_ours_but_not_ours_are_left_alone(tmp_path):
    old_outputs(tmp_path)
    dead_pid = "999999999"  # beyond any pid_max: no such process
    lookalikes = {
        f".laugh.fap.laughsynth-{dead_pid}-abcdefgh": "a file, not a folder",
        f".laugh.fap.laughsynth-{dead_pid}.tmp": "a file of the old naming",
        ".laugh.fap.old": "the old backup name",
    }
    for name, text in lookalikes.items():
        (tmp_path / name).write_text(text)
    foreign_journal = tmp_path / f".laugh.fap.laughsynth-{dead_pid}-ijklmnop"
    foreign_journal.mkdir()
    (foreign_journal / "journal").write_text("my own journal\n")
    (foreign_journal / "new-0.fap").write_text("my work")
    extra_file = tmp_path / f".laugh.fap.laughsynth-{dead_pid}-qrstuvwx"
    extra_file.mkdir()
    header = ('{"journal":"laughsynth-commit-journal","version":1,"pid":1,'
              '"targets":["laugh.fap"]}\n')
    (extra_file / "journal").write_text(header)
    (extra_file / "thesis.tex").write_text("not something a save makes")
    save_new(tmp_path)
    for name, text in lookalikes.items():
        assert (tmp_path / name).read_text() == text
    assert (foreign_journal / "new-0.fap").read_text() == "my work"
    assert (extra_file / "thesis.tex").exists() and (extra_file / "journal").exists()
    assert contents(tmp_path) == new_contents()


def test_journals_that_point_outside_their_folder_are_not_ours(tmp_path):
    victim = tmp_path / "victim.txt"
    victim.write_text("keep")
    (tmp_path / "out").mkdir()
    work = tmp_path / "out" / ".laugh.fap.laughsynth-999999999-abcdefgh"
    work.mkdir()
    (work / "journal").write_text(
        '{"journal":"laughsynth-commit-journal","version":1,"pid":1,'
        '"targets":["laugh.fap","../victim.txt"]}\n'
        '{"commit":[{"old":null,"new":[1,2]},{"old":null,"new":[1,2]}]}\n')
    assert recover([tmp_path / "out" / "laugh.fap"]) == []
    assert victim.read_text() == "keep" and work.exists()


def test_a_file_changed_after_the_kill_is_not_overwritten(tmp_path):
    old_outputs(tmp_path)
    killed_save(tmp_path, "mid-commit")
    (tmp_path / "laugh.fap").unlink()
    (tmp_path / "laugh.fap").write_bytes(b"edited by hand")  # neither the old nor the new file
    with pytest.raises(InputError, match="changed after an interrupted save") as raised:
        save_new(tmp_path)
    assert str(raised.value).startswith(f"{tmp_path / 'laugh.fap'}:")
    assert (tmp_path / "laugh.fap").read_bytes() == b"edited by hand"
    (work,) = [tmp_path / n for n in listing(tmp_path) if n.startswith(".")]
    assert (work / "old-0").read_bytes() == b"old laugh.fap\n"  # the backup is kept


def test_terminate_as_exception_raises_on_sigterm_and_ignores_sigxfsz():
    before = signal.getsignal(signal.SIGTERM)
    signal.signal(signal.SIGXFSZ, signal.SIG_DFL)  # Python ignores it already; an embedder may not
    with pytest.raises(Terminated) as raised, terminate_as_exception():
        assert signal.getsignal(signal.SIGXFSZ) == signal.SIG_IGN
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(5)  # the handler's exception ends the sleep
    assert raised.value.code == 128 + signal.SIGTERM
    assert signal.getsignal(signal.SIGTERM) == before
    assert signal.getsignal(signal.SIGXFSZ) == signal.SIG_DFL
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)


def test_terminate_as_exception_keeps_an_ignored_sighup():
    before = signal.signal(signal.SIGHUP, signal.SIG_IGN)  # as under nohup
    try:
        with terminate_as_exception():
            assert signal.getsignal(signal.SIGHUP) == signal.SIG_IGN
            assert callable(signal.getsignal(signal.SIGTERM))
    finally:
        signal.signal(signal.SIGHUP, before)


def bundle(folder: Path, text: str) -> Path:
    folder.mkdir()
    (folder / "manifest.json").write_text(text)
    return folder


def test_replace_directory_swaps_and_deletes_only_what_it_made(tmp_path):
    target = bundle(tmp_path / "model", "old")
    user_backup = bundle(tmp_path / ".model.old", "a user's own folder")
    lookalike = bundle(tmp_path / ".model.laughsynth-999999999-abcdefgh", "also a user's")
    new = bundle(tmp_path / ".model.tmp-new", "new")
    assert replace_directory(new, target) == target
    assert (target / "manifest.json").read_text() == "new"
    assert (user_backup / "manifest.json").read_text() == "a user's own folder"
    assert (lookalike / "manifest.json").read_text() == "also a user's"
    assert listing(tmp_path) == sorted(["model", ".model.old", lookalike.name])
    fresh = bundle(tmp_path / "fresh-tmp", "first")
    replace_directory(fresh, tmp_path / "absent")
    assert (tmp_path / "absent" / "manifest.json").read_text() == "first"


@pytest.mark.parametrize("exc", [OSError(errno.EIO, "Input/output error"), KeyboardInterrupt()])
def test_replace_directory_restores_the_old_one_on_any_failure(tmp_path, monkeypatch, exc):
    target = bundle(tmp_path / "model", "old")
    new = bundle(tmp_path / "new-tmp", "new")
    monkeypatch.setattr(os, "rename", failing_on_call(os.rename, 2, exc))  # new -> model
    with pytest.raises((InputError, KeyboardInterrupt)) as raised:
        replace_directory(new, target)
    monkeypatch.undo()
    assert (target / "manifest.json").read_text() == "old"
    assert (new / "manifest.json").read_text() == "new"  # left to the caller
    assert listing(tmp_path) == ["model", "new-tmp"]
    if isinstance(exc, OSError):
        assert str(raised.value) == (f"{target}: cannot replace the directory "
                                     "(Input/output error)")


def test_replace_directory_refuses_what_is_not_a_directory(tmp_path):
    (tmp_path / "model").write_text("a file")
    new = bundle(tmp_path / "new-tmp", "new")
    with pytest.raises(InputError, match="not a directory"):
        replace_directory(new, tmp_path / "model")
    (tmp_path / "link").symlink_to(new)
    with pytest.raises(InputError, match="not a directory"):
        replace_directory(new, tmp_path / "link")
    assert (tmp_path / "model").read_text() == "a file"
