"""Camera calibration from a folder of chessboard photos.

    python -m drake_landing.calibrate IMAGES_DIR --board 9x6 --square-mm 25 --output cam.yaml

``--board`` counts inner corners (COLSxROWS), as OpenCV's calibration sample does; ``--lens
fisheye`` fits OpenCV's fisheye model instead of its radial-tangential one. Every view that
either of OpenCV's chessboard detectors reads is used. Prints each view's fate (used with
its reprojection error and detector, or why it was rejected: no complete board, unreadable
or corrupt, blurred, another size, an outlier) and writes the OpenCV FileStorage YAML that
``python -m drake_landing.estimate --calibration`` and the ``camera.calibration`` scenario key
read (see :mod:`drake_landing.field.calibration`). Exit status 2 with one line on bad input.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import cv2
from tqdm import tqdm

from drake_landing.camera.calibration_file import (
    LENS_MODELS,
    CalibrationError,
    check_output_path,
    write_calibration,
)
from drake_landing.common.library_messages import LibraryMessages
from drake_landing.field.calibration import calibrate, parse_board
from drake_landing.field.images import image_files, read_image

EXAMPLES = """\
examples:
  python -m drake_landing.calibrate photos/ --board 9x6 --square-mm 25 --output cam.yaml
      OpenCV's 9 x 6 inner-corner pattern printed with 25 mm squares; prints each view's
      fate and writes cam.yaml (OpenCV FileStorage)
  python -m drake_landing.calibrate photos/ --board 9x6 --square-mm 25 --output cam.yaml \
      --fix-k3 --max-edge-width-px 4 --quiet
      a narrow lens (k3 = 0), a blur limit, only the summary line
  python -m drake_landing.calibrate photos/ --board 13x12 --square-mm 30 --lens fisheye \
      --output fisheye.yaml
      a wide-angle lens in OpenCV's fisheye model (k1..k4; the file says fisheye_model: 1)
  python -m drake_landing.calibrate photos/ --board 9x6 --square-mm 25 --output cam.yaml \
      --verbose
      also OpenCV's and libjpeg's own messages on stderr ("Premature end of JPEG file")

exit status 2 with one line on stderr for bad input (no images, no board in any of them,
fewer than 4 usable views).
"""


def make_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m drake_landing.calibrate",
        description="Calibrate a camera (intrinsics and distortion) from chessboard photos.",
        epilog=EXAMPLES, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("images_dir", type=Path, metavar="IMAGES_DIR",
                        help="folder of images of the board (sorted by name)")
    parser.add_argument("--board", required=True, metavar="COLSxROWS",
                        help="inner corners across and down, e.g. 9x6 (OpenCV's count)")
    parser.add_argument("--square-mm", type=float, required=True, metavar="S",
                        help="side of a square, mm")
    parser.add_argument("--output", type=Path, required=True, metavar="FILE",
                        help="calibration file to write (.yaml)")
    parser.add_argument("--max-edge-width-px", type=float, default=math.inf, metavar="PX",
                        help="also reject views whose black-to-white edges are wider (blur; "
                             "cv2.estimateChessboardSharpness); default: no limit, a blurred "
                             "view is dropped only as an outlier of the fit")
    parser.add_argument("--fix-k3", action="store_true",
                        help="fit k1, k2, p1, p2 only (k3 = 0; a fisheye: k1, k2): for few "
                             "views or a narrow lens")
    parser.add_argument("--lens", choices=LENS_MODELS, default="opencv",
                        help="OpenCV's lens model: opencv (cv2.calibrateCamera's radial-"
                             "tangential; default) or fisheye (cv2.fisheye, k1..k4)")
    parser.add_argument("--quiet", action="store_true", help="print only the summary line")
    parser.add_argument("--verbose", action="store_true",
                        help="let OpenCV's and libjpeg's own messages through to stderr")
    return parser


def main(argv: list[str] | None = None) -> int:
    args = make_parser().parse_args(argv)
    with LibraryMessages(passthrough=args.verbose):
        try:
            calib, views = _calibrate(args)
        except CalibrationError as e:
            print(f"error: {e}", file=sys.stderr)
            return 2
    if not args.quiet:
        for v in views:
            state = (f"used, {v.reprojection_error_px:.3f} px ({v.detector})"
                     if not v.rejected else f"rejected: {v.rejected}")
            print(f"  {v.name}: {state}")
        std = calib.intrinsics_std
        print(f"fx {calib.fx:.2f} (+-{std[0]:.2f})  fy {calib.fy:.2f} (+-{std[1]:.2f})  "
              f"cx {calib.cx:.2f} (+-{std[2]:.2f})  cy {calib.cy:.2f} (+-{std[3]:.2f}) px")
        print("distortion " + " ".join(f"{d:.5f}" for d in calib.distortion_coefficients))
    print(f"{len(calib.views)} of {len(views)} views used, RMS reprojection error "
          f"{calib.avg_reprojection_error:.3f} px: {args.output}")
    return 0


def _calibrate(args):
    board = parse_board(args.board)
    check_output_path(args.output)  # before the views are read, not after
    files = image_files(args.images_dir)
    progress = tqdm(total=len(files), desc="views", unit="image", disable=args.quiet,
                    file=sys.stderr, leave=False)
    images = ((f.name, *read_image(f)) for f in files)
    fix_k3 = cv2.CALIB_FIX_K3 if args.lens == "opencv" else \
        cv2.fisheye.CALIB_FIX_K3 | cv2.fisheye.CALIB_FIX_K4
    try:
        calib, views = calibrate(images, board, args.square_mm / 1000.0,
                                 max_edge_width_px=args.max_edge_width_px,
                                 flags=fix_k3 if args.fix_k3 else 0, progress=progress,
                                 lens=args.lens)
    finally:
        progress.close()
    write_calibration(args.output, calib)
    return calib, views


if __name__ == "__main__":
    sys.exit(main())
