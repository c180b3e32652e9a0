"""The ``options`` of a meshfree body: defaults and checks.

The case loader checks them and fills the defaults (``hybrid/case/options.py``, errors naming
``bodies[i].options`` or ``generators[i].options``); :func:`meshfree_options` gives the same
normalised table to a caller that builds a component without a case. It returns a
normalised table unchanged.
"""

from hybrid.case.check import Where
from hybrid.case.options import MESHFREE_DEFAULTS as DEFAULTS
from hybrid.case.options import body_options

__all__ = ["DEFAULTS", "meshfree_options"]


def meshfree_options(options, table):
    """Options of one body with defaults filled in.

    Parameters
    ----------
    options : dict
        The body's ``options`` table (may be empty).
    table : str
        Where it came from, e.g. ``"bodies[3].options"``, for error messages.

    Returns
    -------
    dict
    """
    return body_options(Where(None, table), "meshfree", options or {}, None)
