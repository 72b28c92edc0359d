"""ROS map_server maps (Nav2's format: a YAML file and a PGM or PNG image) in and out.

Loading follows Nav2's ``nav2_map_server/src/map_io.cpp``:

- ``image`` is a path relative to the YAML file (or absolute);
- ``resolution`` [m/pixel] and ``origin`` [x, y, yaw] (the pose of the lower-left pixel)
  are read; the image's first row is the top of the map, so rows are flipped;
- a pixel's shade is the mean of its colour channels over 255 (in ``trinary`` mode an
  alpha channel is averaged in too); ``occ = shade`` if ``negate`` else ``1 - shade``;
- ``trinary`` (default): ``occ > occupied_thresh`` is occupied (100),
  ``occ < free_thresh`` free (0), else unknown (-1); ``scale``: a transparent pixel is
  unknown, then as trinary but the values between map linearly to 0..100; ``raw``: the
  value is ``round(255 * shade)``, and above 100 unknown.

A :class:`RosMap` keeps those OccupancyGrid values and the two masks derived from them:
``occupancy`` (value 100, Nav2's static layer default ``lethal_cost_threshold``) and
``unknown`` (-1). Moving AI ``.map`` grids load into the same type.
"""

from __future__ import annotations

import codecs
import errno
import math
import os
import re
import reprlib
import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import yaml
from numpy.typing import ArrayLike, NDArray

from planners.files import write_temp
from planners.validation import number

from ._map_images import MapImageError, read_image

if TYPE_CHECKING:
    import planners

    from .layout import Layout

__all__ = ["MODES", "MapFormatError", "RosMap", "load_map", "load_movingai", "save_map"]

MODES = ("trinary", "scale", "raw")
"""The map_server image modes."""

OCCUPIED, FREE_VALUE, UNKNOWN_VALUE = 100, 0, -1  # nav_msgs/OccupancyGrid values

# What save_map writes (map_saver's trinary pixels and thresholds that keep 205 unknown).
SAVE_OCCUPIED_THRESH = 0.65
SAVE_FREE_THRESH = 0.196
PIXEL_OCCUPIED, PIXEL_FREE, PIXEL_UNKNOWN = 0, 254, 205


class MapFormatError(ValueError):
    """A map file is malformed; the message names the file and what is wrong."""


@dataclass(frozen=True, eq=False)
class RosMap:
    """An occupancy map in the world: what map_server loads, in the grid convention of
    :mod:`planners.coords` (row 0 at the bottom, row index growing with y).

    Parameters
    ----------
    occupancy : ndarray of bool, shape (rows, cols)
        True on occupied cells.
    unknown : ndarray of bool, shape (rows, cols)
        True on unknown cells (never on occupied ones).
    resolution : float
        Cell size [m/cell].
    origin : tuple of float
        ``(x, y, yaw)``: pose [m, m, rad] of the lower-left cell's outer corner. Yaw is
        kept for saving; like most of Nav2, :meth:`to_costmap` ignores it.
    values : ndarray of int8, optional
        The OccupancyGrid values (-1 unknown, 0..100), as map_server publishes them.
        Derived from the masks (0, 100, -1) when not given.

    Examples
    --------
    >>> import numpy as np
    >>> m = RosMap(np.eye(3, dtype=bool), np.zeros((3, 3), bool), 0.05, (0.0, 0.0, 0.0))
    >>> m.shape, m.values[0].tolist()
    ((3, 3), [100, 0, 0])
    """

    occupancy: NDArray[np.bool_]
    unknown: NDArray[np.bool_]
    resolution: float
    origin: tuple[float, float, float] = (0.0, 0.0, 0.0)
    values: NDArray[np.int8] | None = None

    def __post_init__(self) -> None:
        occ = np.asarray(self.occupancy)
        unk = np.asarray(self.unknown)
        if occ.ndim != 2 or occ.size == 0 or occ.dtype != np.bool_:
            raise ValueError(
                f"occupancy must be a non-empty 2-D bool array, got {occ.dtype} {occ.shape}"
            )
        if unk.shape != occ.shape or unk.dtype != np.bool_:
            raise ValueError(
                f"unknown must be a bool array of shape {occ.shape}, got {unk.dtype} {unk.shape}"
            )
        res = float(self.resolution)
        if not math.isfinite(res) or res <= 0:
            raise ValueError(f"resolution must be finite and > 0 m/cell, got {self.resolution!r}")
        try:
            ox, oy, yaw = (float(v) for v in self.origin)
        except (TypeError, ValueError):
            raise ValueError(f"origin must be (x, y, yaw), got {self.origin!r}") from None
        if not all(math.isfinite(v) for v in (ox, oy, yaw)):
            raise ValueError(f"origin must be finite, got {self.origin!r}")
        occ = occ.copy()
        unk = unk & ~occ
        if self.values is None:
            vals = np.zeros(occ.shape, dtype=np.int8)
            vals[occ] = OCCUPIED
            vals[unk] = UNKNOWN_VALUE
        else:
            vals = np.array(self.values, dtype=np.int8, copy=True)
            if vals.shape != occ.shape:
                raise ValueError(f"values must have shape {occ.shape}, got {vals.shape}")
        for a in (occ, unk, vals):
            a.flags.writeable = False
        object.__setattr__(self, "occupancy", occ)
        object.__setattr__(self, "unknown", unk)
        object.__setattr__(self, "values", vals)
        object.__setattr__(self, "resolution", res)
        object.__setattr__(self, "origin", (ox, oy, yaw))

    @classmethod
    def _of_values(cls, values: NDArray[np.int8], resolution: float,
                   origin: tuple[float, float, float]) -> RosMap:
        """A map owning ``values`` (int8, not copied) and the masks derived from them:
        the loader's path, one byte per pixel per array and no temporaries."""
        values = np.ascontiguousarray(values, dtype=np.int8)
        m = cls(np.zeros((1, 1), bool), np.zeros((1, 1), bool), resolution, origin)
        occ = values >= OCCUPIED
        unk = values == UNKNOWN_VALUE
        for a in (occ, unk, values):
            a.flags.writeable = False
        object.__setattr__(m, "occupancy", occ)
        object.__setattr__(m, "unknown", unk)
        object.__setattr__(m, "values", values)
        return m

    def __reduce__(self) -> tuple:
        # Rebuild through __init__ so an unpickled map is read-only again.
        return (
            type(self),
            (np.array(self.occupancy), np.array(self.unknown), self.resolution, self.origin,
             np.array(self.values)),
        )

    @property
    def shape(self) -> tuple[int, int]:
        """``(rows, cols)``."""
        return self.occupancy.shape  # type: ignore[return-value]

    @property
    def free(self) -> NDArray[np.bool_]:
        """True on cells that are neither occupied nor unknown."""
        return ~(self.occupancy | self.unknown)

    def to_costmap(
        self, inflation_cells: int = 5, inscribed_radius: float = 0.0, *,
        inflation: planners.ThesisInflation | planners.Nav2Inflation | None = None,
        inflation_radius: int | None = None,
    ) -> planners.Costmap:
        """The costmap under the thesis's inflation; unknown cells get 255.

        Cell for cell ``planners.Costmap.from_occupancy(occupancy, unknown=unknown,
        inflation=planners.ThesisInflation(inflation_cells, inscribed_radius))``.

        Parameters
        ----------
        inflation_cells : int
            [cells], as :class:`planners.ThesisInflation`'s ``radius``.
        inscribed_radius : float
            [m], cells this close to an obstacle get 253.
        inflation : planners.ThesisInflation or planners.Nav2Inflation, optional
            The inflation itself, instead of ``inflation_cells`` and ``inscribed_radius``.
        inflation_radius : int, optional
            Deprecated name of ``inflation_cells``.
        """
        import planners

        from .raster import cells_argument

        if inflation is None:
            inflation = planners.ThesisInflation(
                radius=cells_argument(inflation_cells, inflation_radius),
                inscribed_radius=inscribed_radius,
            )
        return planners.Costmap.from_occupancy(
            self.occupancy, resolution=self.resolution, origin=self.origin[:2],
            inflation=inflation, unknown=self.unknown,
        )


# -- loading ----------------------------------------------------------------------------

#: The largest map YAML read [bytes]; map_server's are a few hundred bytes.
MAX_YAML_BYTES = 1 << 20

_REPR = reprlib.Repr()
_REPR.maxlevel, _REPR.maxlist, _REPR.maxtuple, _REPR.maxdict = 2, 4, 4, 4
_REPR.maxstring, _REPR.maxother, _REPR.maxlong = 40, 40, 40


def _short(value: Any) -> str:
    """A short ``repr`` of a value from a map file (bounded work and length)."""
    return _REPR.repr(value)


class _MapLoader(yaml.SafeLoader):
    """PyYAML's safe loader without aliases (no alias bombs), with YAML 1.2's floats
    (``5e-2``, ``1e-05``: yaml-cpp, hence map_server, reads them; YAML 1.1 wants a dot)."""

    def compose_node(self, parent: Any, index: Any) -> Any:
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            raise yaml.composer.ComposerError(
                None, None,
                f"aliases (*{_short(event.anchor)[1:-1]}) are not allowed in a map YAML",
                event.start_mark)
        return super().compose_node(parent, index)


_MapLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."),
)

_NUMBER_TEXT = re.compile(r"^\s*[-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][-+]?[0-9]+)?\s*$")


def _number(path: Path, doc: dict[str, Any], key: str) -> float:
    v = doc[key]
    if isinstance(v, str) and len(v) < 64 and _NUMBER_TEXT.match(v):
        v = float(v)  # yaml-cpp's as<double>() reads a quoted number too
    return number(f"{path}: '{key}'", v, error=MapFormatError, show=_short)


def _decode(path: Path, raw: bytes) -> str:
    """The YAML's text: UTF-8, or UTF-16/32 with a byte-order mark (as YAML allows)."""
    codec = "utf-8"
    for bom, name in ((codecs.BOM_UTF32_LE, "utf-32"), (codecs.BOM_UTF32_BE, "utf-32"),
                      (codecs.BOM_UTF8, "utf-8-sig"), (codecs.BOM_UTF16_LE, "utf-16"),
                      (codecs.BOM_UTF16_BE, "utf-16")):
        if raw.startswith(bom):
            codec = name
            break
    try:
        return raw.decode(codec)
    except UnicodeDecodeError as e:
        raise MapFormatError(
            f"{path}: the map YAML is not valid {codec.upper().replace('-SIG', '')} text "
            f"(byte {_short(raw[e.start:e.start + 1])} at offset {e.start})"
        ) from None


def _read_yaml(path: Path) -> dict[str, Any]:
    try:
        with open(path, "rb") as fh:
            raw = fh.read(MAX_YAML_BYTES + 1)
    except OSError as e:
        raise MapFormatError(f"{path}: cannot read the map YAML ({e.strerror or e})") from e
    if len(raw) > MAX_YAML_BYTES:
        raise MapFormatError(
            f"{path}: the map YAML is larger than the limit of {MAX_YAML_BYTES:,} bytes"
        )
    text = _decode(path, raw)
    try:
        doc = yaml.load(text, Loader=_MapLoader)  # a safe loader without aliases
    except yaml.YAMLError as e:
        raise MapFormatError(f"{path}: malformed YAML: {' '.join(str(e).split())[:300]}"
                             ) from None
    except (ValueError, OverflowError, RecursionError) as e:  # a float/int/date constructor
        raise MapFormatError(f"{path}: malformed YAML value ({str(e)[:200]})") from None
    if not isinstance(doc, dict):
        raise MapFormatError(
            f"{path}: the map YAML must be a mapping of keys, got {type(doc).__name__}"
        )
    missing = [k for k in ("image", "resolution", "origin", "negate", "occupied_thresh",
                           "free_thresh") if k not in doc]
    if missing:
        raise MapFormatError(f"{path}: missing key(s) {', '.join(missing)}")
    return doc


def _occupancy_values(shade: NDArray[np.float64], transparent: NDArray[np.bool_] | None,
                      mode: str, negate: bool, occ_th: float, free_th: float
                      ) -> NDArray[np.int8]:
    """map_io's OccupancyGrid value of each shade (a lookup table or a whole image)."""
    occ = shade if negate else 1.0 - shade
    if mode == "raw":
        v = np.floor(shade * 255.0 + 0.5)
        values = np.where(v <= OCCUPIED, v, UNKNOWN_VALUE)
    else:
        values = np.where(
            occ > occ_th, OCCUPIED, np.where(occ < free_th, FREE_VALUE, UNKNOWN_VALUE)
        )
        if mode == "scale":
            between = np.rint((occ - free_th) / (occ_th - free_th) * 100.0)
            values = np.where((occ <= occ_th) & (occ >= free_th), between, values)
            if transparent is not None:
                values = np.where(transparent, UNKNOWN_VALUE, values)
    return values.astype(np.int8)


def load_map(path_to_yaml: str | os.PathLike[str]) -> RosMap:
    """Load a ROS map_server map (YAML + PGM/PNG) as map_server does.

    Parameters
    ----------
    path_to_yaml : path
        The map's YAML file; its ``image`` is relative to it.

    Returns
    -------
    RosMap
        Rows flipped so that row 0 is the bottom of the picture (``origin``'s row).

    Raises
    ------
    MapFormatError
        Malformed YAML or a missing key; a missing, corrupt or wrongly sized image;
        thresholds outside [0, 1] or ``free_thresh >= occupied_thresh``; an unknown mode.

    Examples
    --------
    >>> import tempfile, os, numpy as np
    >>> p = os.path.join(tempfile.mkdtemp(), "m.yaml")
    >>> occ = np.zeros((4, 6), bool); occ[0, :] = True
    >>> save_map(occ, p, resolution=0.1)
    >>> m = load_map(p)
    >>> m.shape, m.resolution, bool((m.occupancy == occ).all())
    ((4, 6), 0.1, True)
    """
    path = Path(path_to_yaml)
    doc = _read_yaml(path)
    image = doc["image"]
    if not isinstance(image, str) or not image:
        raise MapFormatError(
            f"{path}: 'image' must be a non-empty file name, got {_short(image)}")
    if len(image) > 4096 or "\0" in image:
        raise MapFormatError(
            f"{path}: 'image' must be a file name, got {_short(image)} ({len(image)} characters)")
    image_path = Path(image) if os.path.isabs(image) else path.parent / image
    res = _number(path, doc, "resolution")
    if res <= 0:
        raise MapFormatError(f"{path}: 'resolution' must be > 0 m/pixel, got {res}")
    origin = doc["origin"]
    if not isinstance(origin, (list, tuple)) or len(origin) != 3:
        raise MapFormatError(f"{path}: 'origin' must be [x, y, yaw], got {_short(origin)}")
    try:
        ox, oy, yaw = (_number(path, {"origin": v}, "origin") for v in origin)
    except MapFormatError:
        raise MapFormatError(
            f"{path}: 'origin' must be 3 finite numbers, got {_short(origin)}") from None
    occ_th = _number(path, doc, "occupied_thresh")
    free_th = _number(path, doc, "free_thresh")
    for key, v in (("occupied_thresh", occ_th), ("free_thresh", free_th)):
        if not 0.0 <= v <= 1.0:
            raise MapFormatError(f"{path}: '{key}' must lie in [0, 1], got {v}")
    if not free_th < occ_th:
        raise MapFormatError(
            f"{path}: free_thresh ({free_th}) must be below occupied_thresh ({occ_th})"
        )
    negate_raw = doc["negate"]
    if isinstance(negate_raw, bool):
        negate = negate_raw
    elif isinstance(negate_raw, int):
        negate = negate_raw != 0
    else:
        raise MapFormatError(
            f"{path}: 'negate' must be 0, 1, true or false, got {_short(negate_raw)}")
    mode = doc.get("mode", "trinary")
    if not isinstance(mode, str) or mode not in MODES:
        raise MapFormatError(
            f"{path}: unknown mode {_short(mode)}; map_server knows {', '.join(MODES)}")

    try:
        px = read_image(image_path, mode)
    except MapImageError as e:
        raise MapFormatError(str(e)) from e
    keys = px.keys[::-1]  # row 0 at the bottom (a view)
    transparent = None if px.transparent is None else px.transparent[::-1]
    if keys.dtype.kind == "f":
        values = _occupancy_values(keys / px.divisor, transparent, mode, negate, occ_th,
                                   free_th)
    else:
        # One value per possible key, then one byte per pixel: no float image.
        lut = _occupancy_values(np.arange(int(keys.max(initial=0)) + 1) / px.divisor, None,
                                mode, negate, occ_th, free_th)
        values = lut[keys]
        if mode == "scale" and transparent is not None:
            values[transparent] = UNKNOWN_VALUE
    del px, keys, transparent
    return RosMap._of_values(values, res, (ox, oy, yaw))


def load_movingai(
    path: str | os.PathLike[str],
    *,
    resolution: float = 1.0,
    origin: tuple[float, float, float] = (0.0, 0.0, 0.0),
) -> RosMap:
    """Load a Moving AI ``.map`` grid (through :func:`warehouses.read_movingai_map`).

    Moving AI's row 0 is the top of the picture; here, as for every map, row 0 is the
    bottom. A scenario's cell ``(row, col)`` (from :func:`planners.movingai.read_scenarios`)
    is cell ``(rows - 1 - row, col)`` of this map.

    Parameters
    ----------
    path : path
        The ``.map`` file.
    resolution : float
        Cell size [m/cell] to give the grid (Moving AI grids have none; default 1).
    origin : tuple of float
        ``(x, y, yaw)`` of the lower-left corner.

    Raises
    ------
    MapFormatError
        The file is malformed (the message is the reader's, naming file and line).

    Examples
    --------
    >>> import tempfile, os
    >>> p = os.path.join(tempfile.mkdtemp(), "t.map")
    >>> _ = open(p, "w").write("type octile\\nheight 2\\nwidth 3\\nmap\\n.@.\\n...\\n")
    >>> load_movingai(p).occupancy.astype(int).tolist()  # bottom row first
    [[0, 0, 0], [0, 1, 0]]
    """
    from .movingai import MovingAIFormatError, read_movingai_map

    try:
        grid = read_movingai_map(path)
    except MovingAIFormatError as e:
        raise MapFormatError(str(e)) from e
    return RosMap(np.flipud(grid), np.zeros(grid.shape, bool), resolution, origin)


# -- saving ----------------------------------------------------------------------------


def _as_rosmap(
    source: ArrayLike | planners.Costmap | RosMap | Layout,
    resolution: float | None,
    origin: tuple[float, ...] | None,
) -> RosMap:
    import planners

    from .layout import Layout

    def org(default: tuple[float, ...]) -> tuple[float, float, float]:
        o = tuple(origin) if origin is not None else default
        if len(o) == 2:
            o = (*o, 0.0)
        return o  # type: ignore[return-value]

    if isinstance(source, RosMap):
        if resolution is not None or origin is not None:
            return RosMap(source.occupancy, source.unknown,
                          resolution if resolution is not None else source.resolution,
                          org(source.origin))
        return source
    if isinstance(source, planners.Costmap):
        c = source.costs
        return RosMap(c == planners.LETHAL, c == planners.UNKNOWN,
                      resolution if resolution is not None else source.resolution,
                      org(source.origin))
    if isinstance(source, Layout):
        res = 0.05 if resolution is None else resolution
        return RosMap(source.to_occupancy(res), np.zeros(source.grid_shape(res), bool), res,
                      org((0.0, 0.0, 0.0)))
    grid = np.asarray(source)
    if grid.ndim != 2 or grid.size == 0:
        raise ValueError(f"the grid must be a non-empty 2-D array, got shape {grid.shape}")
    if grid.dtype != np.bool_:
        if not np.issubdtype(grid.dtype, np.integer) or grid.min() < 0 or grid.max() > 1:
            raise ValueError(f"the grid must be bool (True = occupied), got {grid.dtype}")
        grid = grid.astype(bool)
    return RosMap(grid, np.zeros(grid.shape, bool),
                  0.05 if resolution is None else resolution, org((0.0, 0.0, 0.0)))


def save_map(
    source: ArrayLike | planners.Costmap | RosMap | Layout,
    path_to_yaml: str | os.PathLike[str],
    *,
    resolution: float | None = None,
    origin: tuple[float, ...] | None = None,
    image_format: str = "pgm",
) -> None:
    """Save a map as map_server's YAML and a trinary image beside it.

    Parameters
    ----------
    source : bool grid, planners.Costmap, RosMap or Layout
        A bool grid (True = occupied, row 0 at the bottom); a costmap (254 = occupied,
        255 = unknown, anything else free); a map; a layout (rasterised at
        ``resolution``).
    path_to_yaml : path
        Where the YAML goes; the image is written beside it with the same stem.
    resolution : float, optional
        [m/cell]. Default: the costmap's or map's own, else 0.05.
    origin : (x, y) or (x, y, yaw), optional
        Default: the costmap's or map's own, else (0, 0, 0).
    image_format : {"pgm", "png"}
        P5 PGM (map_saver's default) or 8-bit grey PNG.

    Notes
    -----
    Pixels are 0 (occupied), 254 (free) and 205 (unknown) with ``occupied_thresh`` 0.65
    and ``free_thresh`` 0.196, so loading gives back the same grid. The image and the
    YAML are written under temporary names and then renamed (image first), so a failed
    save leaves nothing half-written.

    Examples
    --------
    >>> import tempfile, os, numpy as np
    >>> p = os.path.join(tempfile.mkdtemp(), "grid.yaml")
    >>> save_map(np.eye(3, dtype=bool), p, resolution=0.05, origin=(-1.0, 2.0))
    >>> sorted(os.listdir(os.path.dirname(p)))
    ['grid.pgm', 'grid.yaml']
    """
    if image_format not in ("pgm", "png"):
        raise ValueError(f"image_format must be 'pgm' or 'png', got {image_format!r}")
    m = _as_rosmap(source, resolution, origin)
    yaml_path = Path(path_to_yaml)
    if not yaml_path.parent.is_dir():
        raise FileNotFoundError(f"{yaml_path.parent}: no such directory")
    image_path = yaml_path.with_suffix(f".{image_format}")
    if image_path == yaml_path:
        raise ValueError(f"{yaml_path}: the YAML file must not end in .{image_format}")
    for p in (yaml_path, image_path):
        if p.is_dir():
            raise IsADirectoryError(errno.EISDIR, "is a directory, not a file", str(p))
    pix = np.full(m.shape, PIXEL_FREE, dtype=np.uint8)
    pix[m.unknown] = PIXEL_UNKNOWN
    pix[m.occupancy] = PIXEL_OCCUPIED
    pix = np.ascontiguousarray(np.flipud(pix))
    h, w = pix.shape

    def write_image(fh: Any) -> None:
        if image_format == "pgm":
            fh.write(f"P5\n# CREATOR: mlb-nav-env warehouses.save_map {m.resolution!r} m/pix\n"
                     f"{w} {h}\n255\n".encode("ascii"))
            fh.write(pix.tobytes())
        else:
            from PIL import Image

            Image.fromarray(pix, mode="L").save(fh, format="PNG")

    doc = {
        "image": image_path.name,
        "mode": "trinary",
        "resolution": float(m.resolution),
        "origin": [float(v) for v in m.origin],
        "negate": 0,
        "occupied_thresh": SAVE_OCCUPIED_THRESH,
        "free_thresh": SAVE_FREE_THRESH,
    }
    text = yaml.safe_dump(doc, sort_keys=False, default_flow_style=None).encode()
    tmp_img = write_temp(image_path, write_image)
    try:
        tmp_yaml = write_temp(yaml_path, lambda fh: fh.write(text))
    except BaseException:
        tmp_img.unlink(missing_ok=True)
        raise
    backup = _backup(image_path)
    target = image_path
    try:
        os.replace(tmp_img, image_path)
        target = yaml_path
        os.replace(tmp_yaml, yaml_path)
    except BaseException as e:
        if backup is not None:  # put the old image back beside the old YAML
            os.replace(backup, image_path)
            backup = None
        elif target == yaml_path:  # the image is ours and new: no orphan
            image_path.unlink(missing_ok=True)
        tmp_img.unlink(missing_ok=True)
        tmp_yaml.unlink(missing_ok=True)
        if isinstance(e, OSError) and e.filename is not None and e.errno is not None:
            # name the target, not the temporary file
            raise type(e)(e.errno, e.strerror, str(target)) from e
        raise
    finally:
        if backup is not None:
            backup.unlink(missing_ok=True)


def _backup(path: Path) -> Path | None:
    """A copy (hard link if possible) of an existing file under a temporary name."""
    if not path.exists():
        return None
    bak = path.with_name(f".{path.name}.{os.getpid()}.{id(path):x}.bak")
    try:
        os.link(path, bak)
    except OSError:
        shutil.copy2(path, bak)
    return bak
