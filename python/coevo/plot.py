"""matplotlib figures of the paper, from coevo results (the same data as coevo-market --out).

    fig = coevo.plot.co_evolution(result)                  # Fig. fig:co_evol
    fig = coevo.plot.convergence(result, designs=[d])      # Fig. fig:convergence
    fig = coevo.plot.frontier({"exact": points})           # the (omega, rho) frontier
    fig.savefig("co_evol.png")

Each function returns a matplotlib Figure (it creates one unless `ax` / `axes` are given) and
never calls plt.show(): use the Agg backend for files (matplotlib.use("Agg")).
"""
import numpy as np


def _figure(nrows=1, figsize=(10, 4)):
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(nrows, 1, figsize=figsize, squeeze=False)
    return fig, list(axes[:, 0])


def reference_state(result):
    """x* of the def:e_GNEP check when it was done, else the last state."""
    eq = result.equilibrium
    return np.array(eq.x_star if eq.done else result.x_final)


def distances(result, x_ref=None):
    """||x_k - x*|| for k = 0..steps (Fig. fig:convergence's curve)."""
    x_ref = reference_state(result) if x_ref is None else np.asarray(x_ref, dtype=float)
    return np.linalg.norm(result.states - x_ref[None, :], axis=1)


def co_evolution(result, axes=None, linewidth=0.8):
    """Fig. fig:co_evol: the followers' states x_{F,k} (top) and the firms' decisions y_k (bottom)
    against the step k (coevo-market's co_evol.png)."""
    if axes is None:
        fig, axes = _figure(2, (10, 8))
    else:
        fig = axes[0].figure
    X, Y = result.states, result.decisions
    axes[0].plot(np.arange(X.shape[0]), X, linewidth=linewidth)
    axes[0].set_title("followers' states $x_{F,k}$ (eq:LTI_network)")
    axes[0].set_xlabel("k")
    axes[0].grid(True)
    axes[1].plot(np.arange(Y.shape[0]), Y, linewidth=linewidth)
    axes[1].set_title("firms' decisions $y_k$ (eq:single_prob_example_schematic)")
    axes[1].set_xlabel("k")
    axes[1].grid(True)
    fig.tight_layout()
    return fig


def convergence(result, designs=(), ax=None, fit=True):
    """Fig. fig:convergence: ||x_k - x*|| on a log scale with ||x_0 - x*|| rho^k for every design
    found (objects or dicts with method, rho, found) and the fitted observed rate
    (coevo-market's convergence.png)."""
    if ax is None:
        fig, (ax,) = _figure(1, (10, 5))
    else:
        fig = ax.figure
    e = distances(result)
    k = np.arange(e.size)
    ax.semilogy(k, np.where(e > 0, e, np.nan), "o-", markersize=3, label="$||x_k - x^*||$")
    styles = ["--", "-.", ":"]
    for j, d in enumerate(designs):
        get = (lambda key: d[key]) if isinstance(d, dict) else (lambda key: getattr(d, key))
        if not get("found"):
            continue
        ax.semilogy(k, e[0] * get("rho") ** k, styles[j % len(styles)],
                    label="%s: $\\rho^k$, $\\rho$ = %.4g" % (get("method"), get("rho")))
    if fit and np.isfinite(result.observed_rate):
        ax.semilogy(k, e[0] * result.observed_rate ** k, ":", color="gray",
                    label="fit: observed rate %.4g" % result.observed_rate)
    ax.set_title("distance to the co-evolutionary equilibrium")
    ax.set_xlabel("k")
    ax.set_ylabel("$||x_k - x^*||$")
    ax.grid(True, which="both", alpha=0.4)
    ax.legend(loc="upper right")
    fig.tight_layout()
    return fig


def frontier(curves, ax=None):
    """The (omega, rho) trade-off: largest certified omega at each rho, one curve per method.
    `curves` maps a method name to a sequence of points with .rho and .omega (CertifiedGain,
    FrontierPoint, OmegaResult) or to a pair (rho array, omega array)."""
    if ax is None:
        fig, (ax,) = _figure(1, (8, 5))
    else:
        fig = ax.figure
    for j, (name, pts) in enumerate(curves.items()):
        if isinstance(pts, tuple) and len(pts) == 2:
            rho, omega = np.asarray(pts[0], dtype=float), np.asarray(pts[1], dtype=float)
        else:
            rho = np.array([p.rho for p in pts], dtype=float)
            omega = np.array([p.omega for p in pts], dtype=float)
        ax.plot(rho, omega, "o-" if j == 0 else "s--", markersize=3, label=name)
    ax.set_title("(omega, rho) frontier")
    ax.set_xlabel("rho")
    ax.set_ylabel("largest certified omega")
    ax.set_ylim(0, 1.05)
    ax.grid(True)
    ax.legend(loc="lower right")
    fig.tight_layout()
    return fig
