"""The PDF and the PNG of one figure show the same picture.

Usage: python tests/pictures.py WHIPPLE DIR

WHIPPLE is the whipple binary, DIR a scratch folder. For each figure (the one-bike pictures of the
gallery, on the screen and the paper page), draws its PNG and its PDF, renders the PDF's page with
PyMuPDF (MuPDF, a renderer independent of the resvg that made the PNG) at the PNG's size, and checks
that the two differ by little: the mean absolute difference of the pixels' channels, and the share of
pixels that differ by more than half the range (anti-aliased edges rendered by two engines
differ by a little; a missing curve, a shifted label or a font fallback differ by a lot). Exits 1
with the figures that differ.

Run by .ci/run in its virtual environment (pymupdf, numpy).
"""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pymupdf

# The bounds: a mean channel difference (0-255), and a share of pixels off by more than half the
# range (two engines' anti-aliased edges differ by less; a 2-pixel curve missing from a 1200 x 800
# picture is 0.2 % of it).
MEAN_BOUND = 2.0
OFF_BOUND = 0.001

FIGURES = [
    ("eig", ["eig", "bikes/benchmark.toml", "--imag"]),
    ("eig4", ["eig4", "bikes/benchmark.toml"]),
    ("bike", ["bike", "bikes/schwinn-crown.toml", "--axes"]),
    ("bode", ["bode", "bikes/benchmark.toml", "--speed", "1", "--speed", "6"]),
    ("locus", ["root-locus", "bikes/benchmark.toml", "--speed", "1", "--speed", "6"]),
    ("poles", ["poles", "bikes/benchmark.toml"]),
    (
        "simulate",
        ["simulate", "bikes/benchmark.toml", "--speed", "4.6", "--initial", "lean-rate=0.5",
         "--duration", "10", "--step", "0.01", "--rates"],
    ),
]


def png_pixels(path: Path) -> np.ndarray:
    pix = pymupdf.Pixmap(str(path))
    return np.frombuffer(pix.samples, dtype=np.uint8).reshape(pix.height, pix.width, pix.n)[:, :, :3]


def pdf_pixels(path: Path, width: int, height: int) -> np.ndarray:
    doc = pymupdf.open(str(path))
    page = doc[0]
    zoom = (width / page.rect.width, height / page.rect.height)
    pix = page.get_pixmap(matrix=pymupdf.Matrix(*zoom), alpha=False)
    arr = np.frombuffer(pix.samples, dtype=np.uint8).reshape(pix.height, pix.width, pix.n)
    return arr[:height, :width, :3]


def main() -> int:
    whipple, scratch = sys.argv[1], Path(sys.argv[2])
    scratch.mkdir(parents=True, exist_ok=True)
    failures = []
    for style in ["screen", "paper"]:
        for name, args in FIGURES:
            outs = {}
            for ext in ["png", "pdf"]:
                out = scratch / f"{name}-{style}.{ext}"
                done = subprocess.run(
                    [whipple, "plot", *args, "--style", style, "--out", str(out)],
                    stdout=subprocess.DEVNULL,
                    stderr=subprocess.PIPE,
                    text=True,
                )
                if done.returncode != 0:
                    failures.append(f"{name} ({style}): {done.stderr.strip()}")
                    break
                outs[ext] = out
            if len(outs) < 2:
                continue
            png = png_pixels(outs["png"]).astype(np.int16)
            pdf = pdf_pixels(outs["pdf"], png.shape[1], png.shape[0]).astype(np.int16)
            if pdf.shape != png.shape:
                failures.append(f"{name} ({style}): PDF page {pdf.shape} against PNG {png.shape}")
                continue
            diff = np.abs(png - pdf)
            mean = float(diff.mean())
            off = float((diff.max(axis=2) > 128).mean())
            line = f"{name} ({style}, {png.shape[1]}x{png.shape[0]}): mean {mean:.2f}, off {off:.4f}"
            print(line)
            if mean > MEAN_BOUND or off > OFF_BOUND:
                failures.append(line)
    if failures:
        print("the PDF and the PNG differ:\n  " + "\n  ".join(failures), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
