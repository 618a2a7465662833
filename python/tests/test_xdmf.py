"""The XDMF sidecar (record.xmf) read as a generic XDMF reader would: the XML
parses, every HDF data item names an existing dataset of the stated shape and
type, every hyperslab lies inside its dataset, and what the items select (the
particles and the contact network, frame by frame) equals the record, read
here with h5py alone."""
import pathlib
import xml.etree.ElementTree as ET

import h5py
import numpy as np
import pytest

# XDMF NumberType/Precision -> numpy kind and item size.
KINDS = {("Float", "8"): ("f", 8), ("Float", "4"): ("f", 4), ("Int", "4"): ("i", 4),
         ("Int", "8"): ("i", 8), ("UInt", "4"): ("u", 4)}


def dims(item):
    return tuple(int(d) for d in item.get("Dimensions").split())


class Resolver:
    """Evaluates XDMF DataItems (HDF and HyperSlab of HDF) with h5py, checking them."""

    def __init__(self, xmf):
        self.dir = pathlib.Path(xmf).parent
        self.files = {}

    def hdf(self, item):
        ref = item.text.strip()
        fname, _, path = ref.rpartition(":")
        f = self.files.setdefault(fname, h5py.File(self.dir / fname, "r"))
        assert path in f, f"{ref}: no such dataset"
        d = f[path]
        assert d.shape == dims(item), f"{ref}: shape {d.shape}, the XDMF says {dims(item)}"
        kind, size = KINDS[(item.get("NumberType", "Float"), item.get("Precision", "4"))]
        assert d.dtype.kind == kind and d.dtype.itemsize == size, f"{ref}: dtype {d.dtype}"
        return d

    def value(self, item):
        if item.get("ItemType") == "HyperSlab":
            sel, src = list(item)
            assert sel.get("Format") == "XML"
            start, stride, count = np.array(sel.text.split(), int).reshape(dims(sel))
            d = self.hdf(src)
            assert len(start) == d.ndim
            last = start + stride * (count - 1)
            assert (start >= 0).all() and (last < d.shape).all(), f"hyperslab outside {d.name}"
            idx = tuple(slice(s, s + st * c, st) for s, st, c in zip(start, stride, count))
            v = d[idx]
            assert v.size == np.prod(dims(item)), f"hyperslab of {d.name}: size"
            return v.reshape(dims(item))
        assert item.get("Format") == "HDF"
        return self.hdf(item)[()]


def grids(root, name):
    coll = [g for g in root.iter("Grid") if g.get("Name") == name]
    assert len(coll) == 1 and coll[0].get("CollectionType") == "Temporal"
    return list(coll[0].findall("Grid"))


@pytest.fixture(scope="module")
def sidecar(recorded):
    result, _ = recorded
    xmf = result["xmf"]
    return xmf, ET.parse(xmf).getroot(), h5py.File(result["record"], "r")


def test_particles_equal_the_record(sidecar):
    xmf, root, rec = sidecar
    res = Resolver(xmf)
    frames = grids(root, "particles")
    assert len(frames) == rec["frames/time"].shape[0]
    for k, g in enumerate(frames):
        assert float(g.find("Time").get("Value")) == rec["frames/time"][k]
        x, y = (res.value(i) for i in g.find("Geometry"))
        np.testing.assert_array_equal(x, rec["frames/x"][k])
        np.testing.assert_array_equal(y, rec["frames/y"][k])
        for a in g.findall("Attribute"):
            v = res.value(a.find("DataItem"))
            name = a.get("Name")
            if name == "radius":
                np.testing.assert_array_equal(v, rec["static/radius"][()])
            elif name.startswith("stress_"):
                c = ["stress_xx", "stress_xy", "stress_yx", "stress_yy"].index(name)
                np.testing.assert_array_equal(v, rec["frames/stress"][k, :, c])
            else:
                np.testing.assert_array_equal(v, rec["frames/" + name][k])


def test_contact_network_equals_the_record(sidecar):
    xmf, root, rec = sidecar
    res = Resolver(xmf)
    frames = grids(root, "contacts")
    table = rec["frames/contacts"]
    assert len(frames) == rec["frames/time"].shape[0]
    for k, g in enumerate(frames):
        assert float(g.find("Time").get("Value")) == rec["frames/time"][k]
        off, cnt = rec["frames/contact_offset"][k], rec["frames/contact_count"][k]
        c = table[off:off + cnt]
        topo = g.find("Topology")
        assert topo.get("TopologyType") == "Polyline" and topo.get("NodesPerElement") == "2"
        assert int(topo.get("NumberOfElements")) == cnt
        pairs = res.value(topo.find("DataItem"))
        np.testing.assert_array_equal(pairs, np.column_stack([c["i"], c["j"]]))
        # The segments join the partners' centres: the frame's particle positions.
        x, y = (res.value(i) for i in g.find("Geometry"))
        np.testing.assert_array_equal(x, rec["frames/x"][k])
        np.testing.assert_array_equal(y, rec["frames/y"][k])
        cells = {a.get("Name"): a for a in g.findall("Attribute")}
        assert all(a.get("Center") == "Cell" for a in cells.values())
        assert set(cells) == {"fn", "ft", "mr", "flags", "sliding", "rolling"}
        v = {n: res.value(a.find("DataItem")) for n, a in cells.items()}
        np.testing.assert_array_equal(v["fn"], c["fn"])
        np.testing.assert_array_equal(v["ft"], c["ft"])
        np.testing.assert_array_equal(v["mr"], c["mr"])
        np.testing.assert_array_equal(v["flags"], c["flags"])
        np.testing.assert_array_equal(v["sliding"], c["flags"] & 1)
        np.testing.assert_array_equal(v["rolling"], (c["flags"] >> 1) & 1)
    # Something fails in a strike: the failure arrays are not all zero.
    assert table["flags"].any()


def test_companion_file_has_units(sidecar):
    xmf, _, _ = sidecar
    f = h5py.File(pathlib.Path(xmf).with_suffix(".contacts.h5"), "r")
    assert f.attrs["format"] == "rubble-xdmf-contacts"
    for name, unit in [("fn", "N"), ("ft", "N"), ("mr", "N m"), ("pairs", "1"), ("flags", "1")]:
        assert f[name].attrs["unit"] == unit
