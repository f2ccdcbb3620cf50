"""threshold, table, precursor, curve, scenes: the CLI's JSON for the same input."""

import io

import numpy as np
import pytest

import thinning
from conftest import assert_close


def test_version_is_the_crate_version(cli):
    out = cli("--version", json_out=False)
    assert out.split() == ["thinning", thinning.__version__]


@pytest.mark.parametrize(
    "kwargs, flags",
    [
        (dict(film="constrained", stretch=(2.0, 1.0)), ["--film", "constrained", "--stretch", "2,1"]),
        (
            dict(film="constrained", stretch=(1.5, 1.5), kappa=100.0, material="gent:jm=50"),
            ["--film", "constrained", "--stretch", "1.5,1.5", "--kappa", "100", "--material", "gent:jm=50"],
        ),
        (
            dict(film="unconstrained", closure="equibiaxial", dead_load=1.0, mu="40kPa", eps_r=4.7, thickness="1mm"),
            ["--film", "unconstrained", "--closure", "equibiaxial", "--dead-load", "1",
             "--mu", "40kPa", "--eps-r", "4.7", "--thickness", "1mm"],
        ),
        (
            dict(film="unconstrained", closure="fixed-lambda1", lambda1=2.0, traction=0.5),
            ["--film", "unconstrained", "--closure", "fixed-lambda1", "--lambda1", "2", "--traction", "0.5"],
        ),
    ],
)
def test_threshold_is_the_cli_json(cli, kwargs, flags):
    assert_close(thinning.threshold(**kwargs), cli("threshold", *flags, "--json"))


def test_threshold_of_a_film_without_prestretch_is_the_cli_at_1_1(cli):
    ours = thinning.threshold("constrained")
    assert_close(ours, cli("threshold", "--film", "constrained", "--stretch", "1,1", "--json"))
    assert ours["e_c"] > 0


def test_table_is_the_cli_json(cli):
    assert_close(thinning.table(), cli("table", "--json"))


@pytest.mark.parametrize(
    "kwargs, flags",
    [
        (dict(film="constrained", e=0.9, stretch=(1.2, 1.2), beta=0.05),
         ["--film", "constrained", "--stretch", "1.2,1.2", "--e", "0.9", "--beta", "0.05"]),
        (dict(film="unconstrained", e=0.5, closure="equibiaxial", dead_load=0.5),
         ["--film", "unconstrained", "--closure", "equibiaxial", "--dead-load", "0.5", "--e", "0.5"]),
    ],
)
def test_precursor_is_the_cli_json(cli, kwargs, flags):
    assert_close(thinning.precursor(**kwargs), cli("precursor", *flags, "--json"))


def test_curve_columns_are_the_cli_csv(cli):
    csv = cli("curve", "pullin-deadload", "--dead-load", "0.5,2", "--points", "50", "--out", "-", json_out=False)
    rows = [line.split(",") for line in io.StringIO(csv).read().splitlines()]
    assert rows[0] == ["curve", "param", "lambda", "e"]
    ours = thinning.curve("pullin-deadload", dead_load=[0.5, 2.0], points=50)
    assert ours["curve"] == [r[0] for r in rows[1:]]
    assert ours["param"] == [r[1] for r in rows[1:]]
    assert ours["lambda"].dtype == np.float64
    # the CSV writes the shortest decimal that reads back as the same f64
    assert np.array_equal(ours["lambda"], np.array([float(r[2]) for r in rows[1:]]))
    assert np.array_equal(ours["e"], np.array([float(r[3]) for r in rows[1:]]))


def test_scenes_are_the_cli_list(cli):
    listing = cli("scenes", json_out=False).splitlines()
    ours = thinning.scenes()
    assert [line.split()[0] for line in listing] == list(ours)
    assert thinning.scene_text("creasing-stripes") == cli("scenes", "show", "creasing-stripes", json_out=False)


def test_bad_film_input_names_the_argument():
    with pytest.raises(ValueError, match="material"):
        thinning.threshold("constrained", material="rubber")
    with pytest.raises(ValueError, match="closure does not apply to film='constrained'"):
        thinning.threshold("constrained", closure="equibiaxial")
    with pytest.raises(ValueError, match="needs lambda1"):
        thinning.threshold("unconstrained", closure="fixed-lambda1")
    with pytest.raises(ValueError, match="mu, eps_r and thickness go together"):
        thinning.threshold("constrained", mu="40kPa")
    with pytest.raises(ValueError, match="beta=-1 is not allowed"):
        thinning.precursor("constrained", 0.5, beta=-1.0)


def test_curve_in_kilovolts_is_the_cli_csv(cli):
    units = ["--mu", "20.5kPa", "--eps-r", "4.7", "--thickness", "0.5mm"]
    csv = cli("curve", "pullin-deadload", "--dead-load", "0.5,2", "--points", "50", *units, "--out", "-",
              json_out=False)
    rows = [line.split(",") for line in io.StringIO(csv).read().splitlines()]
    assert rows[0] == ["curve", "dead_load_kpa", "lambda", "voltage_kv"]
    ours = thinning.curve("pullin-deadload", dead_load=[0.5, 2.0], points=50, mu="20.5kPa", eps_r=4.7,
                          thickness="0.5mm")
    assert ours["dead_load_kpa"] == [r[1] for r in rows[1:]]
    assert np.array_equal(ours["voltage_kv"], np.array([float(r[3]) for r in rows[1:]]))
    plain = thinning.curve("pullin-deadload", dead_load=[0.5, 2.0], points=50)
    # 0.5 mm of a 20.5 kPa, eps_r 4.7 film: V = E h sqrt(mu / (eps_r eps_0))
    kv_per_e = 1e-3 * 0.5e-3 * np.sqrt(20.5e3 / (4.7 * 8.8541878128e-12))
    assert np.allclose(ours["voltage_kv"], plain["e"] * kv_per_e, rtol=1e-9, atol=0)
    with pytest.raises(ValueError, match="do not apply to creasing-uniaxial"):
        thinning.curve("creasing-uniaxial", mu="20.5kPa", eps_r=4.7, thickness="0.5mm")
    with pytest.raises(ValueError, match="mu, eps_r and thickness go together for dimensional output: missing eps_r, thickness"):
        thinning.curve("pullin-deadload", mu="20.5kPa")
