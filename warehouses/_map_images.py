"""Reading map images as map_server sees them (private).

PGM (P5 binary, P2 text, 8 or 16 bit) is parsed here, with exact size checks; anything
else goes through Pillow. A pixel's shade is the mean of its colour channels over the
maximum value; in ``trinary`` mode an alpha channel is averaged in, as Nav2's map_io does.

Memory: an image is returned as integer *keys* (the sum of the channels that make the
shade, one small integer per pixel) and a divisor, ``shade = key / divisor``, so that the
caller maps keys to OccupancyGrid values through a lookup table instead of holding float
arrays per pixel. A P5 PGM then costs its file's bytes and one byte per pixel of keys.
The declared size is checked against :data:`~warehouses.raster.MAX_GRID_CELLS` before any
pixel is read.
"""

from __future__ import annotations

import re
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from .raster import MAX_GRID_CELLS


class MapImageError(ValueError):
    """The image is missing, corrupt or wrongly sized; the message names the file."""


@dataclass
class ImageKeys:
    """Pixels as ``shade = keys / divisor`` (rows as in the file: row 0 at the top).

    ``transparent`` is True where the alpha channel is below its maximum (None without
    alpha). ``keys`` is an unsigned integer array whose largest value is at most
    ``4 * 65535``, or float64 for floating-point images.
    """

    keys: NDArray
    divisor: float
    transparent: NDArray[np.bool_] | None = None


def _check_size(path: Path, w: int, h: int) -> None:
    if w < 1 or h < 1:
        raise MapImageError(f"{path}: the image is empty ({w} x {h})")
    if w * h > MAX_GRID_CELLS:
        raise MapImageError(
            f"{path}: the image declares {w} x {h} = {w * h:,} pixels, above the limit of "
            f"{MAX_GRID_CELLS:,}"
        )


_P2_DATA = re.compile(rb"[^0-9 \t\r\n\v\f]")
_LONG_NUMBER = re.compile(rb"[0-9]{7}")  # > 999,999: above any PGM maxval


def read_pgm(path: Path, data: bytes) -> ImageKeys:
    """A PGM (P5 binary or P2 text) as keys over ``maxval``, with exact size checks."""
    magic = data[:2]
    fields: list[bytes] = []
    pos = 2
    n = len(data)
    while len(fields) < 3:
        while pos < n and data[pos : pos + 1].isspace():
            pos += 1
        if pos < n and data[pos : pos + 1] == b"#":
            while pos < n and data[pos : pos + 1] not in (b"\n", b"\r"):
                pos += 1
            continue
        end = pos
        while end < n and not data[end : end + 1].isspace() and data[end : end + 1] != b"#":
            end += 1
        if end == pos:
            raise MapImageError(f"{path}: corrupt PGM header (truncated)")
        if end - pos > 12:
            raise MapImageError(f"{path}: corrupt PGM header field {data[pos:pos + 12]!r}...")
        fields.append(data[pos:end])
        pos = end
    try:
        w, h, maxval = (int(f) for f in fields)
    except ValueError:
        raise MapImageError(f"{path}: corrupt PGM header {b' '.join(fields)!r}") from None
    if w < 1 or h < 1 or not (1 <= maxval <= 65535):
        raise MapImageError(f"{path}: PGM header gives size {w} x {h}, maxval {maxval}")
    _check_size(path, w, h)
    pos += 1  # the single whitespace after maxval
    if magic == b"P5":
        bpp = 1 if maxval < 256 else 2
        need = w * h * bpp
        have = n - pos
        if have < need:
            raise MapImageError(
                f"{path}: image of the wrong size: the PGM header says {w} x {h} "
                f"({need} bytes of pixels) but the file holds {max(have, 0)}"
            )
        raw = np.frombuffer(data, dtype=np.uint8 if bpp == 1 else ">u2", count=w * h, offset=pos)
        if bpp == 2:
            raw = raw.astype(np.uint16)
    else:
        body = data[pos:]
        bad = _P2_DATA.search(body)
        if bad is not None:
            what = "a negative pixel" if bad.group() == b"-" else f"the byte {bad.group()!r}"
            raise MapImageError(f"{path}: corrupt P2 pixel data: {what} at offset "
                                f"{pos + bad.start()}; pixels are integers 0..{maxval}")
        if _LONG_NUMBER.search(body):
            raise MapImageError(f"{path}: P2 pixel value above maxval {maxval}")
        raw = np.fromstring(body, dtype=np.int64, sep=" ") if body.strip() else np.zeros(0)
        if raw.size != w * h:
            raise MapImageError(
                f"{path}: image of the wrong size: the PGM header says {w} x {h} "
                f"({w * h} pixels) but the file holds {raw.size}"
            )
        raw = raw.astype(np.uint16 if maxval > 255 else np.uint8) if raw.max(
            initial=0) <= maxval else raw
    if raw.max(initial=0) > maxval:
        raise MapImageError(f"{path}: PGM pixel above maxval {maxval}")
    return ImageKeys(raw.reshape(h, w), float(maxval))


def read_image(path: Path, mode: str) -> ImageKeys:
    """Keys and divisor of the shades map_server computes, and transparency, from any
    image (see :class:`ImageKeys`)."""
    try:
        exists = path.is_file()
    except OSError as e:  # a name too long, a loop of links
        raise MapImageError(f"{path}: cannot read the map image ({e.strerror or e})") from e
    if not exists:
        raise MapImageError(f"{path}: the map image does not exist")
    try:
        with open(path, "rb") as fh:
            head = fh.read(2)
            if head in (b"P5", b"P2"):
                return read_pgm(path, head + fh.read())
    except OSError as e:
        raise MapImageError(f"{path}: cannot read the map image ({e.strerror or e})") from e
    return _read_pillow(path, mode)


def _read_pillow(path: Path, mode: str) -> ImageKeys:
    from PIL import Image, UnidentifiedImageError

    try:
        with warnings.catch_warnings():
            # The size is checked here against our own limit before any pixel is decoded.
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            with Image.open(path) as im:
                _check_size(path, im.width, im.height)
                im.load()
                if im.mode == "P":
                    im = im.convert("RGBA" if "transparency" in im.info else "RGB")
                elif im.mode == "PA":
                    im = im.convert("RGBA")
                elif im.mode in ("1", "CMYK", "YCbCr", "LAB", "HSV"):
                    im = im.convert("RGB")
                bands = im.getbands()
                a = np.asarray(im)
                if im.mode.startswith("I;16"):
                    maxv = 65535.0
                elif im.mode in ("I", "F"):
                    maxv = 65535.0 if a.max(initial=0) > 255 else 255.0
                else:
                    maxv = 255.0
    except MapImageError:
        raise
    except Image.DecompressionBombError as e:  # Pillow refuses before we see the size
        m = re.search(r"\((\d+) pixels\)", str(e))
        count = f"{int(m.group(1)):,}" if m else "too many"
        raise MapImageError(f"{path}: the image declares {count} pixels, above the limit of "
                            f"{MAX_GRID_CELLS:,}") from None
    except (UnidentifiedImageError, OSError, ValueError, SyntaxError, EOFError) as e:
        raise MapImageError(f"{path}: corrupt or unreadable image ({e})") from e
    if a.ndim == 2:
        a = a[..., None]
    has_alpha = bands[-1] == "A"
    n_color = 3 if len(bands) >= 3 else 1
    if a.dtype.kind == "f" or (a.dtype.kind in "iu" and a.max(initial=0) > 65535) or (
        a.dtype.kind == "i" and a.min(initial=0) < 0
    ):
        if not np.all(np.isfinite(a)) or a.min(initial=0) < 0 or a.max(initial=0) > maxv:
            raise MapImageError(f"{path}: pixel values outside 0..{maxv:g}")
        a = a.astype(np.float64)
    else:
        a = a.astype(np.uint32, copy=False) if a.dtype.itemsize > 2 else a
    color = a[..., :n_color]
    alpha = a[..., -1] if has_alpha else None
    weights = n_color
    if n_color == 1 and alpha is not None:  # LA: Magick sees R = G = B = L
        weights = 3
    with_alpha = mode == "trinary" and alpha is not None
    divisor = (weights + (1 if with_alpha else 0)) * maxv
    if n_color == 1 and not with_alpha:
        keys = color[..., 0]  # grey: the pixel itself, no copy
        divisor = maxv
    elif a.dtype.kind == "f":
        keys = color.sum(axis=-1) * (weights // n_color) + (alpha if with_alpha else 0.0)
    else:
        keys = color.sum(axis=-1, dtype=np.uint32)
        if weights != n_color:
            keys *= weights // n_color
        if with_alpha:
            keys += alpha
        if keys.max(initial=0) < 2**16:
            keys = keys.astype(np.uint16)
    transparent = None if alpha is None else alpha < maxv
    return ImageKeys(keys, float(divisor), transparent)
