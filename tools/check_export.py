#!/usr/bin/env python3
"""Check the exports of one recording as their users read them (python3 and numpy only).

    python3 tools/check_export.py RUN.npz VTI_DIR

The npz (thinning export REC --format npz) is loaded with numpy.load: t and e are float64 with
one value per output, lambda3 is float32 of shape [outputs, ny, nx], and the scene string parses
as TOML with the grid's n = [nx, ny]. When the scene has [units], the npz also holds 0-d mu_pa,
thickness_m, eps_r (and relaxation_time_s) and per output v_kv = e h sqrt(mu / (eps_r eps0)) / 1e3
(and t_s = t relaxation_time), each vti V_kV (and t_s) the npz's of the same output. Every .vti listed by the .pvd in VTI_DIR (thinning export
REC --format vti) is parsed with xml.etree: its WholeExtent is "0 nx-1 0 ny-1 0 0", its Spacing is
the scene's length / n, its lambda3 point data hold nx ny values, equal to the npz's frame of the
same output, and its time is the npz's t. Exits 1 naming the first mismatch.
"""

import sys
import tomllib
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

EPS0 = 8.8541878128e-12
# what a length written with a unit is in metres (a scene's grid.length may be "10 mm")
METRES = {"m": 1.0, "mm": 1e-3, "um": 1e-6, "µm": 1e-6}
UNITS_KEYS = {"mu_pa", "thickness_m", "eps_r", "v_kv"}
TIME_KEYS = {"relaxation_time_s", "t_s"}


def fail(message):
    print(f"check_export: {message}", file=sys.stderr)
    sys.exit(1)


def check(condition, message):
    if not condition:
        fail(message)


def length(value, h):
    """A scene's length in film thicknesses: a number, or a string "<number> <unit>" over h (m)."""
    if not isinstance(value, str):
        return value
    number = value.rstrip("mµu ")
    return float(number) * METRES[value[len(number):].strip()] / h


def check_units(path, archive, scene, t, e):
    """The physical arrays of an npz whose scene has [units]; the units (None without) and t_s."""
    units = scene.get("units")
    has_tau = units is not None and "relaxation_time" in units
    expected = {"t", "e", "lambda3", "scene"} | (UNITS_KEYS if units else set()) | (TIME_KEYS if has_tau else set())
    check(set(archive.files) == expected, f"{path}: arrays {sorted(archive.files)}, expected {sorted(expected)}")
    if units is None:
        return None, None
    mu, h, eps_r = (float(archive[k]) for k in ("mu_pa", "thickness_m", "eps_r"))
    check(eps_r == units["eps_r"], f"{path}: eps_r {eps_r}, the scene's {units['eps_r']}")
    v_kv = e * h * np.sqrt(mu / (eps_r * EPS0)) / 1e3
    check(np.allclose(archive["v_kv"], v_kv, rtol=1e-12, atol=0), f"{path}: v_kv is not e h sqrt(mu/eps) in kV")
    t_s = None
    if has_tau:
        t_s = t * float(archive["relaxation_time_s"])
        check(np.array_equal(archive["t_s"], t_s), f"{path}: t_s is not t x relaxation_time_s")
    return (h, archive["v_kv"]), t_s


def check_npz(path):
    with np.load(path) as archive:
        t, e, lambda3 = archive["t"], archive["e"], archive["lambda3"]
        scene = str(archive["scene"])
        try:
            scene = tomllib.loads(scene)
            grid = scene["grid"]
        except (tomllib.TOMLDecodeError, KeyError) as err:
            fail(f"{path}: the scene is not TOML with a [grid]: {err}")
        units, t_s = check_units(path, archive, scene, t, e)
    check(lambda3.dtype == np.float32, f"{path}: lambda3 is {lambda3.dtype}, not float32")
    check(lambda3.ndim == 3 and lambda3.shape[0] > 0, f"{path}: lambda3 has shape {lambda3.shape}")
    for name, a in (("t", t), ("e", e)):
        check(a.dtype == np.float64, f"{path}: {name} is {a.dtype}, not float64")
        check(a.shape == (lambda3.shape[0],), f"{path}: {name} has shape {a.shape}, lambda3 {lambda3.shape}")
    _, ny, nx = lambda3.shape
    check(list(grid["n"]) == [nx, ny], f"{path}: grid.n = {grid['n']}, lambda3 has [nx, ny] = [{nx}, {ny}]")
    h = units[0] if units else None
    spacing = [length(grid["length"][0], h) / nx, length(grid["length"][1], h) / ny]
    physical = (units[1] if units else None, t_s)
    return t, lambda3, spacing, physical


def check_vti(path, frame, t, spacing, physical):
    root = ET.parse(path).getroot()
    check(root.get("type") == "ImageData", f"{path}: VTKFile type {root.get('type')}")
    image = root.find("ImageData")
    ny, nx = frame.shape
    extent = f"0 {nx - 1} 0 {ny - 1} 0 0"
    check(image.get("WholeExtent") == extent, f"{path}: WholeExtent {image.get('WholeExtent')}, expected {extent}")
    got = [float(v) for v in image.get("Spacing").split()]
    check(np.allclose(got, spacing + [1.0], rtol=1e-12), f"{path}: Spacing {got}, expected {spacing + [1.0]}")
    arrays = {a.get("Name"): a for a in image.iter("DataArray")}
    lambda3 = arrays.get("lambda3")
    check(lambda3 is not None and lambda3.get("type") == "Float32", f"{path}: no Float32 DataArray lambda3")
    values = np.array(lambda3.text.split(), dtype=np.float32)
    check(values.size == nx * ny, f"{path}: {values.size} values, expected {nx} x {ny}")
    check(np.array_equal(values.reshape(ny, nx), frame), f"{path}: lambda3 differs from the npz's frame")
    time = float(arrays["TimeValue"].text)
    check(time == t, f"{path}: TimeValue {time}, the npz's t {t}")
    for name, value in zip(("V_kV", "t_s"), physical):
        check((name in arrays) == (value is not None), f"{path}: field data {name} present: {name in arrays}")
        if value is not None:
            got = float(arrays[name].text)
            check(got == value, f"{path}: {name} {got}, the npz's {value}")


def main(argv):
    if len(argv) != 3:
        fail("usage: check_export.py RUN.npz VTI_DIR")
    npz, vti_dir = Path(argv[1]), Path(argv[2])
    t, lambda3, spacing, (v_kv, t_s) = check_npz(npz)
    series = list(vti_dir.glob("*.pvd"))
    check(len(series) == 1, f"{vti_dir}: {len(series)} .pvd files, expected one")
    datasets = ET.parse(series[0]).getroot().find("Collection").findall("DataSet")
    check(len(datasets) == lambda3.shape[0], f"{series[0]}: {len(datasets)} files, the npz {lambda3.shape[0]} outputs")
    for k, dataset in enumerate(datasets):
        check(float(dataset.get("timestep")) == t[k], f"{series[0]}: timestep {dataset.get('timestep')} at {k}, t {t[k]}")
        physical = (None if v_kv is None else v_kv[k], None if t_s is None else t_s[k])
        check_vti(vti_dir / dataset.get("file"), lambda3[k], t[k], spacing, physical)
    print(f"check_export: {npz} and {series[0]}: {lambda3.shape[0]} outputs of {lambda3.shape[2]} x {lambda3.shape[1]} agree")


if __name__ == "__main__":
    main(sys.argv)
