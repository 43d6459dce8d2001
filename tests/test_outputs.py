"""Results folders are published completely or not at all, also when the run is killed (issue 9).

The references are the rule itself: at every instant DIR is absent, exactly as it was, or complete (every
expected file with its expected bytes, and the marker listing exactly those files); no work folder or lock is left
once the next run into the same parent is over; and a file flexdyn did not write is never deleted. Kill moments
are random (a fixed seed, so a failure can be replayed) and also placed exactly before and after each rename of the
publication, so the test does not depend on timing luck for the one step that matters.
"""

from __future__ import annotations

import json
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from flexdyn import outputs
from flexdyn.cli import main
from flexdyn.errors import InputError
from flexdyn.outputs import MARKER, check_target, output_folder

# A run in a child process: N files written slowly into output_folder(TARGET), each "TAG i". HOOK "K:before" or
# "K:after" sends SIGKILL to itself just before or after the K-th rename of the publication; "fail" raises in the
# block; "-" does neither. Ctrl-C raises KeyboardInterrupt in it, as in a program started from a terminal, whatever
# the suite inherited: a shell that runs it in the background without job control starts it with SIGINT ignored,
# which Python then keeps, and the writer would have finished as if never interrupted.
WRITER = r"""
import os, signal, sys, time
signal.signal(signal.SIGINT, signal.default_int_handler)
target, n, delay, tag, hook = sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), sys.argv[4], sys.argv[5]
if ":" in hook:
    k, when = hook.split(":")
    calls, rename = [0], os.rename

    def hooked(source, destination):
        calls[0] += 1
        if calls[0] == int(k) and when == "before":
            os.kill(os.getpid(), signal.SIGKILL)
        rename(source, destination)
        if calls[0] == int(k) and when == "after":
            os.kill(os.getpid(), signal.SIGKILL)

    os.rename = hooked
from flexdyn.outputs import output_folder
with output_folder(target) as staging:
    for i in range(n):
        (staging / f"f{i:03d}.txt").write_text(f"{tag} {i}")
        time.sleep(delay)
    if hook == "fail":
        raise RuntimeError("failed inside the block")
"""
N_FILES = 50
MOVED = "moved"  # a snapshot that straddled a swap: it shows no single instant, so it is not judged


@pytest.fixture(autouse=True)
def _no_claim_left():
    yield
    outputs._release_all()  # claims taken by check_target in this process (a real CLI process ends instead)


def start(target, tag, delay=0.004, hook="-", n=N_FILES) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-c", WRITER, str(target), str(n), str(delay), tag, hook],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)


def run(target, tag, hook="-", n=N_FILES) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", WRITER, str(target), str(n), "0", tag, hook],
                          capture_output=True, text=True, timeout=60)


def snapshot(folder: Path):
    """The files of ``folder`` at one instant ({name: bytes}), None if absent, MOVED if it was swapped meanwhile.

    Read through a descriptor of the folder, then checked to be still the folder at that path: a listing and
    reads that straddle a swap would otherwise mix two folders.
    """
    try:
        fd = os.open(folder, os.O_RDONLY | os.O_DIRECTORY)
    except FileNotFoundError:
        return None
    try:
        before = os.fstat(fd)
        contents = {}
        for name in os.listdir(fd):
            with open(name, "rb", opener=lambda path, flags: os.open(path, flags, dir_fd=fd)) as handle:
                contents[name] = handle.read()
        return contents if os.path.samestat(before, os.stat(folder)) else MOVED
    except (FileNotFoundError, IsADirectoryError):
        return MOVED
    finally:
        os.close(fd)


def is_complete(contents, tag, n=N_FILES) -> bool:
    names = [f"f{i:03d}.txt" for i in range(n)]
    if contents is None or set(contents) != {*names, MARKER}:
        return False
    return (all(contents[name] == f"{tag} {i}".encode() for i, name in enumerate(names))
            and json.loads(contents[MARKER])["files"] == names)


def leftovers(parent: Path, keep=()) -> list[str]:
    """Entries of ``parent`` that are neither results folders nor ``keep``: work folders and locks."""
    return sorted(p.name for p in parent.iterdir() if p.name.startswith(".") and p.name not in keep)


def watch_and_kill(proc, target, allowed, kill_after, sig) -> int:
    """Judge a snapshot of ``target`` every few ms until ``proc`` ends; send ``sig`` ``kill_after`` s after its
    work folder appears. Returns the number of snapshots judged."""
    checks, kill_at = 0, None
    while True:
        done = proc.poll() is not None
        if kill_at is None and any(target.parent.glob(f".{target.name}.flexdyn-*/new")):
            kill_at = time.monotonic() + kill_after
        if not done and kill_at is not None and time.monotonic() >= kill_at:
            proc.send_signal(sig)
            kill_at = float("inf")
        state = snapshot(target)
        if state is not MOVED:
            assert allowed(state), sorted(state or ())[:5]
            checks += 1
        if done:
            return checks
        time.sleep(0.002)


def test_random_sigint_and_sigkill_leave_the_folder_absent_old_or_complete(tmp_path):
    # 12 trials (6 SIGINT, 6 SIGKILL), each at a random moment from the start of the writes to a little after
    # their end (the writes take N_FILES * 4 ms); about 15 s. The first trial has no previous folder.
    rng = random.Random(20240509)
    target = tmp_path / "out"
    old = None
    signals = [signal.SIGINT, signal.SIGKILL] * 6
    rng.shuffle(signals)
    seen = {"absent": 0, "old": 0, "complete": 0, "checks": 0}
    for trial, sig in enumerate(signals):
        tag = f"run{trial}"
        proc = start(target, tag)

        def allowed(state, old=old, tag=tag):
            # absent too: between the publication's two renames DIR is absent (flexdyn.outputs, "Publish"); a
            # writer descheduled there, or SIGKILLed there, shows it (seen once under pytest -n 2 on 2 cores)
            return state is None or state == old or is_complete(state, tag)

        seen["checks"] += watch_and_kill(proc, target, allowed, rng.uniform(0, 1.6 * N_FILES * 0.004), sig)
        final = snapshot(target)
        seen["absent" if final is None else "old" if final == old else "complete"] += 1
        if sig == signal.SIGINT and proc.returncode != 0:  # interrupted in Python: it cleans up after itself
            assert leftovers(tmp_path) == [], proc.stderr.read()[-2000:]
        proc.stderr.close()
        # the next run into the same folder removes whatever the killed one left, and publishes
        after = run(target, f"next{trial}")
        assert after.returncode == 0, after.stderr[-2000:]
        old = snapshot(target)
        assert is_complete(old, f"next{trial}")
        assert leftovers(tmp_path) == []
    print(f"\nkill trials: {len(signals)}, folder after the kill: {seen}")
    assert seen["checks"] > 10 * len(signals)  # the observer did look while the runs were going


@pytest.mark.parametrize(("old_exists", "hook", "left"), [
    (True, "1:before", "old"), (True, "1:after", "absent"), (True, "2:before", "absent"), (True, "2:after", "new"),
    (False, "1:before", "absent"), (False, "1:after", "new")])
def test_sigkill_at_each_rename_of_the_publication(tmp_path, old_exists, hook, left):
    # the publication is two renames (previous folder out, new one in) or one (no previous folder): a kill at each
    # leaves the previous folder, none, or the new one, and the next run puts back a previous folder left out
    target = tmp_path / "out"
    if old_exists:
        assert run(target, "old", n=5).returncode == 0
    old = snapshot(target)
    assert run(target, "new", hook=hook).returncode == -signal.SIGKILL
    state = snapshot(target)
    assert {"old": state == old and state is not None, "absent": state is None,
            "new": is_complete(state, "new")}[left]
    # the next run fails inside its block: the folder ends as before the killed run, or as the killed run published
    failed = run(target, "doomed", hook="fail")
    assert failed.returncode == 1 and "failed inside the block" in failed.stderr
    assert is_complete(snapshot(target), "new") if left == "new" else snapshot(target) == old
    assert leftovers(tmp_path) == []
    assert run(target, "last").returncode == 0 and is_complete(snapshot(target), "last")
    assert leftovers(tmp_path) == []


def test_a_failure_inside_the_block_leaves_the_folder_as_it_was(tmp_path):
    target = tmp_path / "out"
    with output_folder(target) as staging:
        (staging / "a.txt").write_text("first")
        (staging / "sub").mkdir()
        (staging / "sub" / "b.txt").write_text("nested")
    before = snapshot(target)
    with pytest.raises(RuntimeError, match="half-way"), output_folder(target) as staging:
        (staging / "a.txt").write_text("second")
        raise RuntimeError("half-way")
    assert snapshot(target) == before
    assert (target / "sub" / "b.txt").read_text() == "nested"
    assert json.loads((target / MARKER).read_text())["files"] == ["a.txt", "sub/b.txt"]
    assert leftovers(tmp_path) == []


def test_a_folder_is_replaced_as_a_whole_with_usual_permissions(tmp_path):
    target = tmp_path / "out"
    with output_folder(target) as staging:
        for name in ("mode_1.png", "mode_2.png"):
            (staging / name).write_text(name)
    with output_folder(target) as staging:
        (staging / "mode_1.png").write_text("again")
    # files of the earlier run that this one did not write are gone (they used to stay, mixing two runs)
    assert sorted(p.name for p in target.iterdir()) == [MARKER, "mode_1.png"]
    umask = os.umask(0)
    os.umask(umask)
    assert target.stat().st_mode & 0o777 == 0o777 & ~umask  # not mkdtemp's 0o700


def test_files_the_user_wrote_are_never_deleted(tmp_path):
    mine = tmp_path / "mine"
    (mine / "data").mkdir(parents=True)
    (mine / "data" / "measured.csv").write_text("1,2")
    with pytest.raises(InputError, match=r"--out .*mine: holds 1 file flexdyn did not write \(data/measured.csv\); "
                                         r"flexdyn replaces only a folder it wrote, or an empty one"):
        with output_folder(mine, option="--out"):
            raise AssertionError("never entered")
    assert (mine / "data" / "measured.csv").read_text() == "1,2"
    # a flexdyn folder where the user added a file: refused as well, before and after the computation
    target = tmp_path / "out"
    with output_folder(target) as staging:
        (staging / "a.txt").write_text("flexdyn's")
    (target / "notes.txt").write_text("the user's")
    with pytest.raises(InputError, match=r"notes.txt"):
        check_target(target)
    (target / "notes.txt").unlink()
    with pytest.raises(InputError, match=r"holds 1 file flexdyn did not write \(late.txt\)"):
        with output_folder(target) as staging:
            (staging / "a.txt").write_text("new")
            (target / "late.txt").write_text("added while flexdyn computed")
    assert (target / "late.txt").exists() and (target / "a.txt").read_text() == "flexdyn's"
    assert leftovers(tmp_path) == []
    # an empty folder, or one with only operating-system metadata, is fine
    empty = tmp_path / "empty"
    empty.mkdir()
    (tmp_path / "finder").mkdir()
    (tmp_path / "finder" / ".DS_Store").write_bytes(b"\0")
    for folder in (empty, tmp_path / "finder"):
        with output_folder(folder) as staging:
            (staging / "a.txt").write_text("ok")
        assert (folder / "a.txt").read_text() == "ok"


def test_a_second_run_into_the_same_folder_is_refused_while_the_first_runs(tmp_path, capsys):
    target = tmp_path / "out"
    first = start(target, "first", delay=0.1)
    try:
        deadline = time.monotonic() + 30
        while not any(tmp_path.glob(".out.flexdyn-*/new")):
            assert time.monotonic() < deadline and first.poll() is None
            time.sleep(0.01)
        with pytest.raises(InputError, match=rf"--out {target}: another flexdyn run is writing this folder "
                                             rf"\(pid {first.pid} on "):
            check_target(target, option="--out")
        # the command line refuses it before computing (the mechanism does not even exist)
        assert main(["analyze", "no-such-mechanism", "--out", str(target)]) == 2
        assert "another flexdyn run is writing this folder" in capsys.readouterr().err
        # another folder in the same parent is not blocked, and leaves the live run's work folder alone
        with output_folder(tmp_path / "other") as staging:
            (staging / "x.txt").write_text("x")
        assert any(tmp_path.glob(".out.flexdyn-*/new"))
    finally:
        first.kill()
        first.wait()
        first.stderr.close()
    # killed: its lock is free (the kernel dropped it) and the next run takes over and cleans up
    with output_folder(target) as staging:
        (staging / "a.txt").write_text("after")
    assert (target / "a.txt").read_text() == "after"
    assert leftovers(tmp_path) == []


def test_work_folders_of_dead_runs_are_removed_by_the_next_run_into_the_parent(tmp_path):
    killed = run(tmp_path / "a", "a", hook="1:before")  # killed just before publishing: its work folder stays
    assert killed.returncode == -signal.SIGKILL
    (stale,) = (p.parent for p in tmp_path.glob(".a.flexdyn-*/owner.json"))
    # a work folder of a run on another host: whether that run is over cannot be known here, so it stays
    elsewhere = tmp_path / ".c.flexdyn-abcd1234"
    (elsewhere / "new").mkdir(parents=True)
    (elsewhere / "owner.json").write_text(json.dumps({"pid": 1, "started": "0", "machine": "other-host",
                                                      "target": "c"}))
    # a user's folder that merely looks like one (no owner.json) stays too
    lookalike = tmp_path / ".d.flexdyn-abcd1234"
    lookalike.mkdir()
    (lookalike / "keep.txt").write_text("keep")
    with output_folder(tmp_path / "b") as staging:
        (staging / "x.txt").write_text("x")
    assert not stale.exists()
    assert elsewhere.exists() and (lookalike / "keep.txt").exists()
    # the dead run's lock file is free but is a's to remove: the next run into a does it
    assert leftovers(tmp_path, keep={elsewhere.name, lookalike.name}) == [".a.flexdyn-lock"]
    assert run(tmp_path / "a", "a").returncode == 0
    assert leftovers(tmp_path, keep={elsewhere.name, lookalike.name}) == []


def test_a_work_folder_left_half_removed_is_removed_by_the_next_run_into_its_folder(tmp_path):
    # a run SIGKILLed while removing its work folder, or while naming its owner, leaves one whose owner file is
    # gone or empty (seen once in the random-kill test above, before the owner file was removed last); the next
    # run into DIR holds DIR's lock, so that run is over: the folder goes, but not a file flexdyn never makes
    target = tmp_path / "out"
    assert run(target, "first", n=3).returncode == 0
    half = tmp_path / ".out.flexdyn-abcd1234"
    (half / "old").mkdir(parents=True)
    (half / "old" / "f000.txt").write_text("first 0")
    empty_owner = tmp_path / ".out.flexdyn-efgh5678"
    empty_owner.mkdir()
    (empty_owner / "owner.json").write_text("")
    lookalike = tmp_path / ".out.flexdyn-ijkl9012"
    lookalike.mkdir()
    (lookalike / "keep.txt").write_text("the user's")
    assert run(target, "next", n=3).returncode == 0
    assert is_complete(snapshot(target), "next", n=3)
    assert leftovers(tmp_path) == [lookalike.name] and (lookalike / "keep.txt").read_text() == "the user's"


def test_a_work_folder_names_its_owner_until_the_rest_of_it_is_removed(tmp_path, monkeypatch):
    # the order that makes the test above rare: the owner file goes after new and old, so a kill between two
    # removals leaves a folder that still names its (dead) owner
    target = tmp_path / "out"
    with output_folder(target) as staging:
        (staging / "a.txt").write_text("first")
    owner_seen, rmtree = [], outputs.shutil.rmtree

    def watched(path, *args, **kwargs):
        owner_seen.append((Path(path).parent / "owner.json").exists())
        return rmtree(path, *args, **kwargs)

    monkeypatch.setattr(outputs.shutil, "rmtree", watched)
    with output_folder(target) as staging:
        (staging / "b.txt").write_text("second")
    assert owner_seen and all(owner_seen)
    assert leftovers(tmp_path) == [] and (target / "b.txt").read_text() == "second"


def test_sigint_while_writing_cleans_up_at_once(tmp_path):
    target = tmp_path / "out"
    assert run(target, "old", n=3).returncode == 0
    old = snapshot(target)
    proc = start(target, "new", delay=0.05)
    deadline = time.monotonic() + 30
    while len(list(tmp_path.glob(".out.flexdyn-*/new/*"))) < 10:
        assert time.monotonic() < deadline and proc.poll() is None
        time.sleep(0.01)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert b"KeyboardInterrupt" in err
    assert snapshot(target) == old
    assert leftovers(tmp_path) == []  # no work folder, no lock, without waiting for another run


def test_real_cli_killed_while_writing(tmp_path):
    # `flexdyn analyze` writes 10 files, from about 0.6 s to 1.5 s after its staging folder appears (figures), then
    # publishes them and prints; SIGINT then SIGKILL at a random moment from 0.4 s to 1.8 s; about 18 s
    flexdyn = Path(sys.executable).with_name("flexdyn")
    if not flexdyn.exists():
        pytest.skip("no flexdyn script beside this Python")
    target = tmp_path / "res"
    argv = [str(flexdyn), "analyze", "single-hinge-lever", "--out", str(target)]
    assert subprocess.run(argv, capture_output=True, timeout=120).returncode == 0
    old = snapshot(target)
    expected = {"analysis.json", "mode_shapes.csv", "mechanism.png", "modes.svg", MARKER}

    def allowed(state):
        if state is None:  # between the publication's two renames (flexdyn.outputs, "Publish")
            return True
        listed = set(json.loads(state[MARKER])["files"]) if MARKER in state else set()
        return state == old or (expected <= set(state) and set(state) == listed | {MARKER})

    rng = random.Random(7)
    for sig in (signal.SIGINT, signal.SIGKILL):
        proc = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        watch_and_kill(proc, target, allowed, rng.uniform(0.4, 1.8), sig)
        assert subprocess.run(argv, capture_output=True, timeout=120).returncode == 0
        final = snapshot(target)
        assert final is not None and allowed(final) and final != old  # the rerun published a complete folder
        assert leftovers(tmp_path) == []
        old = final


@pytest.mark.parametrize("argv", [
    ["analyze", "no-such-mechanism"],
    ["simulate", "no-such-mechanism", "--excite", "step:tip:1 N"],
    ["fem", "no-such-mechanism"],
    ["compare", "no-such-mechanism"],
    ["report", "no-such-mechanism"],
    ["damping", "no-such-record.csv"],
])
def test_every_command_refuses_a_bad_out_before_reading_its_input(argv, tmp_path, capsys):
    # the mechanism or record does not exist: had a command read it first, the message would be about it
    a_file = tmp_path / "a-file"
    a_file.write_text("keep me")
    cases = [("", "--out .: is the current folder or contains it (an empty --out means the current folder too)"),
             (str(a_file / "out"), f"--out {a_file / 'out'}: {a_file} is a file, so no folder can be made under it"),
             ("/proc/flexdyn-out", "--out /proc/flexdyn-out: is under /proc, a kernel file system"),
             (str(a_file), f"--out {a_file}: exists and is not a folder")]
    for out, message in cases:
        assert main([*argv, "--out", out]) == 2
        err = capsys.readouterr().err
        assert message in err and "no-such" not in err and "Traceback" not in err
    assert a_file.read_text() == "keep me"


def test_paper_refuses_a_bad_out_before_reproducing(tmp_path, capsys, monkeypatch):
    import flexdyn.paper

    def never(*args, **kwargs):
        raise AssertionError("computed before checking --out")

    monkeypatch.setattr(flexdyn.paper, "reproduce", never)
    assert main(["paper", "--lumped-only", "--out", ""]) == 2
    assert "--out .: is the current folder" in capsys.readouterr().err


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into a read-only folder anyway")
def test_a_read_only_parent_is_refused(tmp_path):
    parent = tmp_path / "read-only"
    parent.mkdir()
    parent.chmod(0o555)
    try:
        with pytest.raises(InputError, match=r"cannot write in .*read-only \(Permission denied\); the folder that "
                                             r"holds the results folder must be writable"):
            check_target(parent / "out")
    finally:
        parent.chmod(0o755)


def test_a_python_caller_is_answered_about_its_parameter(tmp_path):
    """Library messages name the Python parameter (``target='DIR'``) and carry it; ``option`` names a flag."""
    a_file = tmp_path / "a-file"
    a_file.write_text("keep me")
    with pytest.raises(InputError, match=rf"^target='{a_file}': exists and is not a folder$") as caught:
        check_target(a_file)
    assert caught.value.parameter == "target"
    with pytest.raises(InputError, match=r"^out_dir='': is empty; give the folder to write, e.g. "
                                         r"out_dir='results'$") as caught:
        with output_folder("", parameter="out_dir"):
            raise AssertionError("never entered")
    assert caught.value.parameter == "out_dir"
    with pytest.raises(InputError, match=rf"^--out {a_file}: exists and is not a folder$") as caught:
        check_target(a_file, option="--out")
    assert caught.value.parameter == "target"
    assert a_file.read_text() == "keep me" and check_target(None) is None
