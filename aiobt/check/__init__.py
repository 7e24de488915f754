"""Checks of tree files without running them: every load error located by file, line and
column (:func:`validate_file`), and what loads but is likely wrong (:func:`lint_file`)."""

from __future__ import annotations

__all__ = ("Diagnostic", "LoadedFile", "lint_file", "load_file", "validate_file")

from .diagnostics import Diagnostic
from .lint import lint_file
from .validate import LoadedFile, load_file, validate_file
