"""A notebook's session with `thinning`, as a script (`python python/examples/notebook.py` from the
repository root): fit WLC-Gent to the shipped loading data with numpy alone, ask for the fitted
film's threshold, run a scene while watching it, and draw its last frame if matplotlib is there.
"""

import pathlib

import numpy as np

import thinning

ROOT = pathlib.Path(__file__).resolve().parents[2]

# 1. The loading data: E measured along four equibiaxial dead-load branches (dead_load,lambda,e).
lines = [l for l in (ROOT / "docs" / "fit-wlc-gent.csv").read_text().splitlines() if not l.startswith("#")]
columns = np.loadtxt(lines[1:], delimiter=",", unpack=True)
data = dict(zip(lines[0].split(","), columns))
loads = sorted(set(data["dead_load"]))


def misfit(b, jm):
    """The rms distance of the data from the branches E0(lambda) of wlc-gent:b,jm."""
    branches = thinning.curve("pullin-deadload", materials=f"wlc-gent:b={b},jm={jm}", dead_load=loads, points=400)
    residuals = []
    for s in loads:
        on = [i for i, (c, p) in enumerate(zip(branches["curve"], branches["param"])) if c == "e0" and p == f"s={s:g}"]
        lam, e0 = branches["lambda"][on], branches["e"][on]
        mine = data["dead_load"] == s
        residuals.append(np.interp(data["lambda"][mine], lam, e0) - data["e"][mine])
    return float(np.sqrt(np.mean(np.concatenate(residuals) ** 2)))


# a coarse grid, then a finer one around its best point: no optimiser needed
best = min(((misfit(b, jm), b, jm) for b in np.linspace(-8, -2, 7) for jm in np.linspace(50, 80, 7)))
_, b0, jm0 = best
best = min(((misfit(b, jm), b, jm) for b in np.linspace(b0 - 1, b0 + 1, 9) for jm in np.linspace(jm0 - 5, jm0 + 5, 9)))
rms, b, jm = best
material = f"wlc-gent:b={b:.3g},jm={jm:.4g}"
print(f"fitted {material} (rms {rms:.2e}); the data were made with wlc-gent:b=-5,jm=65")

# 2. The fitted film's threshold under a dead load of 2, in kV for a 1 mm, 40 kPa film.
onset = thinning.threshold("unconstrained", material=material, closure="equibiaxial", dead_load=2.0,
                           mu="40kPa", eps_r=4.7, thickness="1mm")
print(f"E_c = {onset['e_c']:.4f} ({onset['v_c_kv']:.2f} kV), first failure: {onset['mechanism']}")

# 3. A run, watched: the amplitude of lambda3 at each output, as a notebook would draw it.
amplitudes = []
summary = thinning.run("creasing-spots", set={"grid.n": [64, 64]},
                       callback=lambda t, e, field: amplitudes.append(field.std()))
print(f"{summary['status']} at t = {summary['t_final']}, pattern {summary['pattern']['kind']}, "
      f"{len(amplitudes)} outputs, amplitude {amplitudes[0]:.2e} -> {amplitudes[-1]:.2e}")

# 4. Its last frame, if matplotlib is installed.
try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib is not installed: no plot")
else:
    recording = ROOT / "target" / "notebook.mcap"
    thinning.run("creasing-spots", set={"grid.n": [64, 64]}, mcap=recording, overwrite=True)
    frames = thinning.Recording(recording)
    plt.imshow(frames.field(-1), origin="lower", cmap="viridis")
    plt.colorbar(label="lambda3")
    plt.title(f"t = {frames.times[-1]:g}, E = {frames.e[-1]:.3f}")
    plt.savefig(ROOT / "target" / "notebook.png", dpi=100)
    print("wrote target/notebook.png")
