"""Leaving a run overnight, with real terminals: a run started under ``nohup`` (or
``setsid``, or in ``tmux``) from a pseudo-terminal survives the terminal's hangup and
finishes; the same run without them is stopped by the hangup's SIGHUP (the control,
which shows that the hangup reaches the run); and a run that has saved "finished" exits
0 whatever stop signal arrives after.

Each terminal is a real pty (``pty.fork``: the child is a session leader whose
controlling terminal is the pty); closing the master side is what a terminal emulator
or an ssh connection does when it goes away: the kernel hangs the terminal up and sends
SIGHUP to the session leader and to the terminal's foreground process group.
"""

import json
import os
import pty
import shlex
import shutil
import signal
import subprocess
import sys
import time

import pytest

pytestmark = pytest.mark.subprocess

TINY = ["--duration", "20", "--transient", "5", "--seeds", "1", "--pop", "8",
        "--n-jobs", "1", "--validation-seeds", "0", "--progress-every", "1"]


def _command(folder, gens):
    return " ".join(shlex.quote(t) for t in
                    [sys.executable, "-m", "optiride", "run", "--out", str(folder),
                     "--gens", str(gens), *TINY])


def _default_stop_signals():
    """A child starts with SIGINT and SIGHUP at their defaults, whatever the test
    runner inherited (a suite started under nohup must not make the control pass)."""
    for s in (signal.SIGINT, signal.SIGHUP, signal.SIGTERM):
        signal.signal(s, signal.SIG_DFL)


def _in_terminal(script, env=None):
    """Run ``sh -c script`` as the session leader of a new pty; returns (pid, master fd)."""
    pid, master = pty.fork()
    if pid == 0:                                           # the child: the terminal's shell
        try:
            _default_stop_signals()
            os.execvpe("sh", ["sh", "-c", script], {**os.environ, **(env or {})})
        finally:
            os._exit(127)
    return pid, master


def _drain(master, until, timeout_s=240):
    """Read the terminal's output until ``until()`` is true; returns the text read."""
    import select

    text, t0 = b"", time.monotonic()
    while time.monotonic() - t0 < timeout_s:
        if until():
            return text.decode(errors="replace")
        ready, _, _ = select.select([master], [], [], 0.05)
        if ready:
            try:
                text += os.read(master, 4096)
            except OSError:                                # EIO: the pty's other end closed
                time.sleep(0.05)
    raise AssertionError(f"timed out; the terminal showed: {text.decode(errors='replace')}")


def _generations_logged(path, k):
    """True once the run's console log (a file) shows generation ``k``."""
    return path.is_file() and f"gen {k:5d}" in path.read_text(errors="replace")


def _hang_up(pid, master):
    """Close the terminal (the master side of the pty) and reap its shell."""
    os.close(master)
    for _ in range(200):
        done, _status = os.waitpid(pid, os.WNOHANG)
        if done:
            return
        time.sleep(0.05)
    os.kill(pid, signal.SIGKILL)
    os.waitpid(pid, 0)


def _ended(text):
    """True once the console log shows the command's last line: its summary ("...;
    wrote RUN/front.csv ..."), its one-line error, or a traceback. (Not any "error": the
    short-record warning at the start speaks of the MSI's standard error.)"""
    return any("; wrote " in line or line.startswith("optiride: error")
               or line.startswith("Traceback") for line in text.splitlines())


def _status_when_done(folder, log, timeout_s=300):
    """run.json once the run's process has ended (its log's last line written)."""
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout_s:
        text = log.read_text(errors="replace") if log.is_file() else ""
        if _ended(text):                             # the command's last line
            time.sleep(0.3)
            return json.loads((folder / "run.json").read_text()), text
        time.sleep(0.1)
    raise AssertionError(f"the run did not end: {log.read_text(errors='replace')}")


@pytest.mark.parametrize("how", ["nohup", "setsid"])
def test_run_survives_its_terminal_hangup(tmp_path, how):
    """``nohup optiride run ... &`` (and ``setsid optiride run ... &``), then the
    terminal closes after the second generation: the run finishes all its generations."""
    folder, log = tmp_path / "run", tmp_path / "console.log"
    if how == "setsid" and shutil.which("setsid") is None:
        pytest.skip("no setsid command")
    script = f"{how} {_command(folder, 25)} > {shlex.quote(str(log))} 2>&1 & sleep 600"
    pid, master = _in_terminal(script)
    _drain(master, lambda: _generations_logged(log, 2))
    _hang_up(pid, master)
    record, text = _status_when_done(folder, log)
    assert record["status"] == "finished" and record["n_gen"] == 25, text
    assert "stopped_by" not in record and "Traceback" not in text
    if how == "nohup":      # the run saw SIGHUP (and SIGINT, under &) inherited ignored
        assert "SIGINT and SIGHUP ignored as inherited" in (folder / "run.log").read_text()


def test_hangup_stops_a_run_without_nohup(tmp_path):
    """The control: the same terminal and hangup without nohup stop the run with SIGHUP
    (saved, status "interrupted"), so the test above does hang the run's terminal up."""
    folder, log = tmp_path / "run", tmp_path / "console.log"
    script = f"{_command(folder, 100000)} > {shlex.quote(str(log))} 2>&1 & sleep 600"
    pid, master = _in_terminal(script)
    _drain(master, lambda: _generations_logged(log, 2))
    _hang_up(pid, master)
    record, text = _status_when_done(folder, log)
    assert record["status"] == "interrupted" and record["stopped_by"] == "SIGHUP", text


@pytest.mark.skipif(shutil.which("tmux") is None, reason="tmux is not installed")
def test_run_in_tmux_survives_its_client_terminal(tmp_path):
    """``tmux new-session 'optiride run ...'`` in a terminal that then closes: the tmux
    client dies with the terminal, the server keeps the run, and the run finishes."""
    folder, log, sock = tmp_path / "run", tmp_path / "console.log", tmp_path / "tmux.sock"
    tmux = ["tmux", "-S", str(sock), "-f", "/dev/null"]
    inner = f"{_command(folder, 25)} > {shlex.quote(str(log))} 2>&1"
    script = " ".join(shlex.quote(t) for t in [*tmux, "new-session", "-s", "night", inner])
    pid, master = _in_terminal(f"exec {script}", env={"TERM": "xterm"})
    try:
        _drain(master, lambda: _generations_logged(log, 2))
        _hang_up(pid, master)                              # the client's terminal is gone
        record, text = _status_when_done(folder, log)
        assert record["status"] == "finished" and record["n_gen"] == 25, text
    finally:
        subprocess.run([*tmux, "kill-server"], capture_output=True)


@pytest.mark.parametrize("signame", ["SIGTERM", "SIGINT", "SIGHUP"])
def test_exit_zero_after_finished_whatever_signal_follows(tmp_path, signame):
    """Once run.json says "finished", the command exits 0 even though ``signame`` is sent
    to it again and again until it has exited (any moment after the save: the
    validation, closing the back-end, the interpreter's exit)."""
    folder = tmp_path / "run"
    args = [a for a in TINY if a not in ("--validation-seeds", "0")]
    proc = subprocess.Popen([sys.executable, "-m", "optiride", "run", "--out", str(folder),
                             "--gens", "3", *args, "--validation-seeds", "1",
                             "--validation-duration", "20"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            stdin=subprocess.DEVNULL, preexec_fn=_default_stop_signals)
    path, sent = folder / "run.json", 0
    while proc.poll() is None:
        try:
            finished = json.loads(path.read_text())["status"] == "finished"
        except (OSError, ValueError, KeyError):
            finished = False
        if finished:
            proc.send_signal(getattr(signal, signame))
            sent += 1
        time.sleep(0.02)
    err = proc.stderr.read().decode()
    assert sent >= 1, "the run ended before its finished status could be read"
    assert proc.returncode == 0, (proc.returncode, sent, err)
    assert json.loads(path.read_text())["status"] == "finished"
    assert "Traceback" not in err
