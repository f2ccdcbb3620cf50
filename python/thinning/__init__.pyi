"""Type stubs of `thinning`: the engine of the `thinning` command from Python."""

import os
import pathlib
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

class SceneError(ValueError):
    """A scene that is not valid; the message names the key (and the file)."""

class RecordingError(OSError):
    """A recording that is corrupt, is not a thinning recording, or cannot be written."""

Quantity = Union[float, str]
Path = Union[str, "os.PathLike[str]"]

def threshold(
    film: str,
    material: str = "neo-hookean",
    stretch: Optional[Tuple[float, float]] = None,
    kappa: Optional[float] = None,
    closure: Optional[str] = None,
    dead_load: Optional[float] = None,
    lambda1: Optional[float] = None,
    traction: Optional[float] = None,
    *,
    mu: Optional[Quantity] = None,
    eps_r: Optional[float] = None,
    thickness: Optional[Quantity] = None,
) -> Dict[str, Any]:
    """The onset of catastrophic thinning of one film: the dict of `thinning threshold --json`."""

def table() -> Dict[str, Any]:
    """The paper's Table 1 with the computed values: the dict of `thinning table --json`."""

def precursor(
    film: str,
    e: float,
    material: str = "neo-hookean",
    stretch: Optional[Tuple[float, float]] = None,
    kappa: Optional[float] = None,
    closure: Optional[str] = None,
    dead_load: Optional[float] = None,
    lambda1: Optional[float] = None,
    traction: Optional[float] = None,
    beta: Optional[float] = None,
) -> Dict[str, Any]:
    """The linear theory of the homogeneous state at the field `e`: `thinning precursor --json`."""

def curve(
    name: str,
    materials: Union[None, str, Sequence[str]] = None,
    dead_load: Union[None, float, Sequence[float]] = None,
    lambda1: Union[None, float, Sequence[float]] = None,
    traction: float = 0.0,
    points: int = 1000,
    *,
    mu: Optional[Quantity] = None,
    eps_r: Optional[float] = None,
    thickness: Optional[Quantity] = None,
) -> Dict[str, Any]:
    """One of the paper's figures as the columns of `thinning curve NAME`'s CSV: `curve`, `param`
    (lists of str), `lambda`, `e` (float64 arrays) and `title`; with `mu`, `eps_r` and
    `thickness` the pull-in figures in kV and kPa (`voltage_kv`, and `dead_load_kpa` for the
    dead loads)."""

def scenes() -> Dict[str, str]:
    """The built-in scenes: name -> what each shows."""

def scene_text(name: str) -> str:
    """A built-in scene's TOML text."""

def run(
    scene: Union[str, "os.PathLike[str]"] = "creasing-spots",
    set: Optional[Mapping[str, Any]] = None,
    mcap: Optional[Path] = None,
    overwrite: bool = False,
    progress: bool = False,
    callback: Optional[Callable[[float, float, npt.NDArray[np.float64]], Optional[bool]]] = None,
    every: Optional[int] = None,
) -> Dict[str, Any]:
    """Run a scene: the summary of `thinning run --json`, each `series` entry a float64 array.
    Ctrl-C stops the run, finishes the recording and raises KeyboardInterrupt."""

class Recording:
    """A recording of a run, read with the library's reader (unfinished: up to its last whole
    chunk; corrupt: RecordingError). Opening reads the whole recording once: times, E, scene,
    end record, and the fields when they total at most 1 GiB (then kept). A larger recording's
    fields are read on first use of `fields` (all, then kept) or one by one with `field(i)`."""

    def __init__(self, path: Path) -> None: ...
    @property
    def times(self) -> npt.NDArray[np.float64]:
        """t of each output."""
    @property
    def e(self) -> npt.NDArray[np.float64]:
        """E of each output."""
    @property
    def fields(self) -> npt.NDArray[np.float32]:
        """lambda3 of every output, shape (outputs, ny, nx)."""
    def field(self, i: int) -> npt.NDArray[np.float32]:
        """lambda3 of output i, shape (ny, nx)."""
    @property
    def scene(self) -> str:
        """The scene with its overrides (TOML)."""
    @property
    def status(self) -> str:
        """How the run ended, or `unfinished`."""
    @property
    def summary(self) -> Optional[Dict[str, str]]:
        """The end record, or None for an unfinished recording."""
    @property
    def path(self) -> pathlib.Path:
        """The recording's file."""
    def __len__(self) -> int: ...

def sweep(
    sweep_file: Path, out: Path, jobs: Optional[int] = None
) -> Union[Dict[str, Union[npt.NDArray[np.float64], List[str]]], Any]:
    """Run the sweep of ``sweep_file`` into ``out`` as ``thinning sweep`` does (resuming the runs
    written), ``jobs`` runs at once (1 by default) sharing the cores as the CLI does
    (RAYON_NUM_THREADS, else a Slurm job's SLURM_CPUS_PER_TASK, else the machine's);
    ``read_results(out)``. Ctrl-C raises KeyboardInterrupt, ``out`` left resumable."""

def read_results(dir: Path) -> Union[Dict[str, Union[npt.NDArray[np.float64], List[str]]], Any]:
    """A sweep's results table: a dict column -> values (a pandas DataFrame with pandas)."""
