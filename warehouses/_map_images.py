"""Reading map images as map_server sees them: shades in [0, 1] and transparency (private).

PGM (P5 binary, P2 text, 8 or 16 bit) is parsed here, with exact size checks; anything
else goes through Pillow. A pixel's shade is the mean of its colour channels over the
maximum value; in ``trinary`` mode an alpha channel is averaged in, as Nav2's map_io does.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from numpy.typing import NDArray


class MapImageError(ValueError):
    """The image is missing, corrupt or wrongly sized; the message names the file."""


def read_pgm(path: Path) -> NDArray[np.float64]:
    """A PGM (P5 binary or P2 text) as shades in [0, 1], with exact size checks."""
    data = path.read_bytes()
    magic = data[:2]
    fields: list[bytes] = []
    pos = 2
    while len(fields) < 3:
        while pos < len(data) and data[pos : pos + 1].isspace():
            pos += 1
        if pos < len(data) and data[pos : pos + 1] == b"#":
            while pos < len(data) and data[pos : pos + 1] not in (b"\n", b"\r"):
                pos += 1
            continue
        end = pos
        while end < len(data) and not data[end : end + 1].isspace() and data[end : end + 1] != b"#":
            end += 1
        if end == pos:
            raise MapImageError(f"{path}: corrupt PGM header (truncated)")
        fields.append(data[pos:end])
        pos = end
    try:
        w, h, maxval = (int(f) for f in fields)
    except ValueError:
        raise MapImageError(f"{path}: corrupt PGM header {b' '.join(fields)!r}") from None
    if w < 1 or h < 1 or not (1 <= maxval <= 65535):
        raise MapImageError(f"{path}: PGM header gives size {w} x {h}, maxval {maxval}")
    pos += 1  # the single whitespace after maxval
    if magic == b"P5":
        bpp = 1 if maxval < 256 else 2
        need = w * h * bpp
        have = len(data) - pos
        if have < need:
            raise MapImageError(
                f"{path}: image of the wrong size: the PGM header says {w} x {h} "
                f"({need} bytes of pixels) but the file holds {max(have, 0)}"
            )
        raw = np.frombuffer(data, dtype=np.uint8 if bpp == 1 else ">u2", count=w * h, offset=pos)
    else:
        try:
            raw = np.array(data[pos:].split(), dtype=np.int64)
        except ValueError:
            raise MapImageError(f"{path}: corrupt P2 pixel data") from None
        if raw.size != w * h:
            raise MapImageError(
                f"{path}: image of the wrong size: the PGM header says {w} x {h} "
                f"({w * h} pixels) but the file holds {raw.size}"
            )
    if raw.max(initial=0) > maxval:
        raise MapImageError(f"{path}: PGM pixel above maxval {maxval}")
    return raw.reshape(h, w).astype(np.float64) / maxval


def read_image(path: Path, mode: str) -> NDArray[np.float64]:
    """Shades in [0, 1] as map_server computes them, and transparency, from any image.

    Returns an array (rows, cols, 2): channel 0 the shade, channel 1 True-ish where the
    pixel is not fully opaque.
    """
    if not path.is_file():
        raise MapImageError(f"{path}: the map image does not exist")
    with open(path, "rb") as fh:
        head = fh.read(2)
    if head in (b"P5", b"P2"):
        shade = read_pgm(path)
        return np.stack([shade, np.zeros_like(shade)], axis=-1)
    from PIL import Image, UnidentifiedImageError

    try:
        with Image.open(path) as im:
            im.load()
            if im.width < 1 or im.height < 1:
                raise MapImageError(f"{path}: the image is empty ({im.width} x {im.height})")
            bands = im.getbands()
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
    except (UnidentifiedImageError, OSError, ValueError, SyntaxError) as e:
        raise MapImageError(f"{path}: corrupt or unreadable image ({e})") from e
    a = a.astype(np.float64) / maxv
    if a.ndim == 2:
        a = a[..., None]
    color = a[..., : 3 if len(bands) >= 3 else 1]
    alpha = a[..., -1] if bands[-1] == "A" else None
    if color.shape[-1] == 1 and alpha is not None:  # LA: Magick sees R = G = B = L
        color = np.repeat(color, 3, axis=-1)
    if mode == "trinary" and alpha is not None:
        shade = np.concatenate([color, alpha[..., None]], axis=-1).mean(axis=-1)
    else:
        shade = color.mean(axis=-1)
    transparent = np.zeros(shade.shape) if alpha is None else (alpha < 1.0).astype(np.float64)
    return np.stack([shade, transparent], axis=-1)
