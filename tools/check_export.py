#!/usr/bin/env python3
"""Check the exports of one recording as their users read them (python3 and numpy only).

    python3 tools/check_export.py RUN.npz VTI_DIR

The npz (thinning export REC --format npz) is loaded with numpy.load: t and e are float64 with
one value per output, lambda3 is float32 of shape [outputs, ny, nx], and the scene string parses
as TOML with the grid's n = [nx, ny]. Every .vti listed by the .pvd in VTI_DIR (thinning export
REC --format vti) is parsed with xml.etree: its WholeExtent is "0 nx-1 0 ny-1 0 0", its Spacing is
the scene's length / n, its lambda3 point data hold nx ny values, equal to the npz's frame of the
same output, and its time is the npz's t. Exits 1 naming the first mismatch.
"""

import sys
import tomllib
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np


def fail(message):
    print(f"check_export: {message}", file=sys.stderr)
    sys.exit(1)


def check(condition, message):
    if not condition:
        fail(message)


def check_npz(path):
    with np.load(path) as archive:
        check(set(archive.files) == {"t", "e", "lambda3", "scene"}, f"{path}: arrays {archive.files}")
        t, e, lambda3 = archive["t"], archive["e"], archive["lambda3"]
        scene = str(archive["scene"])
    check(lambda3.dtype == np.float32, f"{path}: lambda3 is {lambda3.dtype}, not float32")
    check(lambda3.ndim == 3 and lambda3.shape[0] > 0, f"{path}: lambda3 has shape {lambda3.shape}")
    for name, a in (("t", t), ("e", e)):
        check(a.dtype == np.float64, f"{path}: {name} is {a.dtype}, not float64")
        check(a.shape == (lambda3.shape[0],), f"{path}: {name} has shape {a.shape}, lambda3 {lambda3.shape}")
    try:
        grid = tomllib.loads(scene)["grid"]
    except (tomllib.TOMLDecodeError, KeyError) as err:
        fail(f"{path}: the scene is not TOML with a [grid]: {err}")
    _, ny, nx = lambda3.shape
    check(list(grid["n"]) == [nx, ny], f"{path}: grid.n = {grid['n']}, lambda3 has [nx, ny] = [{nx}, {ny}]")
    return t, lambda3, [grid["length"][0] / nx, grid["length"][1] / ny]


def check_vti(path, frame, t, spacing):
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


def main(argv):
    if len(argv) != 3:
        fail("usage: check_export.py RUN.npz VTI_DIR")
    npz, vti_dir = Path(argv[1]), Path(argv[2])
    t, lambda3, spacing = check_npz(npz)
    series = list(vti_dir.glob("*.pvd"))
    check(len(series) == 1, f"{vti_dir}: {len(series)} .pvd files, expected one")
    datasets = ET.parse(series[0]).getroot().find("Collection").findall("DataSet")
    check(len(datasets) == lambda3.shape[0], f"{series[0]}: {len(datasets)} files, the npz {lambda3.shape[0]} outputs")
    for k, dataset in enumerate(datasets):
        check(float(dataset.get("timestep")) == t[k], f"{series[0]}: timestep {dataset.get('timestep')} at {k}, t {t[k]}")
        check_vti(vti_dir / dataset.get("file"), lambda3[k], t[k], spacing)
    print(f"check_export: {npz} and {series[0]}: {lambda3.shape[0]} outputs of {lambda3.shape[2]} x {lambda3.shape[1]} agree")


if __name__ == "__main__":
    main(sys.argv)
