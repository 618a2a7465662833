#!/usr/bin/env python3
"""Checks an HDF5 file against the H5MD 1.1 specification
(https://www.nongnu.org/h5md/h5md.html) and its units module 1.0, and,
given the rubble record it was exported from, that its values equal the
record's (read with h5py alone, not with rubble's code).

    h5md_check.py FILE.h5md [--record RECORD.h5 [--every K]]

Prints every violation found and exits 1 if there is any, 0 otherwise.
Written from the specification's text, independently of the exporter.
"""
import argparse
import re
import sys

import h5py
import numpy as np

# Units module 1.0: SI unit symbols, constants and prefixes.
UNIT_SYMBOLS = {"m", "Ang", "L", "s", "Hz", "kg", "g", "u", "N", "dyn", "Pa", "bar", "atm",
                "poise", "J", "cal", "erg", "eV", "W", "K", "mol", "A", "C", "V", "cd", "rad",
                "degree", "pi", "kB", "Nav", "c", "e"}
PREFIXES = ["da", "E", "P", "T", "G", "M", "k", "h", "d", "c", "m", "u", "n", "p", "f", "a"]
FACTOR = re.compile(r"^([A-Za-z]+)([+-][1-9][0-9]*)?$")
NUMBER = re.compile(r"^[0-9]+(\.[0-9]+)?([+-][0-9]+)?$")


class Checker:
    def __init__(self, f):
        self.f = f
        self.errors = []
        self.units = False  # the units module is declared

    def error(self, where, what):
        self.errors.append(f"{where}: {what}")

    # --- attribute types -----------------------------------------------------
    def attr(self, obj, name, required=True):
        if name not in obj.attrs:
            if required:
                self.error(obj.name, f"missing attribute {name}")
            return None
        return obj.attrs.get_id(name)

    def int_attr(self, obj, name, shape):
        a = self.attr(obj, name)
        if a is None:
            return None
        if a.get_type().get_class() != h5py.h5t.INTEGER:
            self.error(obj.name, f"attribute {name} must be of Integer type")
        if a.shape != shape:
            self.error(obj.name, f"attribute {name} must have shape {shape}, has {a.shape}")
        return obj.attrs[name]

    def string_attr(self, obj, name, shape=(), fixed=True, required=True):
        a = self.attr(obj, name, required)
        if a is None:
            return None
        t = a.get_type()
        if t.get_class() != h5py.h5t.STRING:
            self.error(obj.name, f"attribute {name} must be a string")
            return None
        if fixed and t.is_variable_str():
            self.error(obj.name, f"attribute {name} must be a fixed-length string")
        if not fixed and not t.is_variable_str():
            self.error(obj.name, f"attribute {name} must be a variable-length string")
        if a.shape != shape:
            self.error(obj.name, f"attribute {name} must have shape {shape}, has {a.shape}")
        v = obj.attrs[name]
        dec = (lambda s: s.decode() if isinstance(s, bytes) else str(s))
        return [dec(s) for s in v] if shape else dec(v)

    # --- the h5md group ------------------------------------------------------
    def metadata(self):
        if "h5md" not in self.f or not isinstance(self.f["h5md"], h5py.Group):
            self.error("/", "missing the mandatory group h5md")
            return
        h = self.f["h5md"]
        v = self.int_attr(h, "version", (2,))
        if v is not None and (v[0] != 1 or v[1] < 1):
            self.error(h.name, f"version {list(v)}: this checker knows H5MD 1.1")
        for grp, names in (("author", ["name"]), ("creator", ["name", "version"])):
            if grp not in h:
                self.error(h.name, f"missing group {grp}")
                continue
            for n in names:
                s = self.string_attr(h[grp], n)
                if s is not None and not s:
                    self.error(h[grp].name, f"attribute {n} is empty")
            if grp == "author" and "email" in h[grp].attrs:
                e = self.string_attr(h[grp], "email")
                if e and not re.match(r"^[^@\s]+@[^@\s]+\.[^@\s]+$", e):
                    self.error(h[grp].name, f"email {e!r} is not email@domain.tld")
        self.units = False
        for name, m in h.get("modules", {}).items():
            self.int_attr(m, "version", (2,))
            if name == "units":
                self.units = True
                self.string_attr(m, "system", fixed=False)

    # --- elements ------------------------------------------------------------
    def unit(self, d):
        if "unit" not in d.attrs:
            return
        if not self.units:
            self.error(d.name, "has a unit attribute but the units module is not declared")
        s = self.string_attr(d, "unit", fixed=False)
        if s is None:
            return
        if d.attrs.get_id("unit").get_type().get_cset() != h5py.h5t.CSET_ASCII:
            self.error(d.name, "unit must use the ASCII character set")
        seen = set()
        for i, factor in enumerate(s.split(" ")):
            if NUMBER.match(factor):
                if i != 0:
                    self.error(d.name, f"unit {s!r}: a number may only be the first factor")
                continue
            m = FACTOR.match(factor)
            sym = m and m.group(1)
            base = sym if sym in UNIT_SYMBOLS else next(
                (sym[len(p):] for p in PREFIXES if sym and sym.startswith(p)
                 and sym[len(p):] in UNIT_SYMBOLS), None)
            if not m or base is None:
                self.error(d.name, f"unit {s!r}: {factor!r} is not a unit factor")
            elif sym in seen:
                self.error(d.name, f"unit {s!r}: {sym} occurs twice")
            seen.add(sym)

    def time_dependent(self, g):
        """Checks a time-dependent element; returns (step, time, value) or None."""
        if "value" not in g or "step" not in g:
            self.error(g.name, "a time-dependent element needs step and value")
            return None
        step, value = g["step"], g["value"]
        time = g.get("time")
        if step.dtype.kind not in "iu":
            self.error(step.name, "step must be of Integer type")
        if value.ndim < 1:
            self.error(value.name, "value needs a [variable] first dimension")
            return None
        if value.maxshape[0] is not None:
            self.error(value.name, "the first dimension of value must be variable (extendible)")
        if step.shape == ():  # fixed step and time storage
            for ds in [step] + ([time] if time is not None else []):
                if ds.shape != ():
                    self.error(ds.name, "must be scalar like step")
        else:
            if step.ndim != 1 or step.shape[0] != value.shape[0]:
                self.error(g.name, f"step {step.shape} does not match value {value.shape}")
            s = step[()]
            if len(s) > 1 and not (np.diff(s) > 0).all():
                self.error(step.name, "steps must increase monotonically")
            if time is not None:
                if time.dtype.kind not in "fiu":
                    self.error(time.name, "time must be Float or Integer")
                if time.shape != step.shape:
                    self.error(time.name, "time must have the shape of step")
                t = time[()]
                if len(t) > 1 and not (np.diff(t) > 0).all():
                    self.error(time.name, "times must increase monotonically")
        for ds in [value] + ([time] if time is not None else []):
            self.unit(ds)
        return step, time, value

    def same_object(self, a, b):
        return a is not None and b is not None and a.id == b.id  # hard links: one object

    def particles(self):
        if "particles" not in self.f:
            return
        for gname, g in self.f["particles"].items():
            if "box" not in g:
                self.error(g.name, "missing the mandatory group box")
                continue
            box = g["box"]
            dim = self.int_attr(box, "dimension", ())
            D = int(dim) if dim is not None else None
            boundary = self.string_attr(box, "boundary", (D,) if D else (0,))
            if boundary and any(b not in ("periodic", "none") for b in boundary):
                self.error(box.name, f"boundary {boundary}: each must be periodic or none")
            if "edges" not in box and boundary and "periodic" in boundary:
                self.error(box.name, "edges may only be left out when every boundary is none")
            pos = g.get("position")
            n = None
            for name, el in g.items():
                if name == "box":
                    continue
                if isinstance(el, h5py.Dataset):  # time-independent: [N]...
                    n = n if n is not None else el.shape[0]
                    if el.shape[0] != n:
                        self.error(el.name, f"{el.shape[0]} particles, other elements {n}")
                    self.unit(el)
                    shape = el.shape[1:]
                else:
                    r = self.time_dependent(el)
                    if r is None:
                        continue
                    step, time, value = r
                    n = n if n is not None else value.shape[1]
                    if value.ndim < 2 or value.shape[1] != n:
                        self.error(value.name, f"second dimension must be the {n} particles")
                    shape = value.shape[2:]
                    if name == "image" and pos is None:
                        self.error(el.name, "image needs position")
                    if name == "image" and not (self.same_object(step, pos["step"])):
                        self.error(el.name, "step of image must be a hard link to position's")
                    dt = value.dtype
                if isinstance(el, h5py.Dataset):
                    dt = el.dtype
                if name in ("position", "velocity", "force", "image"):
                    if shape != (D,) or dt.kind not in "fiu":
                        self.error(el.name, f"must be Float/Integer vectors of dimension {D}")
                if name == "mass" and dt.kind != "f":
                    self.error(el.name, "mass must be of Float type")
                if name in ("species", "id") and dt.kind not in "iu":
                    self.error(el.name, f"{name} must be of Integer (or Enumeration) type")
            if "edges" in box:
                e = box["edges"]
                if isinstance(e, h5py.Group):
                    r = self.time_dependent(e)
                    if r and r[2].shape[1:] not in ((D,), (D, D)):
                        self.error(e.name, f"edges/value rows must be [{D}] or [{D}][{D}]")
                    if r and pos is not None and "step" in pos:
                        if not self.same_object(e["step"], pos["step"]) or (
                                "time" in pos and not self.same_object(e.get("time"),
                                                                       pos["time"])):
                            self.error(e.name, "box step/time must be hard links to position's")
                elif e.shape not in ((D,), (D, D)):
                    self.error(e.name, f"edges must be [{D}] or [{D}][{D}]")

    def connectivity(self):
        if "connectivity" not in self.f:
            return
        for name, el in self.f["connectivity"].items():
            a = el.attrs.get("particles_group")
            target = None
            if not isinstance(a, h5py.Reference) or not a:
                self.error(el.name, "needs an object reference attribute particles_group")
            else:
                target = self.f[a]
                if not target.name.startswith("/particles/"):
                    self.error(el.name, f"particles_group refers to {target.name}, not /particles")
            if isinstance(el, h5py.Group):
                r = self.time_dependent(el)
                if r is None:
                    continue
                v = r[2]
            else:
                v = el
            if v.dtype.kind not in "iu":
                self.error(v.name, "tuples must be of Integer type")
            user_fill = v.id.get_create_plist().fill_value_defined()
            fill = v.fillvalue if user_fill == h5py.h5d.FILL_VALUE_USER_DEFINED else None
            data = v[()]
            live = data[(data != fill).all(axis=-1)] if fill is not None else data
            if target is not None and "position" in target and "id" not in target:
                n = target["position"]["value"].shape[1]
                if live.size and (live.min() < 0 or live.max() >= n):
                    self.error(v.name, f"indices outside [0, {n}) that are not the fill value")

    def run(self):
        self.metadata()
        self.particles()
        self.connectivity()
        for name, el in self.f.get("observables", {}).items():
            if isinstance(el, h5py.Group) and "value" in el:
                self.time_dependent(el)
        return self.errors


def compare_with_record(f, path, every, errors):
    """The exported values equal the record's (every `every`-th frame)."""
    rec = h5py.File(path, "r")
    fr = rec["frames"]
    g = f["particles/all"]

    def same(what, a, b):
        if a.shape != b.shape or not np.array_equal(a, b, equal_nan=a.dtype.kind == "f"):
            errors.append(f"{what}: differs from the record")

    same("position step", g["position/step"][()], fr["step"][::every])
    same("position time", g["position/time"][()], fr["time"][::every])
    for el, (cx, cy) in {"position": ("x", "y"), "velocity": ("vx", "vy"),
                         "force": ("fx", "fy")}.items():
        same(el, g[el]["value"][()], np.stack([fr[cx][::every], fr[cy][::every]], axis=-1))
    for el in ("angle", "omega", "torque"):
        same(el, g[el]["value"][()], fr[el][::every])
    same("mass", g["mass"][()], rec["static/mass"][()])
    same("radius", g["radius"][()], rec["static/radius"][()])
    if "stress" in fr:
        same("stress", g["stress/value"][()], fr["stress"][::every].reshape(-1, fr["x"].shape[1],
                                                                            2, 2))
    if "coordination" in fr:
        same("coordination", g["coordination/value"][()], fr["coordination"][::every])
    if "contacts" in fr:
        v = f["connectivity/contacts/value"][()]
        ks = range(0, fr["step"].shape[0], every)
        if v.shape[0] != len(ks):
            errors.append(f"contacts: {v.shape[0]} frames, the record has {len(ks)}")
            ks = []
        for row, k in enumerate(ks):
            o, c = fr["contact_offset"][k], fr["contact_count"][k]
            t = fr["contacts"][o:o + c]
            same(f"contacts of frame {k}", v[row, :c], np.column_stack([t["i"], t["j"]]))
            if (v[row, c:] != -1).any():
                errors.append(f"contacts of frame {k}: padding is not the fill value -1")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("file")
    ap.add_argument("--record")
    ap.add_argument("--every", type=int, default=1)
    a = ap.parse_args()
    with h5py.File(a.file, "r") as f:
        errors = Checker(f).run()
        if a.record and not errors:
            compare_with_record(f, a.record, a.every, errors)
    for e in errors:
        print(e)
    print(f"{a.file}: {'H5MD 1.1 conformant' if not errors else f'{len(errors)} problems'}"
          + (f", values equal {a.record}" if a.record and not errors else ""))
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
