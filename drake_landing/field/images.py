"""Image files for the field tools: the images of a folder, and one image read whole or
refused with its reason (pure: OpenCV and NumPy)."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from drake_landing.camera.calibration_file import CalibrationError

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".pgm", ".ppm", ".webp")


def image_files(folder: str | Path) -> list[Path]:
    """The images in a folder, sorted by name; a clear error for a missing or empty one."""
    folder = Path(folder)
    if not folder.exists():
        raise CalibrationError(f"image folder not found: {folder}")
    if not folder.is_dir():
        raise CalibrationError(f"not a folder of images: {folder}")
    files = sorted(p for p in folder.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES)
    if not files:
        raise CalibrationError(f"no images ({', '.join(IMAGE_SUFFIXES)}) in {folder}")
    return files


def read_image(path: Path) -> tuple[np.ndarray | None, str]:
    """(BGR image, "") of an image file, or (None, why): "unreadable" (no such file, not an
    image, a format OpenCV cannot decode) or "corrupt" (a JPEG cut short: libjpeg decodes
    what it has and fills the rest grey)."""
    try:
        data = Path(path).read_bytes()
    except OSError:
        return None, "unreadable"
    if data[:2] == b"\xff\xd8" and not data.rstrip(b"\x00\r\n ").endswith(b"\xff\xd9"):
        return None, "corrupt"
    image = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_COLOR) if data else None
    return (None, "unreadable") if image is None else (image, "")
