"""Case files: load and check a case (TOML file or dict) into a :class:`Case`.

* :mod:`.load`: :func:`load_case`, the :class:`Case` and the checks of each table;
* :mod:`.check`: the checker vocabulary (:class:`~.check.Where`, ``get_real`` ...) every
  table's check uses, the case's and the generators' alike;
* :mod:`.loads`: the ``[[loads]]`` tables;
* :mod:`.text`: the TOML text of a case given as a dict.

The v1 contract of case and result files, its extensions and the normalised tables
the builder reads are in ``docs/case-format.md``.
"""

from hybrid.case.load import Case, load_case

__all__ = ["Case", "load_case"]
