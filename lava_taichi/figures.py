"""Matplotlib without a display: the package's and the benchmarks' figures are drawn offscreen."""


def pyplot():
    """``matplotlib.pyplot`` on the Agg backend (imported late: a run that plots nothing never
    loads matplotlib)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt
