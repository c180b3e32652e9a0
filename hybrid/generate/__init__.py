"""Sample generators: ``[[generators]]`` tables that make many bodies at once.

Two kinds (keys in docs/generators.md, modelling choices in docs/physics.md (section 7.4)):

* ``"voronoi-matrix"``: a Voronoi polycrystal, periodic in x, with a target grain-size
  distribution, a flat top and a bottom of whole cells (:mod:`.voronoi_matrix`);
* ``"fourier-debris"``: a layer of Fourier-descriptor grains fitted in Voronoi cells
  (:mod:`.fourier_debris`).

The case loader calls :func:`validate_generator` on each table, then :func:`expand` with a
generator seeded from ``run.seed``.
"""

from hybrid.case.check import check_keys, get_choice
from hybrid.generate import fourier_debris, voronoi_matrix

__all__ = ["KINDS", "validate_generator", "expand"]

KINDS = {"voronoi-matrix": voronoi_matrix, "fourier-debris": fourier_debris}


def validate_generator(table, where):
    """Validate one ``[[generators]]`` table and fill its defaults.

    Parameters
    ----------
    table : dict
        The raw table (``kind``, ``group`` and the keys of its kind).
    where : hybrid.case.check.Where
        The table's place (file and table, e.g. ``Where("case.toml", "generators[0]")``):
        errors name it, its ``size`` sub-table ``generators[0].size``.

    Returns
    -------
    dict
        The normalized table (every key present, sizes as distribution parameters).

    Raises
    ------
    hybrid.errors.CaseError
        On an unknown kind or key, a missing required key or a value out of range.
    """
    check_keys(where, table, table if isinstance(table, dict) else ())
    kind = get_choice(where, table, "kind", tuple(KINDS))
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
