"""A student's chosen settings, saved in one notebook and loaded in the next.

The settings are the fields of ``pipeline.Config`` as a small JSON file (schema
``discrete-actions/settings/1``). The widget panels save to and load from
``settings.json`` beside the notebooks by default; any path works. The file is written
atomically, and a file that is not a settings file, or holds an invalid value, gives a clear
error that names the field.
"""

from __future__ import annotations

import json
import os
from dataclasses import asdict, fields
from pathlib import Path

from .checks import DiscreteActionsError
from .config import Config
from .files import write_text

SCHEMA = "discrete-actions/settings/1"
DEFAULT_PATH = Path("settings.json")
FIELDS = tuple(f.name for f in fields(Config))


def save(cfg: Config, path: str | os.PathLike = DEFAULT_PATH) -> Path:
    """Write ``cfg`` to ``path`` (JSON), atomically."""
    if not isinstance(cfg, Config):
        raise DiscreteActionsError(f"cfg must be a Config, got {type(cfg).__name__}")
    path = Path(path)
    if not path.parent.is_dir():
        raise DiscreteActionsError(f"path: the folder {path.parent} does not exist")
    return write_text(path, json.dumps({"schema": SCHEMA, "config": asdict(cfg)}, indent=2) + "\n")


def load(path: str | os.PathLike = DEFAULT_PATH) -> Config:
    """Read settings saved by ``save``. Fields the file does not name keep their defaults."""
    path = Path(path)
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise DiscreteActionsError(f"path: no settings file at {path}") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise DiscreteActionsError(f"path: {path} is not a settings file ({e})") from None
    if not isinstance(doc, dict) or doc.get("schema") != SCHEMA or not isinstance(doc.get("config"), dict):
        raise DiscreteActionsError(f"path: {path} is not a settings file (schema {SCHEMA!r} expected)")
    unknown = sorted(set(doc["config"]) - set(FIELDS))
    if unknown:
        raise DiscreteActionsError(f"{path}: unknown settings {unknown}; valid fields are {list(FIELDS)}")
    return Config(**doc["config"])  # Config checks every value and names a bad one


def load_or_default(path: str | os.PathLike = DEFAULT_PATH, default: Config | None = None) -> tuple[Config, str]:
    """``load(path)`` if the file exists, else ``default``; with a sentence saying where the
    settings came from (empty when nothing was saved: the default needs no comment)."""
    path = Path(path)
    what = "default settings" if default is None else "the notebook's settings"
    default = default or Config()
    if not path.exists():
        return default, ""
    try:
        return load(path), f"settings loaded from {path}"
    except DiscreteActionsError as e:
        return default, f"{what} ({e})"
