"""Hard cases for the board detectors: real photographs made dark and noisy, and rendered
views of a large board through a strong barrel lens and through a fisheye.

Each builder writes a folder of images (and, for the rendered ones, the true calibration)
and returns a :class:`ViewSet`; the detection study (``analysis/board_detection.py``) and
the tests read them. Every set is fixed by its seed.
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from drake_landing.camera.calibration_file import CameraCalibration, write_calibration
from drake_landing.studies.board_views import BoardViewRenderer, calibration_poses

# The large board: a lab's calibration target of 13 x 12 inner corners of 30 mm.
LARGE_BOARD, LARGE_SQUARE_M = (13, 12), 0.03
# A wide lens with strong barrel distortion (the image's corners 180 px in), 1280 x 720.
K_BARREL = np.array([[760.0, 0.0, 640.5], [0.0, 760.0, 359.5], [0.0, 0.0, 1.0]])
D_BARREL = np.array([-0.33, 0.12, 0.0, 0.0, -0.02])
# A fisheye (OpenCV's model): 150 deg across the diagonal, 1280 x 720.
K_FISHEYE = np.array([[560.0, 0.0, 640.5], [0.0, 560.0, 359.5], [0.0, 0.0, 1.0]])
D_FISHEYE = np.array([0.02, -0.01, 0.003, -0.0005])


@dataclass(frozen=True)
class ViewSet:
    """A folder of views of a board (cols, rows inner corners of square_m), and its true
    calibration (None: real photographs, whose lens is not known)."""
    name: str
    folder: Path
    board: tuple[int, int]
    square_m: float
    truth: Path | None = None
    lens: str = "opencv"


def dark_photos(source: Path, folder: Path, board: tuple[int, int] = (9, 6),
                square_m: float = 0.025, gains=(0.18, 0.3), noise: float = 2.5,
                seed: int = 7) -> ViewSet:
    """Each photograph in source under-exposed by each gain (a dark room: its board's black
    and white a few tens of grey levels apart), with the sensor's noise (noise grey levels,
    Gaussian) and JPEG at quality 85."""
    rng = np.random.default_rng(seed)
    folder.mkdir(parents=True, exist_ok=True)
    for f in sorted(source.glob("*.jpg")):
        grey = cv2.imread(str(f), cv2.IMREAD_GRAYSCALE).astype(float)
        for j, gain in enumerate(gains):
            dark = np.clip(np.rint(grey * gain + rng.normal(0.0, noise, grey.shape)), 0, 255)
            cv2.imwrite(str(folder / f"{f.stem}_{j}.jpg"), dark.astype(np.uint8),
                        [cv2.IMWRITE_JPEG_QUALITY, 85])
    return ViewSet(folder.name, folder, board, square_m)


def rendered_views(folder: Path, K: np.ndarray, distortion: np.ndarray, model: str,
                   n: int = 20, seed: int = 3, board: tuple[int, int] = LARGE_BOARD,
                   square_m: float = LARGE_SQUARE_M, distance_m=(0.45, 0.9),
                   noise: float = 3.0, width: int = 1280, height: int = 720,
                   supersample: int = 2) -> ViewSet:
    """n views of the board (calibration_poses: tilted, rolled, off centre) through the
    lens, at 0.8 of the render's exposure with noise grey levels of sensor noise, JPEG at
    quality 90; beside the folder, the true calibration (NAME_truth.yaml) and each view's
    distance from the camera to the board's corner grid, m (NAME_poses.json)."""
    renderer = BoardViewRenderer(board, square_m, K, width, height, distortion,
                                 supersample=supersample, distortion_model=model)
    rng = np.random.default_rng(seed)
    folder.mkdir(parents=True, exist_ok=True)
    distances = {}
    for i, X in enumerate(calibration_poses(renderer, n, np.random.default_rng(seed),
                                            distance_m, spread=0.5)):
        rgb = renderer.render(X).astype(float) * 0.8 + rng.normal(0.0, noise, (height, width, 3))
        image = np.clip(np.rint(rgb), 0, 255).astype(np.uint8)
        name = f"view_{i:02d}.jpg"
        cv2.imwrite(str(folder / name), cv2.cvtColor(image, cv2.COLOR_RGB2BGR),
                    [cv2.IMWRITE_JPEG_QUALITY, 90])
        distances[name] = float(np.linalg.norm(X.translation()))  # camera to grid centre
    (folder.parent / f"{folder.name}_poses.json").write_text(json.dumps(distances, indent=1))
    truth = folder.parent / f"{folder.name}_truth.yaml"
    write_calibration(truth, CameraCalibration(width, height, K, np.asarray(distortion, float),
                                               0.0, distortion_model=model))
    return ViewSet(folder.name, folder, board, square_m, truth, model)


def build_all(real: Path, root: Path, n_rendered: int = 20) -> list[ViewSet]:
    """The real set (real: a folder of OpenCV's 9 x 6 photographs) and every hard case."""
    return [ViewSet(real.name, real, (9, 6), 0.025),
            dark_photos(real, root / "dark"),
            rendered_views(root / "large_barrel", K_BARREL, D_BARREL, "opencv", n_rendered),
            rendered_views(root / "large_fisheye", K_FISHEYE, D_FISHEYE, "fisheye", n_rendered,
                           seed=5, distance_m=(0.35, 0.8))]
