"""Grid map of a roundabout: occupancy, lane id and legal-direction layers.

Cell (row i, column j) covers ``x in [x0 + j*c, x0 + (j+1)*c)``, ``y in [y0 + i*c, ...)``:
row 0 is the south (bottom) edge, ``origin = (x0, y0)`` its south-west corner. Everything
outside the grid counts as occupied.

Layers: ``occupancy`` (bool, True = cannot be driven on: off-road, island, obstacle),
``lane_id`` (int16, 0 = no lane, else ``RoundaboutSpec.lanes[id-1]``) and ``direction``
(float, legal heading in rad, NaN where no rule). ``direction_vectors()`` gives the same
rule as unit vectors.

Maps come from parameters (:func:`build_map`) or from a file (:func:`load_map_file`: a PNG
read with matplotlib.image.imread, dark pixels occupied, or a CSV of numbers, both with the
first row at the top/north as in a picture). A file map carries occupancy only; give it a
``spec`` to take lane and direction layers from the parametric geometry.
"""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy import ndimage

from cosim.errors import ParameterError

from .geometry import RoundaboutSpec


@dataclass
class RoadMap:
    """A rasterised roundabout (or any road) with its rule layers."""

    cell_size: float
    origin: tuple[float, float]
    occupancy: np.ndarray
    lane_id: np.ndarray
    direction: np.ndarray
    spec: RoundaboutSpec | None = None
    source: str = "params"
    _clearance: np.ndarray | None = field(default=None, repr=False)

    @property
    def shape(self) -> tuple[int, int]:
        return self.occupancy.shape

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """(xmin, xmax, ymin, ymax) of the grid, for imshow."""
        ny, nx = self.shape
        x0, y0 = self.origin
        return x0, x0 + nx * self.cell_size, y0, y0 + ny * self.cell_size

    @property
    def center(self) -> tuple[float, float] | None:
        return self.spec.center if self.spec else None

    @property
    def traffic(self) -> str | None:
        return self.spec.traffic if self.spec else None

    def cell_of(self, x, y):
        """(row, col) integer arrays of the cells containing points (may be out of range)."""
        c = self.cell_size
        col = np.floor((np.asarray(x, float) - self.origin[0]) / c).astype(np.int64)
        row = np.floor((np.asarray(y, float) - self.origin[1]) / c).astype(np.int64)
        return row, col

    def cell_center(self, row, col):
        c = self.cell_size
        return (self.origin[0] + (np.asarray(col) + 0.5) * c,
                self.origin[1] + (np.asarray(row) + 0.5) * c)

    def inside(self, row, col):
        ny, nx = self.shape
        return (row >= 0) & (row < ny) & (col >= 0) & (col < nx)

    def sample(self, layer: np.ndarray, x, y, outside):
        """Values of a layer at points; ``outside`` off the grid."""
        row, col = self.cell_of(x, y)
        ok = self.inside(row, col)
        out = np.full(np.shape(row), outside, dtype=np.result_type(layer.dtype, type(outside)))
        out[ok] = layer[row[ok], col[ok]]
        return out

    def clearance_map(self) -> np.ndarray:
        """Metres from each cell centre to the nearest occupied cell's edge, (EDT - 0.5)*c;
        negative on occupied cells. The grid's outside counts as occupied."""
        if self._clearance is None:
            padded = np.pad(~self.occupancy, 1, constant_values=False)
            edt = ndimage.distance_transform_edt(padded)[1:-1, 1:-1]
            self._clearance = (edt - 0.5) * self.cell_size
        return self._clearance

    def blocked(self, clearance: float) -> np.ndarray:
        """Configuration-space obstacle mask: cells closer than ``clearance`` to an occupied one."""
        return self.clearance_map() < clearance - 1e-9

    def direction_vectors(self) -> np.ndarray:
        """Legal direction as unit vectors, shape (ny, nx, 2); NaN where no rule."""
        return np.stack([np.cos(self.direction), np.sin(self.direction)], axis=-1)

    def lane_at(self, x: float, y: float) -> int:
        return int(self.sample(self.lane_id, x, y, 0))

    def save_csv(self, path) -> None:
        """Occupancy as 0/1 CSV, first row = north edge (as :func:`load_map_file` reads it)."""
        np.savetxt(path, self.occupancy[::-1].astype(int), fmt="%d", delimiter=",")


def _check_cell_size(cell_size) -> float:
    if not (isinstance(cell_size, (int, float)) and math.isfinite(cell_size) and cell_size > 0):
        raise ParameterError(f"cell_size must be a positive number of metres, got {cell_size!r}",
                             "cell_size", hint="e.g. 0.05")
    return float(cell_size)


def _grid_for(spec: RoundaboutSpec, cell_size: float):
    xmin, xmax, ymin, ymax = spec.bounds()
    nx, ny = math.ceil((xmax - xmin) / cell_size), math.ceil((ymax - ymin) / cell_size)
    if nx * ny > 40_000_000:
        raise ParameterError(f"grid of {nx} x {ny} cells is too large", "cell_size",
                             hint="use a larger cell_size")
    return (xmin, ymin), nx, ny


def _rule_layers(spec: RoundaboutSpec, origin, shape, cell_size):
    ny, nx = shape
    xs = origin[0] + (np.arange(nx) + 0.5) * cell_size
    ys = origin[1] + (np.arange(ny) + 0.5) * cell_size
    gx, gy = np.meshgrid(xs, ys)
    return spec.classify(gx, gy)


def build_map(spec: RoundaboutSpec | None = None, cell_size: float = 0.05, **params) -> RoadMap:
    """Rasterise a roundabout given as a spec or as RoundaboutSpec keyword parameters."""
    cell_size = _check_cell_size(cell_size)
    spec = spec if spec is not None else RoundaboutSpec(**params)
    origin, nx, ny = _grid_for(spec, cell_size)
    road, lane, heading = _rule_layers(spec, origin, (ny, nx), cell_size)
    return RoadMap(cell_size, origin, ~road, lane, heading, spec, "params")


def _read_csv_grid(path: Path) -> np.ndarray:
    try:
        with path.open(newline="") as fh:
            rows = [r for r in csv.reader(fh) if r and any(t.strip() for t in r)]
        values = [[float(t) for t in r] for r in rows]
    except (OSError, UnicodeDecodeError) as exc:
        raise ParameterError(f"cannot read map file {path}: {exc}", "map_file") from None
    except ValueError as exc:
        raise ParameterError(f"map file {path} is not a grid of numbers ({exc})", "map_file",
                             hint="one row of comma-separated cell values per line") from None
    widths = {len(r) for r in values}
    if not values or len(widths) != 1 or len(values) < 2 or widths.pop() < 2:
        raise ParameterError(f"map file {path} is not a grid: rows of unequal length or fewer "
                             "than 2 rows/columns", "map_file",
                             hint="every line must hold the same number of values")
    return np.asarray(values, float)


def _read_image_grid(path: Path) -> np.ndarray:
    import matplotlib.image as mpimg

    try:
        img = np.asarray(mpimg.imread(path), float)
    except Exception as exc:  # matplotlib/PIL raise many kinds
        raise ParameterError(f"map file {path} is not a readable image: {exc}",
                             "map_file") from None
    if img.ndim == 3:
        img = img[..., :3].mean(axis=2)
    if img.ndim != 2 or min(img.shape) < 2:
        raise ParameterError(f"map image {path} is not a 2-D grid (shape {img.shape})", "map_file")
    if img.max() > 1.0:
        img = img / 255.0
    return 1.0 - img  # dark = occupied


def resolve_map_path(path) -> Path:
    """Absolute as given; relative from the folder of the YAML file the value is written in
    (a diagram's string values carry it as ``base_dir``), else from the current directory."""
    p = Path(path).expanduser()
    base = getattr(path, "base_dir", None)
    return p if p.is_absolute() or base is None else Path(base) / p


def load_map_file(path, cell_size: float = 0.05, origin=None, threshold: float = 0.5,
                  spec: RoundaboutSpec | None = None) -> RoadMap:
    """Occupancy from a PNG (dark pixels occupied) or CSV (value >= threshold or < 0
    occupied; use threshold=50 for 0-100 grids). First row = north edge. With ``spec``,
    lane and direction layers are computed from its geometry at the cell centres.
    ``origin`` (south-west corner, m) defaults to the spec's map corner, else (0, 0)."""
    cell_size = _check_cell_size(cell_size)
    written = path
    path = resolve_map_path(path)
    if not path.is_file():
        raise ParameterError(f"map file {str(written)!r} not found (resolved to {path})",
                             "map_file", hint="a relative path is read from the folder of "
                             "the YAML file that names it")
    if path.suffix.lower() == ".csv":
        grid = _read_csv_grid(path)
        occ = (grid >= threshold) | (grid < 0)
    else:
        occ = _read_image_grid(path) >= 0.5
    occ = occ[::-1].copy()
    if origin is None:
        origin = _grid_for(spec, cell_size)[0] if spec is not None else (0.0, 0.0)
    if spec is not None:
        _, lane, heading = _rule_layers(spec, origin, occ.shape, cell_size)
    else:
        lane, heading = np.zeros(occ.shape, np.int16), np.full(occ.shape, np.nan)
    origin = (float(origin[0]), float(origin[1]))
    return RoadMap(cell_size, origin, occ, lane, heading, spec, str(path))
