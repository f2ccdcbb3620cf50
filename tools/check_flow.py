#!/usr/bin/env python3
"""An independent value check of a `thinning` recording: the flow advanced again in numpy.

    python3 tools/check_flow.py REC.mcap

Reads the recording's attached scene (scene.toml), advances the dissipative flow (5.1) of
docs/model.md on the scene's film, material, grid, dt and voltage protocol with this file's own
numpy code (the film energies (3.1)-(3.5) and the materials of section 2 typed out here, their
derivatives by a second-order forward jet), and compares every recorded output with it: the
/lambda3 frame, and the /stats `t`, `e`, `energy`, `energy_homogeneous`, `min_lambda3`,
`max_lambda3` and `amplitude`. The messages are read through tools/check_mcap.py's readers (the
`mcap` and `mcap-protobuf-support` packages), not the simulator's.

Exit codes: 0 when every output agrees within the bounds below (the largest differences are
printed); 1 when one does not (the output, the value, both numbers and the bound are printed);
2 when the scene is one this check cannot advance, with the reason: a scheme other than euler,
an adaptive step, seeded initial noise or thermal fluctuations (ChaCha8 streams not reproduced
here), a breakdown field, a [units] section, a material outside the four of section 2, a run that
did not complete, a step the simulator would have halved (lambda3 leaving the model's domain),
or an unconstrained film on a ramp whose steps the simulator cut (its E bound near the fold).

The scheme (docs/simulator.md, docs/model.md section 6): pseudo-spectral on the periodic grid,
derivatives i k with the Nyquist mode's first derivative zero (its k^2 kept), the flux form
G = phi' + a1' g1^2 + a2' g2^2 - 2 D1(a1 g1) - 2 D2(a2 g2), and the stabilised semi-implicit Euler
step u^{n+1} = (u^n + dt (Lambda_s u^n - G^n)) / (1 + dt Lambda), Lambda_s = S + 2 A1 k1^2 + 2 A2 k2^2,
Lambda = Lambda_s + 2 beta |k|^4, G^n at E(t_n). S, A1, A2 cover the bounds of the second variation
(s_need = max |phi''| + sum_i |a_i''| g_i^2 + 2 |a_i' g_i|, a_i_need = max |a_i| + |a_i' g_i|): set to
1.25 x the need of the initial state, raised to 1.25 x the need of an accepted state that needs
more, never lowered; a candidate needing more than twice the constants in force raises them and
is stepped again. The energy is mean_x psi (3.1) with spectral gradients. The initial field is
the homogeneous state at E(0) (the largest root of phi' = 0, solved here) plus the scene's
cosine modes, a closed form; scenes for this check set `initial.noise = 0`.

The bounds. /stats values are float64 JSON: they agree to 1e-10 relative (min, max lambda3 and
the amplitude relative to the mean lambda3, the length they are measured in; the two energies,
which cross zero on a ramp, relative to their largest magnitude over the run). Two
implementations of the same float64 arithmetic in another order (other FFTs, other sums) differ
by round-off, ~1e-16 per operation; over N steps of a flow that does not amplify (below E_c every
mode decays) that grows at most like N x 1e-16, 1e-13 for a thousand steps: 1e-10 leaves room and
still sees any change of the model, which shows at 1e-6 or more. /lambda3 frames are float32 (a
foxglove.Grid of FLOAT32 cells): a frame is the float64 field rounded once, so it agrees with this
field to float32 rounding, 2^-24 = 6.0e-8 relative, plus the 1e-10 above.

Needs Python 3.11+ for `tomllib` (on older Pythons the `tomli` package, if installed, reads the
scene; else exit 2 saying so), numpy, and check_mcap.py's packages (`pip install mcap
mcap-protobuf-support numpy`).
"""

import math
import os
import struct
import sys

import numpy as np
from mcap.exceptions import McapError

sys.dont_write_bytecode = True  # no __pycache__ beside the tools
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from check_mcap import FLOAT32, DecoderFactory, JsonDecoderFactory, make_reader  # noqa: E402

try:
    import tomllib
except ModuleNotFoundError:  # Python < 3.11
    try:
        import tomli as tomllib
    except ModuleNotFoundError:
        tomllib = None

STATS_BOUND = 1e-10
FRAME_BOUND = 2.0**-24 + STATS_BOUND
HEADROOM = 1.25


class Unsupported(Exception):
    """A recording this check cannot read, or a scene it cannot advance (exit 2)."""


def cannot(why):
    return Unsupported(f"cannot advance this recording's scene: {why}")


# ---- second-order forward jets: value, d/du, d2/du2 of expressions in u ------------------------


class Jet:
    def __init__(self, v, d=0.0, dd=0.0):
        self.v, self.d, self.dd = v, d, dd

    def __add__(self, o):
        o = jet(o)
        return Jet(self.v + o.v, self.d + o.d, self.dd + o.dd)

    __radd__ = __add__

    def __neg__(self):
        return Jet(-self.v, -self.d, -self.dd)

    def __sub__(self, o):
        return self + (-jet(o))

    def __rsub__(self, o):
        return jet(o) - self

    def __mul__(self, o):
        o = jet(o)
        return Jet(self.v * o.v, self.d * o.v + self.v * o.d, self.dd * o.v + 2.0 * self.d * o.d + self.v * o.dd)

    __rmul__ = __mul__

    def __truediv__(self, o):
        return self * jet(o).inverse()

    def __rtruediv__(self, o):
        return jet(o) * self.inverse()

    def inverse(self):
        r = 1.0 / self.v
        return Jet(r, -self.d * r * r, (2.0 * self.d * self.d * r - self.dd) * r * r)

    def __pow__(self, p):
        """x^p for a constant p."""
        f = self.v**p
        f1 = p * self.v ** (p - 1.0)
        f2 = p * (p - 1.0) * self.v ** (p - 2.0)
        return Jet(f, f1 * self.d, f2 * self.d * self.d + f1 * self.dd)


def jet(x):
    return x if isinstance(x, Jet) else Jet(x)


def log(x):
    r = 1.0 / x.v
    return Jet(np.log(x.v), x.d * r, x.dd * r - x.d * x.d * r * r)


# ---- materials, docs/model.md section 2: W(I) and W'(I) / mu, jet or float in, same out --------


def material(spec):
    """(W, W', the largest I - 3 allowed) of a material spec, as the scene names it."""
    name, _, params = spec.partition(":")
    kv = dict(p.split("=", 1) for p in params.split(",")) if params else {}
    try:
        kv = {k: float(v) for k, v in kv.items()}
    except ValueError as e:
        raise cannot(f"film.material '{spec}': {e}") from None
    if name == "neo-hookean" and not kv:
        return (lambda i: 0.5 * (i - 3.0)), (lambda i: 0.5 + 0.0 * i), math.inf
    if name == "gent" and set(kv) == {"jm"}:
        jm = kv["jm"]
        return (lambda i: -0.5 * jm * log(1.0 - (i - 3.0) / jm)), (lambda i: 0.5 / (1.0 - (i - 3.0) / jm)), jm
    if name == "arruda-boyce" and set(kv) == {"n"}:
        n = kv["n"]
        c = [1 / 2, 1 / (20 * n), 11 / (1050 * n**2), 19 / (7000 * n**3), 519 / (673750 * n**4)]
        c0 = 1.0 / (1 + 3 / (5 * n) + 99 / (175 * n**2) + 513 / (875 * n**3) + 42039 / (67375 * n**4))

        def w(i):
            return c0 * sum(ck * (i ** (k + 1) - 3.0 ** (k + 1)) for k, ck in enumerate(c))

        def w1(i):
            return c0 * sum((k + 1) * ck * i**k for k, ck in enumerate(c))

        return w, w1, math.inf
    if name == "wlc-gent" and set(kv) == {"b", "jm"}:
        b, jm = kv["b"], kv["jm"]
        c, q = 0.5 * (1 + b) / (1 + 2 * b) * jm, b / (1 + b)

        def w(i):
            x = i - 3.0
            return c * log((q * x + jm) / (jm - x))

        def w1(i):
            x = i - 3.0
            return c * (q / (q * x + jm) + 1.0 / (jm - x))

        return w, w1, jm
    raise cannot(f"film.material '{spec}' is none of neo-hookean, arruda-boyce:n=N, gent:jm=JM, wlc-gent:b=B,jm=JM")


# ---- films, docs/model.md (3.2)-(3.5): phi, a1, a2 as jets in u = lambda3 ----------------------


def film_density(film, u, e):
    """phi, a1, a2 (jets in u) of `film` at the points `u` (an array) and field `e`."""
    x = Jet(u, np.ones_like(u), np.zeros_like(u))
    w, w1 = film["w"], film["w1"]
    e2 = e * e
    if film["kind"] == "constrained":
        l1, l2 = film["stretch"]
        j = l1 * l2
        big_j = j * x
        ibar = (l1 * l1 + l2 * l2 + x * x) * big_j ** (-2.0 / 3.0)
        phi = w(ibar) + film["kappa"] * (big_j * big_j + big_j ** (-2.0) - 2.0) / 8.0 - e2 * j / (2.0 * x)
        f = 4.0 * big_j ** (1.0 / 3.0) * w1(ibar)
        return phi, (f - 3.0 * e2 * l2 * l2) / (12.0 * big_j), (f - 3.0 * e2 * l1 * l1) / (12.0 * big_j)
    r = 1.0 / x  # j = lambda1 lambda2 = 1 / lambda3: exactly incompressible
    if film["closure"] == "equibiaxial":
        l_sq = r  # lambda1^2 = lambda2^2
        i = 2.0 * r + x * x
        phi = w(i) - 0.5 * e2 * r * r - 2.0 * film["dead_load"] * x ** (-0.5)
        a = (4.0 * w1(i) - 3.0 * e2 * l_sq) / 48.0
        return phi, a, a
    big_l = film["lambda1"]
    l2 = r / big_l
    i = big_l * big_l + l2 * l2 + x * x
    phi = w(i) - 0.5 * e2 * r * r - film["dead_load"] * l2
    return phi, (4.0 * w1(i) - 3.0 * e2 * l2 * l2) / 48.0, (4.0 * w1(i) - 3.0 * e2 * big_l * big_l) / 48.0


def in_domain(film, u):
    """Whether every point is > 0, finite, and inside the material's I - 3 < Jm."""
    if not np.all(np.isfinite(u) & (u > 0)):
        return False
    if film["kind"] == "constrained":
        l1, l2 = film["stretch"]
        i = (l1 * l1 + l2 * l2 + u * u) * (l1 * l2 * u) ** (-2.0 / 3.0)
    elif film["closure"] == "equibiaxial":
        i = 2.0 / u + u * u
    else:
        i = film["lambda1"] ** 2 + (1.0 / (film["lambda1"] * u)) ** 2 + u * u
    return bool(np.all(i - 3.0 < film["jm"]))


def homogeneous(film, e):
    """lambda3^0(E): the largest root of phi'(u) = 0 (phi'' > 0 there: the stable branch), by
    bisection down to adjacent floats, or None."""
    dphi = lambda u: float(film_density(film, np.array([u]), e)[0].d[0])  # noqa: E731
    hi = 1.5
    while dphi(hi) <= 0.0:
        hi *= 1.5
        if hi > 1e6:
            return None
    lo = hi
    while lo > 1e-3 and (not in_domain(film, np.array([lo])) or dphi(lo) > 0.0):
        hi, lo = lo, lo / 1.05
    if lo <= 1e-3:
        return None
    while True:
        mid = 0.5 * (lo + hi)
        if mid in (lo, hi):
            return lo if abs(dphi(lo)) <= abs(dphi(hi)) else hi
        if dphi(mid) > 0.0:
            hi = mid
        else:
            lo = mid


# ---- the scene ---------------------------------------------------------------------------------


def problem_of(text):
    """The scene's problem as this check advances it; Unsupported for what it cannot."""
    if tomllib is None:
        raise cannot("reading the scene needs tomllib (Python 3.11+) or the tomli package")
    s = tomllib.loads(text)
    refuse = [
        ("units" in s, "a [units] section (dimensional values are not converted here)"),
        (s.get("initial", {}).get("noise", 1e-4) != 0.0,
         "seeded initial noise (initial.noise, default 1e-4): its ChaCha8 stream is not reproduced here; "
         "set initial.noise = 0 and give initial.modes"),
        (s.get("fluctuations", {}).get("temperature", 0.0) != 0.0, "thermal fluctuations (a seeded noise)"),
        ("breakdown_field" in s["film"], "a breakdown field (film.breakdown_field)"),
        (s["time"].get("scheme", "euler") != "euler", f"the scheme '{s['time'].get('scheme')}' (only euler here)"),
        ("dt" not in s["time"], "an adaptive step (time.tolerance)"),
    ]
    for bad, why in refuse:
        if bad:
            raise cannot(f"the scene has {why}")
    f = s["film"]
    w, w1, jm = material(f["material"])
    film = {"kind": f["kind"], "w": w, "w1": w1, "jm": jm}
    if f["kind"] == "constrained":
        film.update(stretch=tuple(f["stretch"]), kappa=f.get("kappa", 1000.0))
    else:
        film.update(closure=f.get("closure", "equibiaxial"), dead_load=f.get("dead_load", 0.0))
        if film["closure"] == "fixed-lambda1":
            film["lambda1"] = f["lambda1"]
    t_end = float(s["time"]["t_end"])
    return {
        "film": film,
        "beta": f.get("beta", 0.0),
        "n": tuple(s["grid"]["n"]),
        "length": tuple(float(x) for x in s["grid"]["length"]),
        "modes": s.get("initial", {}).get("modes", []),
        "voltage": [tuple(float(x) for x in p) for p in s["voltage"]["points"]],
        "dt": float(s["time"]["dt"]),
        "t_end": t_end,
        "every": float(s.get("output", {}).get("every", t_end / 100.0)),
    }


def voltage_at(points, t):
    """E(t): piecewise linear through the points, held before the first and after the last."""
    if t < points[0][0]:
        return points[0][1]
    for (t0, e0), (t1, e1) in zip(points, points[1:]):
        if t0 <= t < t1:
            return e0 + (e1 - e0) * (t - t0) / (t1 - t0)
    return points[-1][1]


# ---- the flow (5.1) on the grid ------------------------------------------------------------------


class Flow:
    """G^ of (5.1) without the beta term, the bounds of the second variation and the energy (3.1)
    on an nx x ny periodic grid; fields are [ny, nx] (X1 along the rows), spectra numpy's rfft2."""

    def __init__(self, p):
        self.film, self.beta = p["film"], p["beta"]
        (nx, ny), (lx, ly) = p["n"], p["length"]
        self.shape = (ny, nx)
        k1 = 2.0 * np.pi * np.fft.rfftfreq(nx, d=lx / nx)
        k2 = 2.0 * np.pi * np.fft.fftfreq(ny, d=ly / ny)
        self.k1sq, self.k2sq = (k1**2)[None, :], (k2**2)[:, None]
        if nx % 2 == 0:
            k1[nx // 2] = 0.0  # Nyquist: a real cosine mode, first derivative zero
        if ny % 2 == 0:
            k2[ny // 2] = 0.0
        self.ik1, self.ik2 = 1j * k1[None, :], 1j * k2[:, None]

    def physical(self, uh):
        return np.fft.irfft2(uh, s=self.shape)

    def evaluate(self, uh, e):
        """(G^, bounds (s_need, a1_need, a2_need), energy, u) at spectrum uh and field e; None
        where a point leaves the model's domain."""
        u = self.physical(uh)
        if not in_domain(self.film, u):
            return None
        g1, g2 = self.physical(self.ik1 * uh), self.physical(self.ik2 * uh)
        phi, a1, a2 = film_density(self.film, u, e)
        r = phi.d + a1.d * g1 * g1 + a2.d * g2 * g2
        gh = np.fft.rfft2(r) - 2.0 * (self.ik1 * np.fft.rfft2(a1.v * g1) + self.ik2 * np.fft.rfft2(a2.v * g2))
        b1, b2 = np.abs(a1.d * g1), np.abs(a2.d * g2)
        s_need = np.max(np.abs(phi.dd) + np.abs(a1.dd) * g1 * g1 + np.abs(a2.dd) * g2 * g2 + 2.0 * (b1 + b2))
        bounds = (float(s_need), float(np.max(np.abs(a1.v) + b1)), float(np.max(np.abs(a2.v) + b2)))
        lap = self.physical(-(self.k1sq + self.k2sq) * uh)
        energy = float(np.mean(phi.v + a1.v * g1 * g1 + a2.v * g2 * g2) + self.beta * np.mean(lap * lap))
        return gh, bounds, energy, u


class Euler:
    """The stabilised semi-implicit Euler stepper with the constants' rule of the docstring."""

    def __init__(self, flow, p, u0):
        self.flow, self.p = flow, p
        self.t, self.steps, self.rejected = 0.0, 0, 0
        self.uh = np.fft.rfft2(u0)
        self.ev = flow.evaluate(self.uh, voltage_at(p["voltage"], 0.0))
        if self.ev is None:
            raise cannot("the initial field leaves the model's domain")
        self.stab = (0.0, 0.0, 0.0)
        self.cover(self.ev[1])

    def cover(self, need):
        self.stab = tuple(HEADROOM * n if n > h else h for h, n in zip(self.stab, need))
        s, a1, a2 = self.stab
        f = self.flow
        self.lam_s = s + 2.0 * a1 * f.k1sq + 2.0 * a2 * f.k2sq
        self.lam = self.lam_s + 2.0 * self.p["beta"] * (f.k1sq + f.k2sq) ** 2

    def advance_to(self, target):
        dt_nominal = self.p["dt"]
        while self.t < target:
            remaining = target - self.t
            lands = remaining <= dt_nominal * (1.0 + 1e-9)
            dt = remaining if lands and abs(remaining - dt_nominal) > 1e-9 * dt_nominal else dt_nominal
            gh = self.ev[0]
            new = (self.uh + dt * (self.lam_s * self.uh - gh)) / (1.0 + dt * self.lam)
            ev = self.flow.evaluate(new, voltage_at(self.p["voltage"], self.t + dt))
            if ev is None:
                raise cannot(f"the step at t = {self.t:.6g} leaves the model's domain (the simulator halves it)")
            if any(n > 2.0 * h for n, h in zip(ev[1], self.stab)):
                self.cover(ev[1])
                self.rejected += 1
                continue
            self.uh, self.ev, self.steps = new, ev, self.steps + 1
            self.t = target if lands else self.t + dt
            self.cover(ev[1])


def initial_field(p):
    """lambda3^0(E(0)) plus the scene's modes sum a cos(2 pi (m1 X1/Lx + m2 X2/Ly))."""
    e0 = voltage_at(p["voltage"], 0.0)
    l3 = homogeneous(p["film"], e0)
    if l3 is None:
        raise cannot(f"no homogeneous state at E(0) = {e0}")
    (nx, ny), (lx, ly) = p["n"], p["length"]
    x1 = (np.arange(nx) * (lx / nx))[None, :]
    x2 = (np.arange(ny) * (ly / ny))[:, None]
    u = np.full((ny, nx), l3)
    for m1, m2, a in p["modes"]:
        u = u + a * np.cos(2.0 * np.pi * (m1 * x1 / lx + m2 * x2 / ly))
    return u


# ---- the recording -------------------------------------------------------------------------------


def read_recording(path):
    """(scene text, end metadata, frames [(log_time, nx, ny, float32 [ny, nx])], /stats in order)."""
    try:
        return read_messages(path)
    except (OSError, McapError, ValueError, LookupError, struct.error) as e:
        raise Unsupported(f"the file is not a readable recording: {type(e).__name__}: {e}") from None


def read_messages(path):
    """read_recording's reading, raising what the file and the mcap package raise."""
    frames, stats = [], []
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory(), JsonDecoderFactory()])
        scenes = [a.data for a in reader.iter_attachments() if a.name == "scene.toml"]
        meta = {m.name: m.metadata for m in reader.iter_metadata()}
        for _, channel, message, decoded in reader.iter_decoded_messages(topics=["/lambda3", "/stats"]):
            if channel.topic == "/stats":
                stats.append(decoded)
                continue
            fields = [(fl.name, fl.offset, fl.type) for fl in decoded.fields]
            if fields != [("lambda3", 0, FLOAT32)] or decoded.cell_stride != 4:
                raise cannot(f"/lambda3 at log_time {message.log_time} is not one FLOAT32 field: {fields}")
            nx = decoded.column_count
            values = np.frombuffer(decoded.data, dtype="<f4")
            frames.append((message.log_time, nx, values.size // nx, values.reshape(-1, nx)))
    if len(scenes) != 1:
        raise cannot(f"the recording has {len(scenes)} scene.toml attachments, not one")
    return scenes[0].decode(), meta.get("thinning.end", {}), frames, stats


def independent_outputs(p):
    """Per output time k every (and t_end): t, e, energy, energy_homogeneous, min, max, amplitude
    and the field; and the stepper (its step counts)."""
    flow = Flow(p)
    st = Euler(flow, p, initial_field(p))
    outputs, k = [], 0
    while True:
        target = min(k * p["every"], p["t_end"])
        st.advance_to(target)
        _, _, energy, u = st.ev
        e = voltage_at(p["voltage"], st.t)
        l3 = homogeneous(p["film"], e)
        e_hom = None if l3 is None else float(film_density(p["film"], np.array([l3]), e)[0].v[0])
        mean = float(np.mean(u))
        values = {
            "t": st.t, "e": e, "energy": energy, "energy_homogeneous": e_hom, "min_lambda3": float(u.min()),
            "max_lambda3": float(u.max()), "amplitude": float(np.sqrt(np.mean((u - mean) ** 2))),
        }
        outputs.append((values, mean, u))
        if target >= p["t_end"]:
            return outputs, st
        k += 1


class Worst:
    """The largest relative difference of one quantity over the outputs, and its failures."""

    def __init__(self, name, bound):
        self.name, self.bound, self.largest, self.at, self.failures = name, bound, 0.0, None, []

    def see(self, k, t, got, want, scale):
        d = float(np.max(np.abs(np.asarray(got, dtype=np.float64) - want) / scale))
        if not d <= self.bound:  # NaN fails too
            i = np.unravel_index(np.argmax(np.abs(got - want) / scale), np.shape(want)) if np.ndim(want) else ()
            where = f" at (row X2, column X1) = {tuple(int(j) for j in i)}" if i else ""
            g, w = (np.asarray(got)[i], np.asarray(want)[i]) if i else (got, want)
            self.failures.append(f"FAIL  {self.name} at output {k} (t = {t:.6g}){where}: recorded {float(g):.17g}, "
                                 f"independent {float(w):.17g}, relative difference {d:.3e} > {self.bound:.1e}")
        if d > self.largest or self.at is None:
            self.largest, self.at = d, k


def compare(p, frames, stats, outputs):
    """The failures (lines, in groups of a kind), and the Worst of each quantity."""
    worst = {q: Worst(f"/stats {q}", STATS_BOUND) for q in outputs[0][0]}
    frame_worst = Worst("/lambda3", FRAME_BOUND)
    fails, shapes = [], []
    if not (len(frames) == len(stats) == len(outputs)):
        fails.append(f"FAIL  the recording has {len(frames)} /lambda3 and {len(stats)} /stats messages, "
                     f"the independent flow {len(outputs)} output times")
    # the energies cross zero on a ramp: each is measured against its largest magnitude in the run
    largest = {q: max(abs(v[0][q] or 0.0) for v in outputs) or 1.0 for q in ("energy", "energy_homogeneous")}
    for k, ((_, nx, ny, frame), s, (values, mean, u)) in enumerate(zip(frames, stats, outputs)):
        t = values["t"]
        if (nx, ny) != tuple(p["n"]):
            shapes.append(f"FAIL  /lambda3 at output {k} (t = {t:.6g}) is {nx} x {ny} (column_count x rows), "
                          f"the scene's grid {p['n'][0]} x {p['n'][1]}")
            continue
        frame_worst.see(k, t, frame, u, np.abs(u))
        for q, want in values.items():
            got = s.get(q)
            if want is None or got is None:
                if (want is None) != (got is None):
                    fails.append(f"FAIL  /stats {q} at output {k} (t = {t:.6g}): recorded {got}, independent {want}")
                continue
            scale = mean if q in ("min_lambda3", "max_lambda3", "amplitude") else largest.get(q, abs(want) or 1.0)
            worst[q].see(k, t, got, want, scale)
    return [fails, shapes], [frame_worst, *worst.values()]


def main(path):
    scene, end, frames, stats = read_recording(path)
    p = problem_of(scene)
    if end.get("status") != "completed":
        raise cannot(f"the run ended {end.get('status')!r}: this check follows completed runs")
    outputs, st = independent_outputs(p)
    recorded = (int(end.get("steps", -1)), int(end.get("rejected_steps", -1)))
    ramped = len({e for _, e in p["voltage"]}) > 1
    if recorded != (st.steps, st.rejected) and p["film"]["kind"] == "unconstrained" and ramped:
        raise cannot(f"the run took {recorded[0]} steps ({recorded[1]} rejected), dt = {p['dt']} takes "
                          f"{st.steps} ({st.rejected}): the simulator cut its steps to the E bound of a folding film")
    groups, worst = compare(p, frames, stats, outputs)
    if recorded != (st.steps, st.rejected):
        groups[0].append(f"FAIL  the run took {recorded[0]} steps ({recorded[1]} rejected), the independent flow "
                     f"{st.steps} ({st.rejected})")
    film = p["film"]
    print(f"check_flow: {path}: {film['kind']} film, {p['n'][0]} x {p['n'][1]}, euler dt = {p['dt']}, "
          f"{len(outputs)} outputs, {st.steps} steps ({st.rejected} rejected)")
    for w in worst:
        if w.at is None:
            print(f"      {w.name}: not compared")
        else:
            print(f"      {w.name}: largest relative difference {w.largest:.3e} (output {w.at}; bound {w.bound:.1e})")
        groups.append(w.failures)
    for group in groups:
        for line in group[:3]:
            print(line)
        if len(group) > 3:
            print(f"      ... and {len(group) - 3} more like it")
    fails = sum(len(g) for g in groups)
    print(f"check_flow: {f'{fails} disagreements' if fails else 'every output agrees'}")
    return 1 if fails else 0


if __name__ == "__main__":
    if len(sys.argv) != 2 or sys.argv[1].startswith("-"):
        print(__doc__.split("\n\n")[1], file=sys.stderr)
        sys.exit(2)
    try:
        sys.exit(main(sys.argv[1]))
    except Unsupported as why:
        print(f"check_flow: {sys.argv[1]}: {why}", file=sys.stderr)
        sys.exit(2)
