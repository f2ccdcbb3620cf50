#!/usr/bin/env python3
"""What a user would write instead: one stabilised semi-implicit Euler step of the flow (5.1)
in numpy + scipy.fft (workers=2), timed per step, for comparison with `cargo bench --bench step` (see
BENCHMARKS.md, "Step cost"). Not part of CI. tools/step_jax.py and tools/step_pyfftw.py are the same
step written for speed (JAX jit; pyFFTW + numexpr); they import this file's pieces and check their
field against this one's (--compare).

Needs numpy and scipy: `pip install numpy scipy`, or Debian's `apt-get install python3-numpy
python3-scipy` (then run with /usr/bin/python3).

The algebra is the simulator's (src/engine/flow.rs, operator.rs, scheme/euler.rs): constrained
neo-Hookean film without pre-stretch (lambda1 = lambda2 = 1, J = l3), u = lambda3,

    phi(u) = (Ibar - 3)/2 + kappa (J^2 + J^-2 - 2)/8 - E^2/(2 u),  Ibar = (u^2 + 2) u^(-2/3)
    a(u)   = (2 u^(1/3) - 3 E^2)/(12 u)                            (a1 = a2 = a)
    G      = phi' + a' (g1^2 + g2^2) - 2 D1(a g1) - 2 D2(a g2),    g_i = D_i u (spectral, Nyquist 0)
    Lambda_s = S + 2 A (k1^2 + k2^2),  Lambda = Lambda_s + 2 beta |k|^4
    u^{n+1} = (u^n + dt (Lambda_s u^n - G^n)) / (1 + dt Lambda)

and, like the simulator, each step evaluates G at the new state (3 inverse + 3 forward real 2D
transforms) together with the stabilisation bounds max(|phi''| + |a''| |g|^2 + 2 |a'| (|g1| + |g2|))
and max(|a| + |a' g_i|), raising S, A (with headroom 1.25) when the state needs more.
Scene: creasing-spots (kappa = 2, beta = 2e-4, E = 0.7, dt = 2e-2), grid spacing 1/8.

    /usr/bin/python3 tools/step_numpy.py [--n 256] [--steps 60] [--workers 2] [--check]
"""

import argparse
import time

import numpy as np
import scipy.fft as sfft

KAPPA, BETA, E, DT, HEADROOM = 2.0, 2e-4, 0.7, 2e-2, 1.25


def density(u, cbrt=np.cbrt):
    """phi', phi'', a, a', a'' of the constrained neo-Hookean film (lambda1 = lambda2 = 1).

    Only arithmetic and `cbrt` touch u, so the peers in tools/ pass their own arrays and cube root.
    """
    e2 = E * E
    r = 1.0 / u
    u13 = cbrt(u)  # u^(1/3)
    um23 = 1.0 / (u13 * u13)  # u^(-2/3)
    um53 = um23 * r  # u^(-5/3)
    um83 = um53 * r  # u^(-8/3)
    dibar = (4.0 / 3.0) * (u13 - um53)
    d2ibar = (4.0 / 9.0) * um23 + (20.0 / 9.0) * um83
    r3 = r * r * r
    phi_d = 0.5 * dibar + KAPPA * 0.25 * (u - r3) + 0.5 * e2 * r * r
    phi_dd = 0.5 * d2ibar + KAPPA * 0.25 * (1.0 + 3.0 * r3 * r) - e2 * r3
    a = um23 / 6.0 - 0.25 * e2 * r
    a_d = -um53 / 9.0 + 0.25 * e2 * r * r
    a_dd = (5.0 / 27.0) * um83 - 0.5 * e2 * r3
    return phi_d, phi_dd, a, a_d, a_dd


class Film:
    def __init__(self, n, workers):
        self.n, self.workers = n, workers
        length = n / 8.0
        k1 = 2 * np.pi * np.fft.rfftfreq(n, d=length / n)
        k2 = 2 * np.pi * np.fft.fftfreq(n, d=length / n)
        self.k1sq, self.k2sq = k1[None, :] ** 2, k2[:, None] ** 2
        k1d, k2d = k1.copy(), k2.copy()
        k1d[-1] = 0.0  # Nyquist: first derivatives zero
        k2d[n // 2] = 0.0
        self.ik1, self.ik2 = 1j * k1d[None, :], 1j * k2d[:, None]
        self.s = self.a = 0.0
        self.lam_s = self.lam = None

    def irfft2(self, x):
        return sfft.irfft2(x, s=(self.n, self.n), workers=self.workers)

    def rfft2(self, x):
        return sfft.rfft2(x, workers=self.workers)

    def evaluate(self, uh):
        """G^ and the bounds (s_need, a_need) at the state with spectrum uh."""
        u = self.irfft2(uh)
        g1 = self.irfft2(self.ik1 * uh)
        g2 = self.irfft2(self.ik2 * uh)
        if not np.all(u > 0):
            raise FloatingPointError("lambda3 <= 0")
        phi_d, phi_dd, a, a_d, a_dd = density(u)
        gsq = g1 * g1 + g2 * g2
        r = phi_d + a_d * gsq
        gh = self.rfft2(r) - 2.0 * (self.ik1 * self.rfft2(a * g1) + self.ik2 * self.rfft2(a * g2))
        ag1, ag2 = np.abs(a_d * g1), np.abs(a_d * g2)
        s_need = np.max(np.abs(phi_dd) + np.abs(a_dd) * gsq + 2.0 * (ag1 + ag2))
        a_need = max(np.max(np.abs(a) + ag1), np.max(np.abs(a) + ag2))
        return gh, s_need, a_need

    def cover(self, s_need, a_need):
        changed = self.lam is None
        if s_need > self.s:
            self.s, changed = HEADROOM * s_need, True
        if a_need > self.a:
            self.a, changed = HEADROOM * a_need, True
        if changed:
            q = self.k1sq + self.k2sq
            self.lam_s = self.s + 2.0 * self.a * q
            self.lam = self.lam_s + 2.0 * BETA * q * q
            self.inv = 1.0 / (1.0 + DT * self.lam)

    def start(self, u0):
        """The spectrum of the field u0 and G^ there, with S, A covering u0."""
        uh = self.rfft2(u0)
        gh, s_need, a_need = self.evaluate(uh)
        self.cover(s_need, a_need)
        return uh, gh

    def step(self, uh, gh):
        """One Euler step: the new spectrum and G^ there."""
        new = (uh + DT * (self.lam_s * uh - gh)) * self.inv
        g_new, s_need, a_need = self.evaluate(new)
        self.cover(s_need, a_need)
        return new, g_new


def homogeneous_lambda3():
    """Largest root of phi'(u) = 0 below the reference state, by bisection on [0.5, 1]."""
    lo, hi = 0.5, 1.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if density(np.array([mid]))[0][0] > 0:
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)


def initial_field(n):
    """The homogeneous state with a seeded uniform perturbation of amplitude 1e-4 (n x n)."""
    rng = np.random.default_rng(1)
    return homogeneous_lambda3() + 1e-4 * (2.0 * rng.random((n, n)) - 1.0)


def quartiles(times):
    """Median, first and third quartile of the step times, as printed by the tools."""
    times = sorted(times)
    q = lambda f: times[int(f * (len(times) - 1))]  # noqa: E731
    return f"median {q(0.5):.4e} s [q1 {q(0.25):.4e}, q3 {q(0.75):.4e}] over {len(times)} steps"


def time_steps(advance, state, steps, warmup=5):
    """Advance `state` by `warmup` untimed steps (plans, caches, compilation), then by `steps`
    steps timed one by one; `advance` returns the new state once it is computed.
    Returns the last state and the step times in seconds."""
    for _ in range(warmup):
        state = advance(state)
    times = []
    for _ in range(steps):
        t0 = time.perf_counter()
        state = advance(state)
        times.append(time.perf_counter() - t0)
    return state, times


def check_same_field(peer, lambda3, n, steps, tolerance=1e-12, perturbation_tolerance=1e-9):
    """Assert that the field `lambda3` a peer reached after `steps` steps from initial_field(n) is
    this tool's: the max relative difference below `tolerance`, and the max difference against the
    perturbation's amplitude (max - min of lambda3: 1.2e-5 after 20 steps, the perturbation decays)
    below `perturbation_tolerance`, which sees differences 75x smaller at 64^2. Prints both."""
    film = Film(n, workers=1)
    state = film.start(initial_field(n))
    for _ in range(steps):
        state = film.step(*state)
    reference = film.irfft2(state[0])
    difference = np.abs(np.asarray(lambda3) - reference)
    relative = float(np.max(difference / np.abs(reference)))
    perturbation = float(np.max(difference) / np.ptp(reference))
    print(
        f"{peer} against numpy, N = {n}, {steps} steps: max relative difference of lambda3 {relative:.3e}, "
        f"max difference / (max - min) {perturbation:.3e}"
    )
    assert relative < tolerance, f"{peer} and numpy differ by {relative:.3e} (more than {tolerance:.0e})"
    assert perturbation < perturbation_tolerance, (
        f"{peer} and numpy differ by {perturbation:.3e} of the perturbation (more than {perturbation_tolerance:.0e})"
    )


def check_derivatives():
    """Central differences of phi, a against the closed-form derivatives."""
    e2 = E * E

    def phi(u):
        ibar = (u * u + 2.0) * u ** (-2.0 / 3.0)
        return 0.5 * (ibar - 3.0) + KAPPA * (u * u + u**-2 - 2.0) / 8.0 - 0.5 * e2 / u

    def a(u):
        return (2.0 * u ** (1.0 / 3.0) - 3.0 * e2) / (12.0 * u)

    for u in (0.6, 0.9, 1.3):
        h = 1e-5
        phi_d, phi_dd, av, a_d, a_dd = (float(x[0]) for x in density(np.array([u])))
        assert abs(phi_d - (phi(u + h) - phi(u - h)) / (2 * h)) < 1e-7
        assert abs(phi_dd - (phi(u + h) - 2 * phi(u) + phi(u - h)) / h**2) < 1e-4
        assert abs(av - a(u)) < 1e-14
        assert abs(a_d - (a(u + h) - a(u - h)) / (2 * h)) < 1e-7
        assert abs(a_dd - (a(u + h) - 2 * a(u) + a(u - h)) / h**2) < 1e-4
    print("derivatives: closed forms match central differences")


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--n", type=int, default=256)
    p.add_argument("--steps", type=int, default=60)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--check", action="store_true", help="check the derivatives first")
    args = p.parse_args()
    if args.check:
        check_derivatives()
    n = args.n
    film = Film(n, args.workers)
    times = time_steps(lambda state: film.step(*state), film.start(initial_field(n)), args.steps)[1]
    print(
        f"numpy {np.__version__} / scipy {__import__('scipy').__version__}, N = {n}, workers = {args.workers}: "
        f"euler step {quartiles(times)}"
    )


if __name__ == "__main__":
    main()
