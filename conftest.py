"""nbval settings for the notebooks: compare text, not HTML or JavaScript.

An animation's HTML carries random element ids, and its frames are images (which nbval already
skips); text outputs, where the seeded numbers are printed, are still compared exactly.
"""

import matplotlib

matplotlib.use("Agg")


def pytest_collectstart(collector):
    if getattr(collector, "fspath", None) and collector.fspath.ext == ".ipynb":
        collector.skip_compare += ("text/html", "application/javascript")
