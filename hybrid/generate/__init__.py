"""Sample generators: ``[[generators]]`` tables that make many bodies at once.

Two kinds (keys in docs/generators.md, modelling choices in docs/physics.md (section 7.4)):

* ``"voronoi-matrix"``: a Voronoi polycrystal, periodic in x, with a target grain-size
  distribution, a flat top and a bottom of whole cells (:mod:`.voronoi_matrix`);
* ``"fourier-debris"``: a layer of Fourier-descriptor grains fitted in Voronoi cells
  (:mod:`.fourier_debris`).

The case loader calls :func:`validate_generator` on each table, then :func:`expand` with a
generator seeded from ``run.seed``.
"""

from hybrid.errors import CaseError
from hybrid.generate import fourier_debris, voronoi_matrix

__all__ = ["KINDS", "validate_generator", "expand"]

KINDS = {"voronoi-matrix": voronoi_matrix, "fourier-debris": fourier_debris}


def validate_generator(table, where):
    """Validate one ``[[generators]]`` table and fill its defaults.

    Parameters
    ----------
    table : dict
        The raw table (``kind``, ``group`` and the keys of its kind).
    where : dict
        ``file`` and ``table`` (e.g. ``"generators[0]"``) for error messages.

    Returns
    -------
    dict
        The normalized table (every key present, sizes as distribution parameters).

    Raises
    ------
    hybrid.errors.CaseError
        On an unknown kind or key, a missing required key or a value out of range.
    """
    if not isinstance(table, dict):
        raise CaseError("must be a table", file=where.get("file"), table=where.get("table"))
    kind = table.get("kind")
    if kind not in KINDS:
        raise CaseError(f"unknown generator kind (expected one of {', '.join(KINDS)})",
                        file=where.get("file"), table=where.get("table"), key="kind", value=kind)
    return KINDS[kind].validate(table, where)


def expand(table, run, rng):
    """Make the bodies of a normalized generator table.

    Parameters
    ----------
    table : dict
        Output of :func:`validate_generator`.
    run : dict
        The run table: ``periodic_x`` (µm or None) and ``seed``.
    rng : numpy.random.Generator
        Every random draw comes from it (same state, same bodies).

    Returns
    -------
    list of dict
        Bodies in the loader's normalized form, named ``f"{group}_{i:05d}"``, polygons
        counter-clockwise (vertices of periodic samples may extend outside ``[0, L)``).
    """
    return KINDS[table["kind"]].expand(table, run, rng)
