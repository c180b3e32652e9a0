"""Small checkers shared by the generator validators (each raises a one-line CaseError)."""

import math

from hybrid.errors import CaseError

__all__ = ["Checker"]

MODELS = ("rigid", "meshfree", "fem")


class Checker:
    """Reads keys of one ``[[generators]]`` table, records them, raises on bad values."""

    def __init__(self, table, where):
        self.table = table
        self.where = where
        self.seen = {"kind", "group"}

    def error(self, message, key=None, value=CaseError._missing):
        return CaseError(message, file=self.where.get("file"), table=self.where.get("table"),
                         key=key, value=value)

    def has(self, key):
        return key in self.table

    def get(self, key, default=CaseError._missing):
        self.seen.add(key)
        if key in self.table:
            return self.table[key]
        if default is CaseError._missing:
            raise self.error("is required", key=key)
        return default

    def number(self, key, default=CaseError._missing, lo=None, hi=None, lo_open=False, hi_open=False,
               integer=False):
        v = self.get(key, default)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise self.error("must be a number", key, v)
        if integer and int(v) != v:
            raise self.error("must be an integer", key, v)
        if lo is not None and (v < lo or (lo_open and v == lo)):
            raise self.error(f"must be {'>' if lo_open else '>='} {lo}", key, v)
        if hi is not None and (v > hi or (hi_open and v == hi)):
            raise self.error(f"must be {'<' if hi_open else '<='} {hi}", key, v)
        return int(v) if integer else float(v)

    def string(self, key, default=CaseError._missing, choices=None):
        v = self.get(key, default)
        if not isinstance(v, str) or not v:
            raise self.error("must be a non-empty string", key, v)
        if choices is not None and v not in choices:
            raise self.error(f"must be one of {', '.join(choices)}", key, v)
        return v

    def interval(self, key, default=CaseError._missing):
        v = self.get(key, default)
        if v is None:
            return None
        ok = isinstance(v, (list, tuple)) and len(v) == 2 and all(
            isinstance(t, (int, float)) and not isinstance(t, bool) and math.isfinite(t) for t in v)
        if not ok:
            raise self.error("must be two numbers [low, high] (µm)", key, v)
        if not v[1] > v[0]:
            raise self.error("must have low < high", key, v)
        return [float(v[0]), float(v[1])]

    def common(self, default_model):
        """The keys every generator has: model, material, node_spacing, options."""
        out = {
            "kind": self.table.get("kind"),
            "group": self.table.get("group"),
            "model": self.string("model", default_model, MODELS),
            "material": self.string("material"),
            "node_spacing": self.number("node_spacing", 0.1, lo=0.0, lo_open=True),
        }
        opts = self.get("options", {})
        if not isinstance(opts, dict):
            raise self.error("must be a table", "options", opts)
        out["options"] = dict(opts)
        g = out["group"]
        if not isinstance(g, str) or not g:
            raise self.error("must be a non-empty string", "group", g)
        return out

    def finish(self):
        for k in self.table:
            if k not in self.seen:
                raise self.error("unknown key", k, self.table[k])
