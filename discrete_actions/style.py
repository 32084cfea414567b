"""One home for how every picture looks: colours, markers, text sizes and resolution.

A motion name (``naming.MOTIONS``, paper 2.4's names for what an action does) has one colour
in every figure and panel, and a centroid (paper 2.2) has one marker: two centroids that share
a name share its colour and differ by their marker. The colours are the Okabe-Ito palette
without its yellow, which colour-blind readers can tell apart and which stays visible as a
line on white; the markers tell them apart again in grey print.

Sizes are for a classroom projector: every figure is drawn at ``DPI`` dots per inch and no
text is smaller than ``MIN_FONT`` points (``tests/test_figure_text.py`` holds every public
figure function to both).
"""

from __future__ import annotations

from .naming import MOTIONS

DPI = 100  # every figure's resolution: on screen, in a panel and in a saved file
# The widest figure, in inches: a JupyterLab output area on a 1400-px screen is about 970 px
# wide and shrinks a wider image to fit, and with it the text below MIN_FONT.
MAX_WIDTH = 9.6
MIN_FONT = 9.0  # points: the smallest text any figure may draw (tick labels, legends)
SMALL = 9.0  # legends, tick labels of crowded axes, notes
TEXT = 10.0  # axis labels and panel titles
TITLE = 11.0  # a figure's title

# Okabe-Ito, yellow (#F0E442) left out: too pale for a line on white.
OKABE_ITO = ("#E69F00", "#56B4E9", "#009E73", "#0072B2", "#D55E00", "#CC79A7", "#000000")
YELLOW = "#F0E442"  # fills only (a goal disc), never a line

# One colour per motion name. The left turns are greens and purples, the right turns oranges
# and sky blue, so "left" and "right" read apart before the legend is read.
MOTION_COLOURS: dict[str, str] = {
    "still": "#000000",
    "backward": "#D55E00",
    "hard-left": "#CC79A7",
    "hard-right": "#E69F00",
    "forward": "#0072B2",
    "forward-left": "#009E73",
    "forward-right": "#56B4E9",
}
UNNAMED = "#777777"  # a name outside naming.MOTIONS
NOT_SELECTED = "#bbbbbb"  # points the picture is not about (grey on white)
assert set(MOTION_COLOURS) == set(MOTIONS)

# Lines that are no motion (a label that names none): dark colours no motion name uses.
OTHER_COLOURS = ("#994F00", "#332288", "#882255", "#777777")

MARKERS = ("o", "s", "^", "D", "v", "P", "X", "*", "<", ">", "h", "p")  # one per centroid
CONTROLLER_COLOURS = {"wheels": "#0072B2", "null": "#777777", "open_space": "#D55E00"}
SERIES = ("#0072B2", "#D55E00")  # two series on one axes (right/left wheel, two windows)


def motion_colour(name: str) -> str:
    """The colour of motion ``name`` in every figure (grey for a name outside ``MOTIONS``)."""
    return MOTION_COLOURS.get(name, UNNAMED)


def centroid_marker(c: int) -> str:
    """The marker of centroid ``c`` in every figure."""
    return MARKERS[int(c) % len(MARKERS)]


def centroid_style(c: int, name: str) -> dict:
    """``color`` and ``marker`` for centroid ``c`` named ``name``: the colour says what it does,
    the marker which centroid it is."""
    return {"color": motion_colour(name), "marker": centroid_marker(c)}
