"""run: the summary and series of `run --json`, the callback, Ctrl-C, bad scenes."""


import numpy as np
import pytest

import thinning
from conftest import assert_close, seconds_to_stop_after_ctrl_c

SMALL = {"grid.n": [32, 32], "time.t_end": 4.0}
FLAGS = ["--set", "grid.n=[32,32]", "--set", "time.t_end=4.0"]
# timings differ from run to run
TIMINGS = ("wall_seconds", "setup_seconds", "step_seconds")


def without_timings(summary):
    return {k: v for k, v in summary.items() if k not in TIMINGS and k != "series"}


def test_a_run_is_the_cli_run(cli):
    ours = thinning.run("creasing-spots", set=SMALL)
    theirs = cli("run", "creasing-spots", *FLAGS, "--json", "--quiet")
    assert_close(without_timings(ours), without_timings(theirs), rel=0.0)
    assert sorted(ours["series"]) == sorted(theirs["series"])
    for key, column in theirs["series"].items():
        expected = np.array([np.nan if v is None else v for v in column], dtype=np.float64)
        assert ours["series"][key].dtype == np.float64
        assert np.array_equal(ours["series"][key], expected, equal_nan=True), key
    assert ours["status"] == "completed" and ours["t_final"] == 4.0


def test_a_scene_as_text_or_path_is_the_built_in_one(tmp_path):
    text = thinning.scene_text("creasing-spots")
    path = tmp_path / "spots.toml"
    path.write_text(text)
    by_name = thinning.run("creasing-spots", set=SMALL)
    by_text = thinning.run(text, set=SMALL)
    by_path = thinning.run(path, set=SMALL)
    for other in (by_text, by_path):
        assert np.array_equal(other["series"]["amplitude"], by_name["series"]["amplitude"])


def test_the_callback_sees_every_output():
    seen = []
    summary = thinning.run("creasing-spots", set=SMALL, callback=lambda t, e, f: seen.append((t, e, f.copy())))
    series = summary["series"]
    assert [t for t, _, _ in seen] == list(series["t"])
    assert [e for _, e, _ in seen] == list(series["e"])
    assert all(f.shape == (32, 32) and f.dtype == np.float64 for _, _, f in seen)
    # the field's extremes are the series' min and max lambda3
    assert [f.min() for _, _, f in seen] == list(series["min_lambda3"])
    assert [f.max() for _, _, f in seen] == list(series["max_lambda3"])


def test_every_calls_back_at_every_kth_output():
    seen = []
    summary = thinning.run("creasing-spots", set=SMALL, every=4, callback=lambda t, e, f: seen.append(t))
    assert seen == list(summary["series"]["t"][::4])


def test_the_callback_stops_the_run_by_returning_false():
    seen = []

    def third(t, e, field):
        seen.append(t)
        return len(seen) < 3

    summary = thinning.run("creasing-spots", set=SMALL, callback=third)
    assert summary["status"] == "interrupted"
    assert len(seen) == 3 and len(summary["series"]["t"]) == 3


def test_an_exception_in_the_callback_is_raised_after_the_run(tmp_path):
    def boom(t, e, field):
        raise ZeroDivisionError("from the callback")

    mcap = tmp_path / "boom.mcap"
    with pytest.raises(ZeroDivisionError, match="from the callback"):
        thinning.run("creasing-spots", set=SMALL, mcap=mcap, callback=boom)
    assert thinning.Recording(mcap).status == "interrupted"


def test_keyboard_interrupt_stops_a_long_run_within_a_second(tmp_path):
    mcap = tmp_path / "long.mcap"
    # below the threshold at a constant field: the run would go on for minutes
    stopped = seconds_to_stop_after_ctrl_c(
        lambda: thinning.run("creasing-below", set={"grid.n": [64, 64], "time.t_end": 1e4}, mcap=mcap))
    assert stopped < 1.0, f"stopped {stopped:.3f} s after the interrupt"
    rec = thinning.Recording(mcap)
    assert rec.status == "interrupted"
    assert len(rec) >= 2 and 0.0 < rec.times[-1] < 1e4


def test_bad_scenes_raise_scene_error_naming_the_key():
    with pytest.raises(thinning.SceneError, match="grid.n") as bad:
        thinning.run("creasing-spots", set={"grid.n": [0, 32]})
    assert isinstance(bad.value, ValueError)
    with pytest.raises(thinning.SceneError, match="time.t_endd"):
        thinning.run("creasing-spots", set={"time.t_endd": 1.0})
    with pytest.raises(thinning.SceneError, match="not a built-in scene"):
        thinning.run("no-such-scene")


def test_a_bad_scene_file_is_named(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(thinning.scene_text("creasing-spots").replace("[grid]", "[grid]\nbogus = 1"))
    with pytest.raises(thinning.SceneError, match="bad.toml"):
        thinning.run(path)
