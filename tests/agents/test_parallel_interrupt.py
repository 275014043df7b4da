"""Ctrl-C on ``train.py --seeds``: a real driver process with its own embedded Ray.

In its own module, so that no other Ray instance of the test session (the module
fixture of test_parallel.py) is alive while it runs.
"""

from __future__ import annotations

import glob
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[2]

TINY = ["--total-timesteps", "300", "--no-progress", "--eval-freq", "10000000", "--checkpoint-freq", "10000000",
        "--n-envs", "1", "--env-kwargs", "warmup=0.05", "--hyperparams", "learning_starts=50", "batch_size=32"]


def _default_sigint():
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def test_ctrl_c_stops_every_seed_which_saves_its_model_and_exits_130(tmp_path):
    # a real driver process with its own embedded Ray; SIGINT to its process group, as Ctrl-C in a terminal
    logs = tmp_path / "logs"
    cmd = [sys.executable, str(ROOT / "train.py"), "--seeds", "0-1", "--log-dir", str(logs), *TINY]
    cmd[cmd.index("300")] = "10000000"  # would run for hours
    # SIGINT back to its default in the child: a test run started in the background of a
    # non-interactive shell (nohup ... &) inherits SIGINT ignored, and Ctrl-C would never arrive
    proc = subprocess.Popen(cmd, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            start_new_session=True, preexec_fn=_default_sigint)
    try:
        deadline = time.time() + 180
        while len(glob.glob(str(logs / "sac" / "*" / "config.yml"))) < 2:
            assert proc.poll() is None, proc.communicate()[0][-3000:]
            assert time.time() < deadline, "the two seeds did not start within 180 s"
            time.sleep(0.2)
        time.sleep(1.0)
        os.killpg(proc.pid, signal.SIGINT)
        out, _ = proc.communicate(timeout=180)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode == 130, out[-3000:]
    runs = sorted((logs / "sac").glob("*_seed*"))
    assert len(runs) == 2
    for run in runs:
        assert (run / "model.zip").is_file(), out[-3000:]
        assert yaml.safe_load((run / "config.yml").read_text())["interrupted"] is True
    (path,) = (logs / "sac").glob("seeds_summary_*.json")
    entries = json.loads(path.read_text())["seeds"]
    assert [e["status"] for e in entries] == ["interrupted", "interrupted"]
    assert sorted(e["run_dir"] for e in entries) == [str(r) for r in runs]
