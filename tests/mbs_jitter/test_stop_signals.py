"""SIGTERM and SIGHUP stop a run as Ctrl-C does (what a batch scheduler, ``kill`` or a closed
terminal sends): the finished cases are kept, the report of what finished is written, the
exit status is 128 + the signal's number; a second signal ends the process at once."""

from __future__ import annotations

import glob
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from mbs_jitter.cli import _install_stop_signals

BIN = Path(sys.executable).parent / "mbs-jitter"


@pytest.mark.parametrize("name", ["SIGTERM", "SIGHUP"])
def test_a_stop_signal_is_delivered_as_ctrl_c(name):
    saved = {s: signal.getsignal(getattr(signal, s)) for s in ("SIGTERM", "SIGHUP", "SIGXFSZ", "SIGINT")}
    try:
        # the stop signal goes to the SIGINT handler in force: Python's own, as in a fresh process
        # (an earlier test of the session may have left another one, e.g. pytest's or a runner's)
        signal.signal(signal.SIGINT, signal.default_int_handler)
        received = _install_stop_signals()
        with pytest.raises(KeyboardInterrupt):
            os.kill(os.getpid(), getattr(signal, name))
            time.sleep(1.0)         # the handler runs here
        assert received == [getattr(signal, name)]
        assert signal.getsignal(signal.SIGXFSZ) == signal.SIG_IGN   # a file-size limit: an error, not a kill
    finally:
        for s, h in saved.items():
            signal.signal(getattr(signal, s), h)


def test_a_second_signal_ends_at_once():
    code = ("import os, signal, time\n"
            "from mbs_jitter.cli import _install_stop_signals\n"
            "_install_stop_signals()\n"
            "signal.signal(signal.SIGINT, signal.SIG_IGN)\n"   # a run that holds Ctrl-C back (cluster start)
            "os.kill(os.getpid(), signal.SIGTERM)\n"
            "time.sleep(0.2)\n"
            "os.kill(os.getpid(), signal.SIGTERM)\n"
            "time.sleep(5)\n"
            "print('not reached')\n")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=30)
    assert res.returncode == 128 + signal.SIGTERM and "not reached" not in res.stdout


@pytest.mark.slow
def test_sigterm_to_budget_keeps_the_finished_cases_and_writes_the_report(tmp_path):
    out = tmp_path / "report"
    before = set(os.listdir("/dev/shm")) if os.path.isdir("/dev/shm") else set()
    run = subprocess.Popen([str(BIN), "budget", "--mu", "1,2,4,8,16,32", "--duration-s", "12", "--settle-s", "2",
                            "--workers", "1", "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                           text=True, cwd=tmp_path)
    t0 = time.time()
    while not glob.glob(str(out / "cases" / "*.nc")) and time.time() - t0 < 240:
        time.sleep(0.3)
    assert glob.glob(str(out / "cases" / "*.nc")), "no case finished"
    run.send_signal(signal.SIGTERM)
    _, err = run.communicate(timeout=240)
    assert run.returncode == 128 + signal.SIGTERM, err
    report = json.loads((out / "budget.json").read_text())
    done = {Path(f).name for f in glob.glob(str(out / "cases" / "*.nc"))}
    assert 1 <= len(done) < 6 and (out / "summary.md").is_file()
    assert len(report["cases"]) == len(done)
    after = set(os.listdir("/dev/shm")) if os.path.isdir("/dev/shm") else set()
    assert not {n for n in after - before if n.startswith("sem.")}, "semaphores left in /dev/shm"


def test_a_run_killed_leaves_no_semaphore_in_dev_shm(tmp_path):
    # every budget run ended by SIGKILL (or by SIGTERM, or by ``timeout``) was reported to leave
    # the 12 named semaphores of its worker processes in /dev/shm. The run is killed while its
    # local cluster of two worker processes is up, in a /dev/shm of its own (a tmpfs in a mount
    # namespace of its own: other runs of the machine do not count), which must then be empty.
    import shlex
    import shutil

    if shutil.which("unshare") is None:
        pytest.skip("no 'unshare' command: /dev/shm cannot be given to the run alone")
    code = ("import time\n"
            "from mbs_jitter.parallel import run_parallel\n"
            "def wait(x):\n"
            "    time.sleep(120)\n"
            "    return x\n"
            "run_parallel(wait, [1, 2], workers=2)\n")
    script = (f"mount -t tmpfs -o size=1m tmpfs /dev/shm || exit 97\necho mounted\n"
              f"{shlex.quote(sys.executable)} -c {shlex.quote(code)} &\nrun=$!\n"
              # the cluster is up when its workers' semaphores are there
              "for i in $(seq 240); do [ \"$(ls /dev/shm | grep -c '^sem\\.')\" -ge 2 ] && break; sleep 0.5; done\n"
              "echo during: $(ls /dev/shm | grep -c '^sem\\.')\n"
              "kill -KILL $run; wait $run\n"
              "for i in $(seq 60); do [ -z \"$(ls /dev/shm)\" ] && break; sleep 0.5; done\n"
              "echo left: $(ls /dev/shm)\n")
    res = subprocess.run(["unshare", "-m", "sh", "-c", script], capture_output=True, text=True, timeout=300,
                         env={**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[2])})
    if not res.stdout.startswith("mounted"):
        pytest.skip(f"a /dev/shm of its own cannot be mounted here (needs root): {res.stderr.strip()[:200]}")
    lines = res.stdout.strip().splitlines()
    assert int(lines[1].split()[1]) >= 2, res.stdout + res.stderr       # the cluster was up when killed
    assert lines[2] == "left:", res.stdout
