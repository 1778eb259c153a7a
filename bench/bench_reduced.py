"""Speed of the reduced systems' compiled RK4 kernels, and a Lyapunov run against scipy's DOP853.

Prints, side by side in one run (CPU time of this process, so other load on the machine matters
less): microseconds per RK4 step without and with the 6x6 tangent for every system, and the time of
the same Lyapunov run (hinge model, self law (18), state + 6 tangent vectors, QR every 0.2) with our
RK4 kernel and with scipy.integrate.solve_ivp(DOP853) at equal accuracy (for two accuracy targets:
our coarsest step and scipy's loosest tolerance that meet it, measured against a 16x finer RK4
reference); scipy gets the field and Jacobian both as plain numpy and as our compiled kernel. Run:
``.venv/bin/python bench/bench_reduced.py`` (well under a minute once the kernels are compiled).
"""

from __future__ import annotations

import math
import time

import numpy as np
from scipy.integrate import solve_ivp

from linkage.reduced import make_reduced

CPU = time.process_time


def per_step(s, x, dt, n, tangent):
    """Best-of-3 CPU microseconds per step of advance (or advance_tangent with V = I)."""
    V = np.eye(s.dim)
    best = math.inf
    for _ in range(3):
        t = CPU()
        if tangent:
            s.advance_tangent(x, 0.0, dt, n, V)
        else:
            s.advance(x, 0.0, dt, n)
        best = min(best, (CPU() - t) / n * 1e6)
    return best


def step_table() -> None:
    """Print the RK4 step cost of every system, with and without tangent vectors."""
    print("RK4 step cost (CPU us per step, best of 3; compile of the first call shown once)")
    print(f"{'system':<22}{'compile s':>10}{'state':>10}{'+ 6x6 tangent':>15}{'ratio':>8}")
    for name, kw in [("geodesic", {}), ("hinge", {"torque": "self"}), ("hinge", {"torque": "energy"}),
                     ("exact", {"r": 0.1}), ("potential", {}), ("circuit", {}), ("circuit-averaged", {})]:
        s = make_reduced(name, **kw)
        x = s.initial_state(1)
        t = CPU()
        s.advance(x, 0.0, s.default_dt, 2)
        s.advance_tangent(x, 0.0, s.default_dt, 2, np.eye(s.dim))
        comp = CPU() - t
        x = s.advance(x, 0.0, s.default_dt, 5000)
        n = 50_000 if name == "exact" else 300_000
        a = per_step(s, x, s.default_dt, n, False)
        b = per_step(s, x, s.default_dt, n // 10, True)
        label = name + (f" ({kw['torque']})" if "torque" in kw else "")
        print(f"{label:<22}{comp:>10.1f}{a:>10.3f}{b:>15.3f}{b / a:>8.1f}")


# ---------------------------------------------------------------- numpy reference of the hinge model

MU, NU = 0.06, 1.5


def hinge_field_jac_numpy(x):
    """Field (6,) and Jacobian (6, 6) of (13)-(14), corrected, with the self law (18), in numpy."""
    th, w = x[:3], x[3:]
    s, c = np.sin(th), np.cos(th)
    M = (MU - NU * w * w) * w
    D = np.diag(MU - 3 * NU * w * w)
    S = s @ s
    lam = (w * w @ c + M @ s) / S
    f = np.concatenate([w, M - lam * s])
    dlt = (-w * w * s + M * c - 2 * lam * s * c) / S
    dlw = (2 * w * c + D.T @ s) / S
    J = np.zeros((6, 6))
    J[:3, 3:] = np.eye(3)
    J[3:, :3] = -np.outer(s, dlt) - lam * np.diag(c)
    J[3:, 3:] = D - np.outer(s, dlw)
    return f, J


def lyapunov_rk4(s, x, dt, T, tau):
    """Benettin with the compiled loop ``tangent_qr``.

    Benettin with our kernel (tangent_qr: the loop compiled): 6 tangent vectors, QR every tau.
    Returns (exponents, x, Q).
    """
    x, Q, R, _div = s.tangent_qr(x, 0.0, dt, round(tau / dt), round(T / tau), np.eye(6))
    return np.log(np.diagonal(R, axis1=1, axis2=2)).sum(axis=0) / T, x, Q


def lyapunov_rk4_python(s, x, dt, T, tau):
    """The same with the loop in Python: advance_tangent per interval and numpy's QR."""
    V = np.eye(6)
    logs = np.zeros(6)
    n = round(tau / dt)
    t = 0.0
    for _ in range(round(T / tau)):
        x, V = s.advance_tangent(x, t, dt, n, V)
        t += tau
        V, R = _qr(V)
        logs += np.log(np.diag(R))
    return logs / T, x, V


def _qr(V):
    """Numpy's QR with the signs fixed so that diag(R) > 0 (the convention of tangent_qr)."""
    Q, R = np.linalg.qr(V)
    sg = np.where(np.diag(R) < 0, -1.0, 1.0)
    return Q * sg, R * sg[:, None]


def lyapunov_scipy(rhs, x, T, tau, rtol):
    """Benettin with scipy's DOP853 on the variational equations, QR every tau."""
    V = np.eye(6)
    logs = np.zeros(6)
    nfev = 0
    for k in range(round(T / tau)):
        sol = solve_ivp(rhs, (k * tau, (k + 1) * tau), np.concatenate([x, V.ravel()]), method="DOP853",
                        rtol=rtol, atol=rtol * 1e-2)
        nfev += sol.nfev
        y = sol.y[:, -1]
        x, V = y[:6], y[6:].reshape(6, 6)
        V, R = _qr(V)
        logs += np.log(np.diag(R))
    return logs / T, x, V, nfev


def lyapunov_comparison() -> None:
    """Print our compiled Lyapunov run against scipy at equal accuracy."""
    s = make_reduced("hinge", torque="self", mu=MU, nu=NU, project_tangent=False)
    x0 = s.advance(s.initial_state(3), 0.0, 0.02, 20_000)  # on the attractor
    f, J = hinge_field_jac_numpy(x0)
    assert np.allclose(f, s.vector_field(x0), atol=1e-14) and np.allclose(J, s.jacobian(x0), atol=1e-13)

    def rhs_numpy(t, y):
        f, J = hinge_field_jac_numpy(y[:6])
        return np.concatenate([f, (J @ y[6:].reshape(6, 6)).ravel()])

    fj = s._k_fj  # the compiled field + Jacobian of the same model

    def rhs_numba(t, y):
        f, J = fj(t, y[:6], s._p)
        return np.concatenate([f, (J @ y[6:].reshape(6, 6)).ravel()])

    tau = 0.2  # QR interval: 10 steps of the default dt, as analysis.lyapunov does by default
    Tacc = 10.0
    _, xr, Vr = lyapunov_rk4(s, x0, 0.02 / 16, Tacc, tau)

    def err(x, V):
        return max(np.max(np.abs(x - xr)) / np.max(np.abs(xr)), np.max(np.abs(V - Vr)))

    T = 200.0
    print()
    print(f"Lyapunov run: hinge (self law, mu={MU}, nu={NU}) on its attractor, 6 tangent vectors, QR "
          f"every {tau:g}, T = {T:g}. Equal accuracy: the coarsest RK4 step and the loosest DOP853 "
          f"tolerance whose error over {Tacc:g} time units (vs RK4 at dt = 0.02/16) is below the target")
    print(f"  {'target':>7} {'ours dt':>8} {'err':>8} {'CPU s':>7} {'(py loop)':>9} | {'scipy rtol':>10} "
          f"{'err':>8} {'numpy rhs s':>11} {'ratio':>6} | {'compiled rhs s':>14} {'ratio':>6}")
    for target in (1e-6, 1e-9):
        dt = next(d for d in (0.1, 0.05, 0.04, 0.025, 0.02, 0.01)
                  if err(*lyapunov_rk4(s, x0, d, Tacc, tau)[1:]) <= target)
        e1 = err(*lyapunov_rk4(s, x0, dt, Tacc, tau)[1:])
        rtol = next(r for r in (1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12)
                    if err(*lyapunov_scipy(rhs_numpy, x0, Tacc, tau, r)[1:3]) <= target)
        e2 = err(*lyapunov_scipy(rhs_numpy, x0, Tacc, tau, rtol)[1:3])
        t = CPU()
        lam_ours, *_ = lyapunov_rk4(s, x0, dt, T, tau)
        c_ours = CPU() - t
        t = CPU()
        lyapunov_rk4_python(s, x0, dt, T, tau)
        c_py = CPU() - t
        t = CPU()
        lam_np, _, _, nfev = lyapunov_scipy(rhs_numpy, x0, T, tau, rtol)
        c_np = CPU() - t
        t = CPU()
        lyapunov_scipy(rhs_numba, x0, T, tau, rtol)
        c_nb = CPU() - t
        print(f"  {target:>7.0e} {dt:>8g} {e1:>8.1e} {c_ours:>7.3f} {c_py:>9.3f} | {rtol:>10.0e} {e2:>8.1e} "
              f"{c_np:>11.3f} {c_np / c_ours:>6.0f} | {c_nb:>14.3f} {c_nb / c_ours:>6.0f}")
        print(f"           exponents: ours {np.round(lam_ours, 3)}, scipy {np.round(lam_np, 3)} "
              f"({nfev} rhs calls)")
    print("  ratios: scipy CPU / ours (compiled Benettin loop, tangent_qr); '(py loop)' is the same run"
          " with advance_tangent + numpy QR per interval. Target: >= 100x vs scipy (numpy rhs).")


def main() -> None:
    """Run both parts."""
    t = time.perf_counter()
    step_table()
    lyapunov_comparison()
    print(f"\ntotal wall {time.perf_counter() - t:.0f} s")


if __name__ == "__main__":
    main()
