"""read_results: a sweep's results table, as the CLI wrote it."""

import csv
import math

import numpy as np
import pytest

import thinning


def test_read_results_is_the_sweeps_table(cli, tmp_path):
    out = tmp_path / "sweep"
    cli("sweep", "scenarios/sweeps/ci-small.toml", "--out", str(out), "--quiet", json_out=False)
    with open(out / "results.csv", newline="") as f:
        rows = list(csv.reader(f))
    table = thinning.read_results(out)
    if not isinstance(table, dict):  # pandas is installed
        table = {c: table[c].to_numpy() if table[c].dtype == float else list(table[c]) for c in table.columns}
    assert list(table) == rows[0]
    for i, name in enumerate(rows[0]):
        column = [r[i] for r in rows[1:]]
        ours = table[name]
        if isinstance(ours, np.ndarray):
            assert ours.dtype == np.float64
            for a, b in zip(ours, column):
                assert (math.isnan(a) and b == "") or a == float(b), name
        else:
            assert ours == column, name
    assert np.array_equal(table["index"], [0, 1, 2, 3])
    assert sorted(set(table["status"])) == ["completed", "runaway"]


def test_a_directory_without_a_sweep_is_named(tmp_path):
    with pytest.raises(ValueError, match="is not a sweep's directory"):
        thinning.read_results(tmp_path)
