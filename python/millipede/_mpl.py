"""matplotlib, headless: the Agg backend unless MPLBACKEND says otherwise (imported lazily,
so that the package does not need matplotlib unless a plot is drawn)."""

import os


def pyplot():
    """matplotlib.pyplot, with the Agg backend chosen if no backend is set."""
    import matplotlib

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
    return path
