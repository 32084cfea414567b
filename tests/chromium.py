"""Debian's Chromium for the tests that drive a browser (test_browser.py, test_book.py): where it
is, and the one rule for when it or Playwright is missing (skip, but fail under CI=true)."""

import os
from pathlib import Path

import pytest

CHROMIUM = Path("/usr/bin/chromium")  # never a downloaded browser (../shared/BROWSER-TESTS.md)


def need_browser(who: str) -> None:
    """Skip the calling test (fail it under CI=true) unless Chromium and Playwright are here;
    ``who`` names the tests in the message ("browser tests", "the book's tests")."""
    missing = []
    if not CHROMIUM.exists():
        missing.append(f"{CHROMIUM} (apt-get install chromium)")
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        missing.append("the playwright package (pip install playwright)")
    if missing:
        message = f"{who} need " + " and ".join(missing)
        if os.environ.get("CI") == "true":
            pytest.fail(message)
        pytest.skip(message)
