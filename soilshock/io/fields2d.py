"""2D fields to HDF5, with an XDMF file that opens them in ParaView.

``write_fields2d(sim, "out/fields.h5")`` writes the nodes and the cell
fields of a :class:`~soilshock.solver.Simulation2D` (SI units, as
attributes) and ``out/fields.xmf`` beside it: an XDMF 3 description of the
structured grid (``2DSMesh``, the nodes as X_Y geometry) whose attributes
point into the HDF5 file. Void cells hold NaN. The XDMF file is XML written
here, no library needed; h5py writes the data.
"""

from __future__ import annotations

from pathlib import Path
from xml.sax.saxutils import quoteattr

import h5py
import numpy as np

from ..solver import godunov2d as G2

FORMAT = "soilshock-fields2d"

#: cell fields: name -> (unit, description)
FIELDS = {
    "density": ("kg/m^3", "density rho"),
    "pressure": ("Pa", "pressure p"),
    "velocity_x": ("m/s", "velocity along x (the axis in the axisymmetric problem)"),
    "velocity_y": ("m/s", "velocity along y (the radius in the axisymmetric problem)"),
    "sigma_xx": ("Pa", "stress sigma_xx = s_xx - p (tension positive)"),
    "sigma_yy": ("Pa", "stress sigma_yy"),
    "sigma_xy": ("Pa", "shear stress sigma_xy"),
    "sigma_tt": ("Pa", "hoop (axisymmetric) or out-of-plane (planar) stress"),
    "max_density": ("kg/m^3", "compaction memory rho*, the largest density reached"),
    "material": ("", "material index into the attribute 'materials' (-1: void)"),
}


def cell_fields(sim) -> dict[str, np.ndarray]:
    """The cell fields of FIELDS (void cells NaN, material -1)."""
    W, p = sim.W, sim.aux[:, :, G2.AUX_P]
    void = sim.mid < 0
    f = {
        "density": W[:, :, G2.RHO], "pressure": p,
        "velocity_x": W[:, :, G2.UX], "velocity_y": W[:, :, G2.UY],
        "sigma_xx": W[:, :, G2.SXX] - p, "sigma_yy": W[:, :, G2.SYY] - p, "sigma_xy": W[:, :, G2.SXY],
        "sigma_tt": W[:, :, G2.STT] - p, "max_density": W[:, :, G2.RHO_STAR],
    }
    out = {k: np.where(void, np.nan, v) for k, v in f.items()}
    out["material"] = sim.mid.astype(np.int32)
    return out


def write_fields2d(sim, path: str | Path, attrs: dict | None = None) -> tuple[Path, Path]:
    """Write ``path`` (HDF5) and ``path`` with suffix .xmf; returns both paths."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fields = cell_fields(sim)
    nx, ny = sim.shape
    # written under temporary names and renamed when whole: a run killed while writing leaves no
    # half-written fields file (the temporaries go at the next start)
    tmp_h5 = path.with_name(f".{path.name}.tmp")
    try:
        _write_h5(sim, tmp_h5, fields, attrs)
        xmf = path.with_suffix(".xmf")
        tmp_xmf = xmf.with_name(f".{xmf.name}.tmp")
        _write_xmf(sim, tmp_xmf, path.name, fields)
        tmp_h5.replace(path)
        tmp_xmf.replace(xmf)
    finally:
        for t in (tmp_h5, path.with_name(f".{path.with_suffix('.xmf').name}.tmp")):
            if t.exists():
                t.unlink()
    return path, xmf


def _write_h5(sim, path: Path, fields: dict, attrs: dict | None) -> None:
    with h5py.File(path, "w") as h:
        h.attrs["format"] = FORMAT
        h.attrs["geometry"] = sim.geometry
        h.attrs["time"] = float(sim.t)
        h.attrs["time_unit"] = "s"
        h.attrs["step"] = int(sim.step)
        h.attrs["materials"] = [m.name for m in sim.materials]
        for k, v in (attrs or {}).items():
            h.attrs[k] = v
        for name, arr in (("x", sim.X), ("y", sim.Y)):
            d = h.create_dataset(f"nodes/{name}", data=np.ascontiguousarray(arr))
            d.attrs["unit"] = "m"
        for name, arr in fields.items():
            d = h.create_dataset(f"cells/{name}", data=np.ascontiguousarray(arr))
            d.attrs["unit"], d.attrs["description"] = FIELDS[name]


def _write_xmf(sim, xmf: Path, h5: str, fields: dict) -> None:
    nx, ny = sim.shape

    def item(dataset: str, dims: str, arr: np.ndarray) -> str:
        number = "Int" if arr.dtype.kind == "i" else "Float"
        return (f'<DataItem Dimensions="{dims}" NumberType="{number}" Precision="{arr.dtype.itemsize}" '
                f'Format="HDF">{h5}:/{dataset}</DataItem>')

    nodes, cells = f"{nx + 1} {ny + 1}", f"{nx} {ny}"
    attrs_xml = "\n".join(
        f'      <Attribute Name={quoteattr(name)} AttributeType="Scalar" Center="Cell">\n'
        f'        {item("cells/" + name, cells, arr)}\n      </Attribute>'
        for name, arr in fields.items())
    xmf.write_text(f"""<?xml version="1.0" ?>
<Xdmf Version="3.0">
  <Domain>
    <Grid Name="soilshock" GridType="Uniform">
      <Time Value="{float(sim.t)!r}"/>
      <Topology TopologyType="2DSMesh" Dimensions="{nodes}"/>
      <Geometry GeometryType="X_Y">
        {item("nodes/x", nodes, sim.X)}
        {item("nodes/y", nodes, sim.Y)}
      </Geometry>
{attrs_xml}
    </Grid>
  </Domain>
</Xdmf>
""")
