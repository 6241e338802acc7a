"""YAML text to Python values, parsed by libyaml where PyYAML has it, with the pure-Python parser's errors."""

from __future__ import annotations

from typing import Any

import yaml


def load_yaml_text(text: str, loader: type = yaml.SafeLoader, fast: type | None = None) -> Any:
    """``yaml.load(text, loader)``, parsed by libyaml (``fast``, default ``yaml.CSafeLoader``) where PyYAML has it.

    Where the fast parser fails, the text is parsed again by ``loader`` (pure Python), so that an error is the one
    ``loader`` raises (its message and position) whichever parser is installed.
    """
    fast = fast or getattr(yaml, "CSafeLoader", None)
    if fast is not None:
        try:
            return yaml.load(text, Loader=fast)
        except yaml.YAMLError:
            pass
    return yaml.load(text, Loader=loader)
