"""Exporting a layout: map_server YAML + PGM for Nav2, and a PNG preview beside them."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

from .layout import Layout
from .preview import save_preview
from .raster import cells_argument
from .rosmap import save_map

__all__ = ["ExportedMap", "export_layout"]

MIN_PREVIEW_WIDTH = 800  # [px] small floors are drawn with several pixels per cell


@dataclass(frozen=True)
class ExportedMap:
    """The files :func:`export_layout` wrote."""

    yaml: Path
    image: Path
    preview: Path


def export_layout(
    layout: Layout,
    out_dir: str | os.PathLike[str],
    *,
    resolution: float = 0.05,
    inflation_cells: int = 5,
    inscribed_radius: float = 0.0,
    name: str | None = None,
    inflation_radius: int | None = None,
) -> ExportedMap:
    """Write ``<name>.yaml`` and ``<name>.pgm`` (a map_server map) and ``<name>_preview.png``.

    Parameters
    ----------
    layout : Layout
        What to export.
    out_dir : path
        Directory, created if missing.
    resolution : float
        [m/cell] of the map.
    inflation_cells, inscribed_radius
        Inflation [cells] and inscribed radius [m] of the costmap drawn in the preview
        (the map itself holds only obstacles). ``inflation_radius=`` is the deprecated
        name of ``inflation_cells``.
    name : str, optional
        File stem; default the layout's name.

    Examples
    --------
    >>> import tempfile
    >>> from warehouses import generate
    >>> out = export_layout(generate("open"), tempfile.mkdtemp(), resolution=0.1)
    >>> out.yaml.name, out.image.name, out.preview.name
    ('open.yaml', 'open.pgm', 'open_preview.png')
    """
    if not isinstance(layout, Layout):
        raise TypeError(f"layout must be a warehouses.Layout, got {type(layout).__name__}")
    stem = name if name is not None else layout.name
    if not stem or os.sep in stem or (os.altsep and os.altsep in stem):
        raise ValueError(f"name must be a plain file stem, got {stem!r}")
    out = Path(out_dir)
    layout.grid_shape(resolution)  # a bad or too fine resolution fails before any file
    cells = cells_argument(inflation_cells, inflation_radius)
    cm = layout.to_costmap(resolution, cells, inscribed_radius)
    out.mkdir(parents=True, exist_ok=True)
    yaml_path = out / f"{stem}.yaml"
    save_map(layout.to_occupancy(resolution), yaml_path, resolution=resolution)
    scale = max(1, math.ceil(MIN_PREVIEW_WIDTH / cm.shape[1]))
    preview = save_preview(
        layout, out / f"{stem}_preview.png", costmap=cm, show_queries=True, scale=scale
    )
    return ExportedMap(yaml_path, yaml_path.with_suffix(".pgm"), preview)
