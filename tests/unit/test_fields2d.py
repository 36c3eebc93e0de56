"""2D field files: HDF5 with units, and an XDMF description whose every reference resolves."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import h5py
import numpy as np

from soilshock.io.fields2d import FIELDS, write_fields2d
from soilshock.materials import preset
from soilshock.riemann import SideState
from soilshock.solver import Region2D, Simulation2D


def test_fields_and_their_xdmf_agree(tmp_path):
    m = preset("table1")
    sim = Simulation2D("axisymmetric", m, (0.0, 0.5, 6), (0.0, 0.2, 4),
                       [Region2D(-1, 0.25, -1, 1, SideState.from_stress(m, 1100.0, -1e7)),
                        Region2D(0.25, 0.4, -1, 1, SideState(1000.0)), Region2D(0.4, 1, -1, 1, None, void=True)],
                       predictor="linearized", motion="surfaces")
    sim.run(2e-5)
    h5, xmf = write_fields2d(sim, tmp_path / "out" / "fields.h5", attrs={"note": "test"})
    root = ET.parse(xmf).getroot()
    grid = root.find("Domain/Grid")
    assert grid.find("Topology").get("TopologyType") == "2DSMesh"
    assert grid.find("Topology").get("Dimensions") == "7 5"
    names = [a.get("Name") for a in grid.findall("Attribute")]
    assert names == list(FIELDS)
    with h5py.File(h5) as f:
        assert f.attrs["geometry"] == "axisymmetric" and f.attrs["note"] == "test"
        assert f.attrs["time"] == sim.t
        for di in root.iter("DataItem"):
            file, dataset = di.text.split(":")
            assert file == "fields.h5"
            assert list(f[dataset].shape) == [int(v) for v in di.get("Dimensions").split()]
        assert np.array_equal(f["nodes/x"][...], sim.X)
        rho = f["cells/density"][...]
        assert f["cells/density"].attrs["unit"] == "kg/m^3"
        assert np.all(np.isnan(rho[sim.mid < 0])) and np.all(rho[sim.mid >= 0] > 900.0)
        assert np.array_equal(f["cells/material"][...], sim.mid)
        assert np.allclose(f["cells/sigma_xx"][...][sim.mid >= 0],
                           (sim.W[:, :, 3] - sim.aux[:, :, 0])[sim.mid >= 0])
