"""settings.json as a hostile user writes it (issue 16): every bad value is one line naming the
key, the value and the allowed range; a bad file never raises out of load_or_default."""

import json
from decimal import Decimal

import hostile
import pytest
from hostile import as_nobody, needs_nobody

from discrete_actions import settings
from discrete_actions.checks import DiscreteActionsError
from discrete_actions.config import Config

shared = hostile.shared  # the fixture


def write(path, config=None, **doc):
    body = {"schema": settings.SCHEMA, "config": config if config is not None else {}} | doc
    path.write_text(json.dumps(body))
    return path


BAD_VALUES = [
    ("alpha", "0.01", "alpha must be in (0, 1), got '0.01' (a string)"),
    ("alpha", True, "alpha must be in (0, 1), got True (a boolean)"),
    ("alpha", [0.01], "alpha must be in (0, 1), got [0.01] (a list)"),
    ("alpha", None, "alpha must be in (0, 1), got None (null)"),
    ("alpha", 1.5, "alpha must be in (0, 1), got 1.5"),
    ("alpha", 0, "alpha must be in (0, 1), got 0"),
    ("experience_alpha", {"v": 1}, "experience_alpha must be in (0, 1), got {'v': 1} (an object)"),
    ("k", "8", "k must be in [1, 100], got '8' (a string)"),
    ("k", 8.0, "k must be in [1, 100], got 8.0 (a number)"),
    ("k", 0, "k must be in [1, 100], got 0"),
    ("L", False, "L must be in [2, 2000], got False (a boolean)"),
    ("band", "none", "band must be in [0, 29] (below L 30) or null, got 'none' (a string)"),
    ("engine", 3, "engine must be one of 'numba', 'tslearn', 'features', got 3 (an integer)"),
    ("seed", -1, "seed must be in [0, 9223372036854775807], got -1"),
]


@pytest.mark.parametrize(("key", "value", "fragment"), BAD_VALUES)
def test_a_bad_value_names_the_key_the_value_and_the_range(tmp_path, key, value, fragment):
    path = write(tmp_path / "s.json", {"L": 30, key: value} if key != "L" else {key: value})
    with pytest.raises(DiscreteActionsError) as info:
        settings.load(path)
    msg = str(info.value)
    assert fragment in msg and "s.json" in msg and "\n" not in msg, msg
    cfg, why = settings.load_or_default(path)
    assert cfg == Config() and fragment in why


def test_config_refuses_a_string_bytes_a_decimal_or_a_bool_for_a_number():
    """Config itself refuses them (it took and stored them before issue 16's second part), so
    settings.save never meets one."""
    for value, kind in (("0.01", "a str"), (b"0.01", "a bytes"), (Decimal("0.01"), "a Decimal"), (True, "a bool")):
        with pytest.raises(DiscreteActionsError, match=rf"^alpha must be a number in \(0, 1\), got .* \({kind}\)$"):
            Config(alpha=value)


BAD_FILES = {
    "nested": ("[" * 20_000 + "]" * 20_000, "JSON nested too deeply"),
    "nested config": ('{"schema": "discrete-actions/settings/1", "config": ' + "[" * 20_000 + "]" * 20_000 + "}",
                      "nested too deeply"),
    "a list": ("[1, 2]", "it holds a list, not an object"),
    "a string": ('"hello"', "it holds a string"),
    "null": ("null", "it holds null"),
    "not JSON": ("{oops", "is not a settings file (Expecting"),
    "huge int": ('{"a": ' + "1" * 5000 + "}", "is not a settings file (Exceeds the limit"),
    "other schema": ('{"schema": "x", "config": {}}', "schema 'discrete-actions/settings/1' expected"),
    "config a list": ('{"schema": "discrete-actions/settings/1", "config": [1]}', "config must be an object"),
    "unknown key": ('{"schema": "discrete-actions/settings/1", "config": {}, "x": 1}', "unknown key 'x'"),
    "unknown setting": ('{"schema": "discrete-actions/settings/1", "config": {"colour": 1}}', "unknown settings"),
    "NaN": ('{"schema": "discrete-actions/settings/1", "config": {"alpha": NaN}}', "finite number in (0, 1), got nan"),
    "not UTF-8": (b"\xff\xfe{}", "is not a settings file"),
    "huge": (" " * (settings.MAX_BYTES + 1) + "{}", f"one is under {settings.MAX_BYTES}"),
}  # fmt: skip


@pytest.mark.parametrize("case", list(BAD_FILES))
def test_a_bad_file_is_one_line_and_load_or_default_gives_the_default(tmp_path, case):
    content, fragment = BAD_FILES[case]
    path = tmp_path / "s.json"
    path.write_bytes(content if isinstance(content, bytes) else content.encode())
    with pytest.raises(DiscreteActionsError) as info:
        settings.load(path)
    assert fragment in str(info.value) and "\n" not in str(info.value), str(info.value)
    cfg, why = settings.load_or_default(path, default=Config(k=5))
    assert cfg == Config(k=5) and why.startswith("the notebook's settings (") and fragment in why


def test_good_files_and_odd_paths(tmp_path):
    path = write(tmp_path / "s.json", {"alpha": 1e-3, "k": 5, "band": None})
    assert settings.load(path) == Config(alpha=1e-3, k=5)
    assert settings.load_or_default(tmp_path / ("x" * 300))[1].startswith("default settings (")
    assert settings.load_or_default(tmp_path / "missing.json") == (Config(), "")
    with pytest.raises(DiscreteActionsError, match="is not a settings file"):
        settings.load(tmp_path)  # a folder


@needs_nobody
def test_an_unreadable_file_says_permission_denied(shared):
    path = write(shared / "s.json", {"k": 5})
    path.chmod(0o000)
    run = as_nobody(
        "from discrete_actions import settings\n"
        f"print(settings.load_or_default({str(path)!r})[1])\n"
    )  # fmt: skip
    assert run.returncode == 0, run.stderr
    assert "cannot be read: permission denied" in run.stdout
