"""Build hook: the wheel carries the repository's data folders inside the package.

``models/``, ``letters/`` and ``benchmarks/`` live at the top of the repository; a built wheel holds them as
``fibo_qp/models``, ``fibo_qp/letters`` and ``fibo_qp/benchmarks``, where :func:`fibo_qp.data.data_dir` finds them.
An editable install gets no copies: its package is the checkout's, and ``data_dir`` reads the folders beside it.
"""

from __future__ import annotations

from typing import Any

from hatchling.builders.hooks.plugin.interface import BuildHookInterface

DATA_FOLDERS = ("models", "letters", "benchmarks")


class DataFoldersHook(BuildHookInterface):
    """Force-include each data folder under ``fibo_qp/`` in the standard (non-editable) wheel."""

    PLUGIN_NAME = "custom"

    def initialize(self, version: str, build_data: dict[str, Any]) -> None:
        if self.target_name == "wheel" and version == "standard":
            for folder in DATA_FOLDERS:
                build_data["force_include"][folder] = f"fibo_qp/{folder}"
