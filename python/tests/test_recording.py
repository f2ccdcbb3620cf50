"""Recording: the arrays of `export --format npz`, bit for bit; unfinished and corrupt files."""

import numpy as np
import pytest

import thinning


@pytest.fixture(scope="module")
def recorded(tmp_path_factory, cli):
    d = tmp_path_factory.mktemp("rec")
    mcap = d / "spots.mcap"
    thinning.run("creasing-spots", set={"grid.n": [32, 48], "time.t_end": 4.0}, mcap=mcap)
    cli("export", str(mcap), "--format", "npz", "--out", str(d / "spots.npz"), json_out=False)
    return mcap, np.load(d / "spots.npz")


def test_fields_are_the_npz_export_bit_for_bit(recorded):
    mcap, npz = recorded
    rec = thinning.Recording(mcap)
    assert rec.fields.dtype == np.float32 and rec.fields.shape == (17, 48, 32)
    assert np.array_equal(rec.fields.view(np.uint32), npz["lambda3"].view(np.uint32))
    assert np.array_equal(rec.times, npz["t"]) and rec.times.dtype == np.float64
    assert np.array_equal(rec.e, npz["e"])
    assert rec.scene == str(npz["scene"])
    assert len(rec) == 17


def test_one_field_is_that_output_of_fields(recorded):
    mcap, npz = recorded
    rec = thinning.Recording(mcap)
    assert np.array_equal(rec.field(5), npz["lambda3"][5])
    assert np.array_equal(rec.field(-1), npz["lambda3"][-1])
    with pytest.raises(IndexError):
        rec.field(17)


def test_status_and_summary_are_the_end_record(recorded):
    rec = thinning.Recording(recorded[0])
    assert rec.status == "completed"
    assert rec.summary["status"] == "completed" and float(rec.summary["t_final"]) == 4.0


def test_an_unfinished_recording_reads_to_its_last_whole_chunk(recorded, tmp_path):
    data = recorded[0].read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) // 2])
    rec = thinning.Recording(cut)
    assert rec.status == "unfinished" and rec.summary is None
    assert 0 < len(rec) < 17
    assert np.array_equal(rec.fields, thinning.Recording(recorded[0]).fields[: len(rec)])


def test_a_corrupt_recording_raises_recording_error(recorded, tmp_path):
    data = bytearray(recorded[0].read_bytes())
    middle = len(data) // 2
    data[middle : middle + 64] = bytes(64)
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(bytes(data))
    with pytest.raises(thinning.RecordingError) as raised:
        thinning.Recording(bad)
    assert isinstance(raised.value, OSError)


def test_a_foreign_file_raises_recording_error(tmp_path):
    other = tmp_path / "notes.mcap"
    other.write_text("not a recording\n")
    with pytest.raises(thinning.RecordingError, match="notes.mcap"):
        thinning.Recording(other)
