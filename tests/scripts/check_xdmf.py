#!/usr/bin/python3
"""check_xdmf.py RUN.xmf — checks the ParaView sidecar of a run file (schema::XdmfWriter).

Well-formed XML (xml.etree); one temporal collection; one Uniform grid per row of /frames/time,
in order, with <Time> equal to that row; Polyvertex topology of N = len(/particles/species)
elements; XYZ geometry and a `velocity` vector attribute as hyperslab k of /frames/position and
/frames/velocity; `species` and `radius` scalar node attributes from /particles. Every HDF
DataItem names the .h5 next to the .xmf and a dataset that exists there with the stated
dimensions. Exit 0 with one "check_xdmf: OK" line, else 1 with the first failure.
"""
import os
import sys
import xml.etree.ElementTree as ET

import h5py


def fail(msg):
    print(f"check_xdmf: FAIL: {msg}")
    sys.exit(1)


def dims(item):
    return tuple(int(v) for v in item.get("Dimensions").split())


def hdf_item(item, h5, h5_name):
    """Checks an HDF DataItem and returns its dataset."""
    if item.get("Format") != "HDF":
        fail(f"DataItem format {item.get('Format')}, expected HDF")
    file_name, _, dataset = item.text.strip().partition(":")
    if file_name != h5_name:
        fail(f"DataItem names file {file_name!r}, expected {h5_name!r}")
    if dataset not in h5:
        fail(f"DataItem names {dataset}, absent from {h5_name}")
    if tuple(h5[dataset].shape) != dims(item):
        fail(f"{dataset}: Dimensions {dims(item)}, dataset shape {h5[dataset].shape}")
    return h5[dataset]


def check_slab(item, h5, h5_name, k, n, dataset):
    if item.get("ItemType") != "HyperSlab" or dims(item) != (n, 3):
        fail(f"frame {k}: {dataset} is not an N x 3 hyperslab")
    select, source = list(item)
    values = [int(v) for v in select.text.split()]
    if dims(select) != (3, 3) or values != [k, 0, 0, 1, 1, 1, 1, n, 3]:
        fail(f"frame {k}: hyperslab of {dataset} is {values}")
    if hdf_item(source, h5, h5_name).name != dataset:
        fail(f"frame {k}: hyperslab reads {source.text}, expected {dataset}")


def main():
    xmf = sys.argv[1]
    root = ET.parse(xmf).getroot()  # raises on malformed XML
    h5_name = os.path.splitext(os.path.basename(xmf))[0] + ".h5"
    with h5py.File(os.path.join(os.path.dirname(xmf), h5_name), "r") as h5:
        times = h5["/frames/time"][()]
        n = len(h5["/particles/species"])
        collections = root.findall("./Domain/Grid")
        if len(collections) != 1 or collections[0].get("CollectionType") != "Temporal":
            fail("expected one temporal collection under Domain")
        grids = collections[0].findall("./Grid")
        if len(grids) != len(times):
            fail(f"{len(grids)} grids for {len(times)} frames")
        for k, grid in enumerate(grids):
            if float(grid.find("Time").get("Value")) != times[k]:
                fail(f"frame {k}: Time {grid.find('Time').get('Value')} != {times[k]!r}")
            topo = grid.find("Topology")
            if topo.get("TopologyType") != "Polyvertex" or int(topo.get("NumberOfElements")) != n:
                fail(f"frame {k}: topology {topo.attrib}")
            geometry = grid.find("Geometry")
            if geometry.get("GeometryType") != "XYZ":
                fail(f"frame {k}: geometry type {geometry.get('GeometryType')}")
            check_slab(geometry.find("DataItem"), h5, h5_name, k, n, "/frames/position")
            attributes = {a.get("Name"): a for a in grid.findall("Attribute")}
            if set(attributes) != {"species", "radius", "velocity"}:
                fail(f"frame {k}: attributes {sorted(attributes)}")
            for name in ("species", "radius"):
                a = attributes[name]
                if a.get("Center") != "Node" or a.get("AttributeType") != "Scalar":
                    fail(f"frame {k}: attribute {name} {a.attrib}")
                if hdf_item(a.find("DataItem"), h5, h5_name).name != f"/particles/{name}":
                    fail(f"frame {k}: attribute {name} reads the wrong dataset")
            velocity = attributes["velocity"]
            if velocity.get("AttributeType") != "Vector":
                fail(f"frame {k}: velocity is not a vector")
            check_slab(velocity.find("DataItem"), h5, h5_name, k, n, "/frames/velocity")
    print(f"check_xdmf: OK: {len(grids)} frames of {n} particles")


if __name__ == "__main__":
    main()
