"""Matplotlib without a display: the package's and the benchmarks' figures are drawn offscreen."""


def pyplot():
    """``matplotlib.pyplot`` on the Agg backend (imported late: a run that plots nothing never
    loads matplotlib)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save(fig, path) -> None:
    """Write ``fig`` as a PNG at the resolution of every figure here, and free it."""
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    pyplot().close(fig)
