"""matplotlib, headless: the Agg backend unless MPLBACKEND says otherwise (imported lazily,
so that the package does not need matplotlib unless a plot is drawn)."""

import os

PLOT_EXTRA = "plots need matplotlib: pip install 'millipede[plot]'"


def require_matplotlib():
    """Imports matplotlib, or raises ModuleNotFoundError naming the [plot] extra."""
    try:
        import matplotlib
    except ModuleNotFoundError:
        raise ModuleNotFoundError(PLOT_EXTRA) from None
    return matplotlib


def pyplot():
    """matplotlib.pyplot, with the Agg backend chosen if no backend is set."""
    matplotlib = require_matplotlib()
    if "MPLBACKEND" not in os.environ:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save(fig, path: str, title: str = "", dpi: int = 110) -> str:
    """Titles (if given), lays out, writes `fig` to the PNG `path`, closes it; returns `path`."""
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    pyplot().close(fig)
    return str(path)
