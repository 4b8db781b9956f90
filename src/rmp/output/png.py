"""PNG files of rendered pictures, in numpy and :mod:`zlib` (no image library).

An opaque picture is stored as 8-bit RGB, one with any transparent pixel as RGBA; every row
has filter type 0 (none) and the image data is one zlib stream. Flat colour areas and
anti-aliased lines compress as well this way as with per-row adaptive filters, at a third of
the CPU time. The bytes depend only on the pixels, the resolution and the zlib level (no time
or software stamps).
"""

from __future__ import annotations

import struct
import zlib

import numpy as np

#: The PNG file signature.
SIGNATURE = b"\x89PNG\r\n\x1a\n"
#: zlib level of the image data (3: within a tenth of the size of level 6, in a third less time).
COMPRESS_LEVEL = 3
#: Metres per inch, for the pHYs chunk (pixels per metre).
METRES_PER_INCH = 0.0254


def _chunk(kind: bytes, data: bytes) -> bytes:
    """One PNG chunk: length, type, data, CRC-32 of type and data."""
    crc = zlib.crc32(data, zlib.crc32(kind))
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", crc)


def png_bytes(rgba: np.ndarray, dpi: float, level: int = COMPRESS_LEVEL) -> bytes:
    """The PNG file of the picture ``rgba`` (H, W, 4) uint8, rows top to bottom, at ``dpi``
    pixels per inch: RGB when every pixel is opaque, else RGBA."""
    rgba = np.asarray(rgba)
    if rgba.dtype != np.uint8 or rgba.ndim != 3 or rgba.shape[2] != 4:
        raise ValueError(f"expected an (H, W, 4) uint8 picture, got {rgba.dtype} {rgba.shape}")
    height, width = rgba.shape[:2]
    opaque = bool(rgba[:, :, 3].min() == 255)
    pixels = rgba[:, :, :3] if opaque else rgba
    rows = np.empty((height, 1 + width * pixels.shape[2]), np.uint8)
    rows[:, 0] = 0  # each row's filter type
    samples = rows[:, 1:]
    samples.shape = pixels.shape  # a view of the rows (setting the shape never copies)
    for c in range(pixels.shape[2]):  # channel by channel: 4x faster than one strided copy
        samples[:, :, c] = pixels[:, :, c]
    ppm = int(round(dpi / METRES_PER_INCH))
    header = struct.pack(">IIBBBBB", width, height, 8, 2 if opaque else 6, 0, 0, 0)
    return b"".join([
        SIGNATURE,
        _chunk(b"IHDR", header),
        _chunk(b"pHYs", struct.pack(">IIB", ppm, ppm, 1)),
        _chunk(b"IDAT", zlib.compress(memoryview(rows), level)),
        _chunk(b"IEND", b""),
    ])  # fmt: skip
