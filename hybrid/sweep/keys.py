"""Addresses of case keys (``contacts[grains-base].p_lim``) and setting them in case tables.

Grammar (docs/sweeps.md): segments joined by ``.``; a segment is a table or key name,
optionally followed by one selector in brackets that picks entries of a list of tables:

``[3]``
    the entry of that index (from 0);
``[grains-base]`` or ``[grains,base]``
    the contact between these two groups, in either order (a ``-`` inside group names is
    fine as long as one split names an existing pair);
``[workpiece]``
    the entry whose ``name`` (bodies), else ``group`` (generators), is that word;
``[law=czm-fatigue]``
    every entry whose key has that value (at least one): the key is set in all of them.

Missing tables on the way are created (``run.dt_safety`` where the base has no such key),
so a misspelt key reaches `hybrid.load_case`, which names it with a did-you-mean.
"""

import re

__all__ = ["KeyPathError", "parse_address", "set_key"]

_SEG = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)(?:\[([^\[\]]+)\])?$")


class KeyPathError(ValueError):
    """An address that does not parse, or selects nothing in the case."""


def parse_address(address):
    """``"contacts[grains-base].p_lim"`` -> ``[("contacts", "grains-base"), ("p_lim", None)]``."""
    if not isinstance(address, str) or not address.strip():
        raise KeyPathError(f"a key address is a non-empty string, not {address!r}")
    segs = []
    for part in address.split("."):
        m = _SEG.match(part.strip())
        if m is None:
            raise KeyPathError(f"{address!r}: cannot read {part!r} (expected name or name[selector])")
        segs.append((m.group(1), m.group(2).strip() if m.group(2) is not None else None))
    return segs


def _pair_matches(entries, sel):
    """Indices of the contacts between the two groups ``sel`` names."""
    splits = [sel.split(",")] if "," in sel else [[sel[:k], sel[k + 1:]] for k, c in enumerate(sel) if c == "-"]
    found = []
    for a, b in (tuple(s.strip() for s in pair) for pair in splits if len(pair) == 2):
        for k, e in enumerate(entries):
            between = e.get("between") if isinstance(e, dict) else None
            if isinstance(between, (list, tuple)) and len(between) == 2 and sorted(map(str, between)) == sorted((a, b)):
                if k not in found:
                    found.append(k)
    return found


def _select(entries, sel, where):
    """Indices of the entries of list ``entries`` that selector ``sel`` picks."""
    if re.fullmatch(r"-?\d+", sel):
        k = int(sel)
        if not 0 <= k < len(entries):
            raise KeyPathError(f"{where}[{sel}]: index out of range (the case has {len(entries)} entries)")
        return [k]
    if "=" in sel:
        key, value = (s.strip() for s in sel.split("=", 1))
        hit = [k for k, e in enumerate(entries) if isinstance(e, dict) and key in e and _text(e[key]) == value]
        if not hit:
            have = sorted({_text(e[key]) for e in entries if isinstance(e, dict) and key in e})
            raise KeyPathError(f"{where}[{sel}]: no entry has {key} = {value} "
                               f"(values there: {', '.join(have) or 'none'})")
        return hit
    hit = [k for k, e in enumerate(entries) if isinstance(e, dict) and e.get("name") == sel]
    if not hit:
        hit = [k for k, e in enumerate(entries) if isinstance(e, dict) and "name" not in e and e.get("group") == sel]
    if not hit:
        hit = _pair_matches(entries, sel)
        if len(hit) > 1:
            raise KeyPathError(f"{where}[{sel}]: {len(hit)} entries are between these groups "
                               f"(indices {', '.join(map(str, hit))}): address one by its index")
    if not hit:
        pairs = ["-".join(map(str, e["between"])) for e in entries if isinstance(e, dict) and "between" in e]
        names = [str(e.get("name", e.get("group"))) for e in entries if isinstance(e, dict)
                 and ("name" in e or "group" in e)]
        have = pairs or names
        raise KeyPathError(f"{where}[{sel}]: no entry named {sel!r} and no contact between such groups "
                           f"(there: {', '.join(have) or 'nothing'})")
    return hit


def _text(v):
    if isinstance(v, float) and v.is_integer():
        return str(int(v))
    return str(v)


def set_key(tables, address, value):
    """Set the key at ``address`` to ``value`` in case tables ``tables`` (a dict, changed in
    place); a selector that picks several entries sets the key in each.

    Raises
    ------
    KeyPathError
        The address does not parse, a selector picks nothing, or a segment that must be a
        table (list of tables) is a value.
    """
    segs = parse_address(address)
    targets = [tables]
    where = ""
    for depth, (name, sel) in enumerate(segs):
        last = depth == len(segs) - 1
        where = f"{where}.{name}" if where else name
        nxt = []
        for t in targets:
            if not isinstance(t, dict):
                raise KeyPathError(f"{address!r}: {where} is inside a value, not a table")
            if sel is None:
                if last:
                    t[name] = value
                else:
                    nxt.append(t.setdefault(name, {}))
                continue
            entries = t.get(name)
            if not isinstance(entries, list):
                raise KeyPathError(f"{address!r}: {where} is not a list of tables in the case, "
                                   f"so [{sel}] selects nothing")
            picked = _select(entries, sel, where)
            if last:
                for k in picked:
                    entries[k] = value
            else:
                nxt.extend(entries[k] for k in picked)
        targets = nxt
        if sel is not None:
            where = f"{where}[{sel}]"
    return tables
