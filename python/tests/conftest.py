"""The built `thinning` binary (THINNING_BIN, else target/release/thinning of the repository) that
the module's results are checked against, run as the CLI runs."""

import _thread
import json
import os
import pathlib
import subprocess
import signal
import threading
import time

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def cli():
    binary = pathlib.Path(os.environ.get("THINNING_BIN", ROOT / "target" / "release" / "thinning"))
    if not binary.is_file():
        pytest.fail(f"no thinning binary at {binary}: build it (cargo build --release) or set THINNING_BIN")

    def call(*args, json_out=True):
        env = {k: v for k, v in os.environ.items() if k != "THINNING_MEMORY_LIMIT"}
        done = subprocess.run([str(binary), *args], capture_output=True, text=True, cwd=ROOT, env=env)
        assert done.returncode == 0, done.stderr
        return json.loads(done.stdout) if json_out else done.stdout

    return call


def assert_close(ours, theirs, rel=1e-12, path=""):
    """Equal dicts/lists/strings, numbers to `rel` (relative, or absolute below 1)."""
    if isinstance(theirs, dict):
        assert isinstance(ours, dict) and sorted(ours) == sorted(theirs), path
        for k in theirs:
            assert_close(ours[k], theirs[k], rel, f"{path}.{k}")
    elif isinstance(theirs, list):
        assert len(ours) == len(theirs), path
        for i, (a, b) in enumerate(zip(ours, theirs)):
            assert_close(a, b, rel, f"{path}[{i}]")
    elif isinstance(theirs, float) and not isinstance(theirs, bool):
        assert abs(ours - theirs) <= rel * max(1.0, abs(theirs)), f"{path}: {ours} != {theirs}"
    else:
        assert ours == theirs, f"{path}: {ours!r} != {theirs!r}"


def seconds_to_stop_after_ctrl_c(call, after=0.5):
    """Run `call()`, a Ctrl-C (KeyboardInterrupt from a timer thread) sent `after` seconds in; it must
    raise KeyboardInterrupt. The seconds from the interrupt to the raise.

    Python's own SIGINT handler is installed for the call: a process started with SIGINT ignored
    (a background job of a non-interactive shell) has none, and `interrupt_main` then does
    nothing."""
    interrupted = []

    def interrupt():
        interrupted.append(time.monotonic())
        _thread.interrupt_main()

    before = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(after, interrupt)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            call()
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, before)
    return time.monotonic() - interrupted[0]
