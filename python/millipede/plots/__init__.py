"""Figures and videos of a run (matplotlib, headless: the Agg backend unless MPLBACKEND is
set; install with ``pip install 'millipede[plot]'``). Every function writes a file and
returns its path. Lengths in cm, time in s, energy in mJ.

- gait (from a :class:`~millipede.analysis.GaitHistory`, e.g. ``GaitHistory.from_recording(
  rec.tracks[0])``): :func:`gait_diagram`, :func:`coherence_plot`, :func:`path_plot`,
  :func:`collisions_plot`, :func:`gait_figure`
- the world from above (from a :class:`millipede.Recording`): :func:`top_view`
- a dropped body: :func:`drop_figure`
- a video from above: :func:`write_video` (MP4 with ffmpeg, else GIF)
"""

from millipede.plots._mpl import PLOT_EXTRA, require_matplotlib
from millipede.plots.drop import drop_figure
from millipede.plots.gait import coherence_plot, collisions_plot, gait_diagram, gait_figure, path_plot
from millipede.plots.video import has_ffmpeg, video_path, write_video
from millipede.plots.world import MODE_COLOURS, OKABE_ITO, PALETTE, top_view

__all__ = [
    "MODE_COLOURS",
    "OKABE_ITO",
    "PALETTE",
    "PLOT_EXTRA",
    "coherence_plot",
    "collisions_plot",
    "drop_figure",
    "gait_diagram",
    "gait_figure",
    "has_ffmpeg",
    "path_plot",
    "require_matplotlib",
    "top_view",
    "video_path",
    "write_video",
]
