"""sweep: a sweep run into its directory as `thinning sweep` runs it, resumed, stopped by Ctrl-C."""

import csv
import os
import pathlib
import subprocess

import pytest

import thinning
from conftest import seconds_to_stop_after_ctrl_c

ROOT = pathlib.Path(__file__).resolve().parents[2]
SWEEP = ROOT / "scenarios" / "sweeps" / "ci-small.toml"


def rows(path):
    """The results table's rows, without its wall_seconds column."""
    with open(path, newline="") as f:
        table = list(csv.reader(f))
    wall = table[0].index("wall_seconds")
    return [r[:wall] + r[wall + 1:] for r in table]


def runs(out):
    """Each run's file: its bytes and its modification time."""
    return {p.name: (p.read_bytes(), p.stat().st_mtime_ns) for p in sorted((out / "runs").glob("*.json"))}


def test_a_sweep_writes_the_table_the_cli_writes(cli, tmp_path):
    ours, theirs = tmp_path / "module", tmp_path / "cli"
    table = thinning.sweep(SWEEP, ours)
    cli("sweep", str(SWEEP), "--out", str(theirs), "--quiet", json_out=False)
    cli_rows = rows(theirs / "results.csv")
    assert rows(ours / "results.csv") == cli_rows
    assert len(cli_rows) == 5
    status = table["status"] if isinstance(table, dict) else list(table["status"])
    assert list(status) == [r[cli_rows[0].index("status")] for r in cli_rows[1:]]
    assert sorted(set(status)) == ["completed", "runaway"]
    assert (ours / "sweep.toml").read_text() == (theirs / "sweep.toml").read_text()


def test_a_second_sweep_resumes_without_running_again(tmp_path):
    out = tmp_path / "sweep"
    thinning.sweep(SWEEP, out, jobs=2)
    before, table = runs(out), rows(out / "results.csv")
    assert len(before) == 4
    (out / "runs" / "00002.json").unlink()
    thinning.sweep(SWEEP, out)
    after = runs(out)
    assert {k: v for k, v in after.items() if k != "00002.json"} == {k: v for k, v in before.items() if k != "00002.json"}
    assert "00002.json" in after
    assert rows(out / "results.csv") == table


def test_a_bad_sweep_raises_scene_error_naming_the_key_as_the_cli(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(SWEEP.read_text().replace('key = "film.beta"', 'key = "film.betaa"'))
    with pytest.raises(thinning.SceneError, match="film.betaa") as raised:
        thinning.sweep(bad, tmp_path / "out")
    binary = os.environ.get("THINNING_BIN", str(ROOT / "target" / "release" / "thinning"))
    done = subprocess.run([binary, "sweep", str(bad), "--out", str(tmp_path / "cli")], capture_output=True, text=True)
    assert done.returncode == 2
    assert str(raised.value) in done.stderr
    with pytest.raises(ValueError, match="jobs=0"):
        thinning.sweep(SWEEP, tmp_path / "out", jobs=0)


def test_ctrl_c_stops_a_sweep_within_a_second_and_writes_nothing(tmp_path):
    long = tmp_path / "long.toml"
    long.write_text('scene = "creasing-below"\n\n[set]\n"grid.n" = [64, 64]\n"time.t_end" = 1e4\n\n'
                    '[[axis]]\nkey = "film.beta"\nvalues = [1e-3, 2e-3]\n')
    out = tmp_path / "out"
    stopped = seconds_to_stop_after_ctrl_c(lambda: thinning.sweep(long, out))
    assert stopped < 1.0, f"stopped {stopped:.3f} s after the interrupt"
    assert runs(out) == {}
    assert not (out / "results.csv").exists()
    assert (out / "sweep.toml").is_file()


def test_the_cores_are_counted_as_the_cli_counts_them(tmp_path, monkeypatch):
    """A Slurm job's SLURM_CPUS_PER_TASK is read as the command reads it: a bad one is the same
    error, raised before anything is written."""
    monkeypatch.delenv("RAYON_NUM_THREADS", raising=False)
    monkeypatch.setenv("SLURM_CPUS_PER_TASK", "two")
    with pytest.raises(ValueError, match="SLURM_CPUS_PER_TASK='two'") as raised:
        thinning.sweep(SWEEP, tmp_path / "out")
    assert not (tmp_path / "out").exists()
    binary = os.environ.get("THINNING_BIN", str(ROOT / "target" / "release" / "thinning"))
    done = subprocess.run([binary, "sweep", str(SWEEP), "--out", str(tmp_path / "cli")], capture_output=True, text=True)
    assert done.returncode == 2
    assert str(raised.value) in done.stderr
    monkeypatch.setenv("SLURM_CPUS_PER_TASK", "1")
    assert len(thinning.sweep(SWEEP, tmp_path / "one")["status"]) == 4
