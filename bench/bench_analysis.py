"""Cost of the analysis tools, measured side by side in one run (ratios, not absolute targets).

  .venv/bin/python bench/bench_analysis.py [--system hinge] [--T 200]

1. Lyapunov: one ``advance_tangent`` call per re-orthonormalisation interval (the tools' way)
   against one call per step (the loop in Python), same orbit and exponents.
2. The compiled QR against ``numpy.linalg.qr`` on the frame size of the system.
3. Angles: checkpointed (default) against storing every matrix: time and memory.
4. CLVs and the angle method as multiples of the Lyapunov run.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import analysis
from analysis.tangent import qr_positive


def best_of(fn, repeat=3):
    times = []
    out = None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return min(times), out


def per_step_lyapunov(system, x, dt, nsteps, k):
    """Benettin with one advance_tangent call per step and numpy QR every step (the naive loop)."""
    B = system.tangent_basis(x)
    C = np.linalg.qr(np.random.default_rng(0).standard_normal((B.shape[1], k)))[0]
    acc = np.zeros(k)
    t = 0.0
    for _ in range(nsteps):
        x, V = system.advance_tangent(x, t, dt, 1, B @ C)
        B = system.tangent_basis(x)
        C, R = np.linalg.qr(B.T @ V)
        acc += np.log(np.abs(np.diag(R)))
        t += dt
    return acc / (nsteps * dt)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--system", default="hinge")
    ap.add_argument("--T", type=float, default=200.0)
    args = ap.parse_args(argv)
    from linkage.registry import make_system

    kw = {"hinge": dict(torque="energy", mu=0.12, nu=1.5), "potential": dict(mu=0.39, nu=1.5)}
    s = make_system(args.system, **kw.get(args.system, {}))
    dt = float(getattr(s, "default_dt", 0.01))
    x = s.advance(s.initial_state(0), 0.0, dt, round(100 / dt))
    analysis.lyapunov_spectrum(s, x, dt=dt, T=20 * dt * 10, nseg=2)  # compile
    per_step_lyapunov(s, x, dt, 10, s.phys_dim)
    T = args.T
    print(f"system {s.name} {s.params}, dt = {dt}, T = {T}, n = {s.dim}, p = {s.phys_dim}")

    t_one, r = best_of(lambda: analysis.lyapunov_spectrum(s, x, dt=dt, T=T, ortho_every=10,
                                                          tangent_transient=0, nseg=2))
    n = round(T / dt)
    Tps = T / 10
    t_ps, _l_ps = best_of(lambda: per_step_lyapunov(s, x, dt, round(Tps / dt), s.phys_dim), 1)
    t_ps *= T / Tps
    print("\n1. Lyapunov spectrum (physical)")
    print(f"   one advance_tangent per 10-step interval : {t_one:8.3f} s  ({t_one / n * 1e6:6.2f} us/step)")
    print(f"   one call per step (Python loop)          : {t_ps:8.3f} s  ({t_ps / n * 1e6:6.2f} us/step)")
    print(f"   ratio per-step / per-interval            : {t_ps / t_one:8.1f} x")
    print(f"   exponents {np.round(r.exponents, 4)}")

    q = s.phys_dim
    A = np.random.default_rng(1).standard_normal((q, q))
    t_nb, _ = best_of(lambda: [qr_positive(A) for _ in range(20000)])
    t_np, _ = best_of(lambda: [np.linalg.qr(A) for _ in range(20000)])
    print(f"\n2. QR of a {q}x{q} frame: compiled {t_nb / 2e4 * 1e6:.2f} us, numpy {t_np / 2e4 * 1e6:.2f} us, "
          f"ratio {t_np / t_nb:.1f} x")

    kwa = dict(dt=dt, T=T, every=10, forward_transient=20.0, backward_transient=20.0)
    t_ck, a = best_of(lambda: analysis.hyperbolicity_angles(s, x, **kwa), 2)
    t_all, b = best_of(lambda: analysis.hyperbolicity_angles(s, x, checkpoint=10**9, **kwa), 2)
    assert np.allclose(a.phi, b.phi, atol=1e-10)
    print("\n3. Angles (forward + adjoint), same angles")
    print(f"   checkpointed (C = {a.checkpoint:4d}) : {t_ck:8.3f} s, {a.memory_floats * 8 / 1e3:9.1f} kB")
    print(f"   store every matrix          : {t_all:8.3f} s, {b.memory_floats * 8 / 1e3:9.1f} kB")
    print(f"   time ratio {t_ck / t_all:.2f}, memory ratio {a.memory_floats / b.memory_floats:.3f}")

    t_clv, _ = best_of(lambda: analysis.covariant_lyapunov_vectors(s, x, **kwa), 1)
    print("\n4. Relative to the Lyapunov run over the same T")
    print(f"   angles {t_ck / t_one:.2f} x, CLVs (all pairs) {t_clv / t_one:.2f} x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
