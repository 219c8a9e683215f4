"""The ``tawex`` command line: parse, call the API, print.

:mod:`.main` holds the core commands (``urdf``, ``jacobian``, ``workspace``, ``reproduce``) and
registers the command groups by plain imports: :mod:`.simulate` (``simulate``, ``validate``),
:mod:`.identify` (``identify ...``), :mod:`.view` (``view``). :mod:`.common` has the shared
options and number types.
"""

from .main import build_parser, main

__all__ = ["build_parser", "main"]
