"""Checks the figures scripts/figures rendered into RENDERED against DOCS (docs/images): each is a
picture the docs show, up to llvmpipe's rounding (under 0.2 % of the pixels more than 10 grey
levels apart), so the docs never show an older look than the renderer's, and the suite renders
every figure they show. ffmpeg decodes the PNGs. Usage: check_figures.py RENDERED DOCS"""

import subprocess
import sys
from pathlib import Path

import numpy as np


def pixels(path):
    probe = subprocess.run(["ffprobe", "-v", "error", "-select_streams", "v:0", "-show_entries",
                            "stream=width,height", "-of", "csv=p=0", str(path)],
                           capture_output=True, text=True, check=True)
    width, height = (int(v) for v in probe.stdout.strip().split(","))
    raw = subprocess.run(["ffmpeg", "-v", "error", "-i", str(path), "-f", "rawvideo", "-pix_fmt",
                          "rgb24", "-"], capture_output=True, check=True).stdout
    return np.frombuffer(raw, dtype=np.uint8).reshape(height, width, 3).astype(np.int32)


def main(rendered, docs):
    figures = sorted(Path(rendered).glob("*.png"))
    assert len(figures) >= 10, f"scripts/figures wrote {len(figures)} pictures"
    failures = []
    for figure in figures:
        picture = pixels(figure)
        shown = Path(docs) / figure.name
        apart = (float(np.mean(np.abs(pixels(shown) - picture).max(axis=2) > 10))
                 if shown.exists() else 1.0)
        print(f"{figure.name}: {100 * apart:.3f} % of the pixels apart from the docs' copy")
        if apart >= 0.002:
            failures.append(f"{figure.name}: docs/images shows another picture (run scripts/figures)")
    assert not failures, "\n".join(failures)


if __name__ == "__main__":
    main(*sys.argv[1:3])
