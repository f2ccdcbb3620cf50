"""Catastrophic thinning of dielectric elastomer films, from Python.

The linear theory (``threshold``, ``table``, ``precursor``, ``curve``), the built-in scenes
(``scenes``, ``scene_text``), runs (``run``) and their recordings (``Recording``), and sweeps
and their results (``sweep``, ``read_results``): the engine of the ``thinning`` command, called in-process. The dicts
returned are the command's ``--json`` output (numbers that are not finite are ``None``, as
``null`` there); the series of a run and the fields are numpy arrays.
"""

import json as _json
import os as _os

import numpy as _np

from thinning import _thinning
from thinning._thinning import Recording, RecordingError, SceneError, __version__

__all__ = [
    "__version__",
    "SceneError",
    "RecordingError",
    "threshold",
    "table",
    "precursor",
    "curve",
    "scenes",
    "scene_text",
    "run",
    "Recording",
    "sweep",
    "read_results",
]


def _units(units):
    allowed = {"mu", "eps_r", "thickness"}
    unknown = sorted(set(units) - allowed)
    if unknown:
        raise TypeError(f"unexpected keyword argument(s) {', '.join(unknown)} (units: mu, eps_r, thickness)")
    return units


def threshold(film, material="neo-hookean", stretch=None, kappa=None, closure=None, dead_load=None,
              lambda1=None, traction=None, **units):
    """The onset of catastrophic thinning of one film: the dict of ``thinning threshold --json``.

    ``film`` is ``"constrained"`` (with ``stretch=(l1, l2)``, optional ``kappa``) or
    ``"unconstrained"`` (with ``closure="equibiaxial"`` and ``dead_load``, or
    ``closure="fixed-lambda1"`` with ``lambda1`` and ``traction``). With ``mu`` (Pa, or a string
    such as ``"20.5kPa"``), ``eps_r`` and ``thickness`` (m, or ``"0.5mm"``) the threshold voltage
    in kV is added (``v_c_kv``). Bad input raises ValueError naming the argument.
    """
    if stretch is None and film == "constrained" and closure is None:
        stretch = (1.0, 1.0)
    text = _thinning.threshold(film, material, _pair(stretch), kappa, closure, dead_load, lambda1, traction,
                               **_units(units))
    return _json.loads(text)


def _pair(stretch):
    return None if stretch is None else tuple(float(v) for v in stretch)


def table():
    """The paper's Table 1 with the computed values: the dict of ``thinning table --json``."""
    return _json.loads(_thinning.table())


def precursor(film, e, material="neo-hookean", stretch=None, kappa=None, closure=None, dead_load=None,
              lambda1=None, traction=None, beta=None):
    """The linear theory of the homogeneous state at the field ``e``: the dict of ``thinning
    precursor --json`` (a constrained film's ``kappa`` defaults to 1000, as there)."""
    if stretch is None and film == "constrained" and closure is None:
        stretch = (1.0, 1.0)
    text = _thinning.precursor(film, float(e), material, _pair(stretch), kappa, closure, dead_load, lambda1,
                               traction, beta)
    return _json.loads(text)


def curve(name, materials=None, dead_load=None, lambda1=None, traction=0.0, points=1000, **units):
    """The data of one of the paper's figures (``thinning curve NAME``): a dict of the CSV's
    columns, ``curve`` and ``param`` (lists of str), ``lambda`` and ``e`` (float64 arrays), and
    ``title``.

    ``name``: ``"creasing-uniaxial"`` (``materials``: a list of specs, default Arruda-Boyce
    n = 2..7), ``"pullin-deadload"`` (one material, ``dead_load`` a list) or
    ``"pullin-fixed-lambda1"`` (one material, ``lambda1`` a list, ``traction``). With ``mu``,
    ``eps_r`` and ``thickness`` (as ``threshold`` takes them) the pull-in figures are in kV and
    kPa, under the CSV's column names (``voltage_kv``; ``dead_load_kpa`` for the dead loads).
    """
    if isinstance(materials, str):
        materials = [materials]
    return _thinning.curve(name, materials, _floats(dead_load), _floats(lambda1), float(traction), int(points),
                           **_units(units))


def _floats(values):
    if values is None:
        return None
    if isinstance(values, (int, float)):
        return [float(values)]
    return [float(v) for v in values]


def scenes():
    """The built-in scenes: a dict name -> what each shows (``thinning scenes``)."""
    return _thinning.scenes()


def scene_text(name):
    """A built-in scene's TOML text, exactly what ``run(name)`` runs."""
    return _thinning.scene_text(name)


def _toml(value):
    """A Python value as a TOML value for an override."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float, _np.integer, _np.floating)):
        return repr(float(value)) if isinstance(value, (float, _np.floating)) else str(int(value))
    if isinstance(value, str):
        return _json.dumps(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k} = {_toml(v)}" for k, v in value.items()) + "}"
    raise TypeError(f"cannot write {value!r} as a TOML value")


def _scene_source(scene):
    """The TOML text of ``scene`` (a path, a built-in name or TOML text) and its file, if any."""
    if isinstance(scene, _os.PathLike) or (isinstance(scene, str) and "\n" not in scene and _os.path.isfile(scene)):
        path = _os.fspath(scene)
        with open(path, encoding="utf-8") as f:
            return f.read(), path
    if scene in _thinning.scenes():
        return _thinning.scene_text(scene), None
    if "\n" in scene or "=" in scene:
        return scene, None
    names = ", ".join(_thinning.scenes())
    raise SceneError(f"scene '{scene}': no such file, and not a built-in scene ({names})")


def _series(summary):
    summary["series"] = {k: _np.asarray([_np.nan if v is None else v for v in col], dtype=_np.float64)
                         for k, col in summary["series"].items()}
    return summary


def run(scene="creasing-spots", set=None, mcap=None, overwrite=False, progress=False, callback=None, every=None):
    """Run a scene: the summary of ``thinning run --json`` as a dict, each ``series`` entry a
    float64 numpy array (``None`` in the JSON is NaN there).

    ``scene``: a built-in name (``scenes()``), a path, or TOML text. ``set``: a dict of dotted
    keys, ``{"grid.n": [64, 64], "time.t_end": 10.0}``, as ``--set`` (bad ones raise SceneError
    naming the key). ``mcap``: record the run there (else where the scene's ``output.mcap``
    says; ``overwrite`` replaces an existing file; the scene's ``output.summary`` is not written:
    the summary is what this returns). ``callback(t, e, field)`` is called at every
    ``every``-th output (default each) with lambda3 as a float64 array ``(ny, nx)``; returning
    False stops the run (status ``interrupted``). ``progress`` prints t and E at each output on
    stderr. The GIL is released while the run steps; Ctrl-C stops it before its next step,
    finishes the recording and raises KeyboardInterrupt.
    """
    text, path = _scene_source(scene)
    sets = [f"{k}={_toml(v)}" for k, v in (set or {}).items()]
    call = callback
    if progress:
        import sys

        def call(t, e, field):
            sys.stderr.write(f"\rt {t:.3f}  E {e:.4f}")
            sys.stderr.flush()
            return None if callback is None else callback(t, e, field)

    summary = _thinning.run(text, sets, path, None if mcap is None else _os.fspath(mcap), overwrite, call,
                            1 if every is None else int(every))
    if progress:
        import sys

        sys.stderr.write("\n")
    return _series(_json.loads(summary))


def _column(values):
    try:
        return _np.asarray([_np.nan if v == "" else float(v) for v in values], dtype=_np.float64)
    except ValueError:
        return list(values)


def sweep(sweep_file, out, jobs=None):
    """Run the sweep of the file ``sweep_file`` into the directory ``out``, as ``thinning sweep
    SWEEP --out OUT --jobs J`` does (the directory's lock; the runs whose file is there are not
    run again; ``results.csv`` written atomically once every run is); ``jobs`` runs at once
    (default 1), each on its share of the cores, counted as the command counts them
    (RAYON_NUM_THREADS, else a Slurm job's SLURM_CPUS_PER_TASK, else the machine's; a bad
    SLURM_CPUS_PER_TASK raises ValueError). Returns ``read_results(out)``.

    A bad sweep or scene raises SceneError naming the key (and the file); a file that cannot
    be read or written, OSError; a run that fails in its middle, RuntimeError (after the table
    is written). The GIL is released while the runs step; Ctrl-C stops the runs in progress
    before their next step (they write nothing: calling again resumes) and raises
    KeyboardInterrupt. No run's memory is checked (as ``run``, unlike the command).
    """
    _thinning.sweep(_os.fspath(sweep_file), _os.fspath(out), None if jobs is None else int(jobs))
    return read_results(out)


def read_results(dir):
    """A sweep's results table (``DIR/results.csv``, checked against ``DIR/sweep.toml``): a dict
    column -> values, numeric columns as float64 arrays (an empty field is NaN), the others as
    lists of str; a pandas DataFrame of the same columns when pandas is installed."""
    columns, rows = _thinning.read_results(_os.fspath(dir))
    table = {c: _column([r[i] for r in rows]) for i, c in enumerate(columns)}
    try:
        import pandas
    except ImportError:
        return table
    return pandas.DataFrame(table)
