"""Pictures of a replayed plan: one PNG per step and a filmstrip of the whole plan.

Images come from PyBullet's TinyRenderer (no display needed); the filmstrip is
assembled with matplotlib's Agg backend.  The grasped face is marked with a red
dot (picks) or a pink dot (places), like the solid and hollow circles of the
paper's figure of the 16-step plans.
"""
from __future__ import annotations

import re
from dataclasses import replace
from pathlib import Path
from typing import Sequence

from ocplan.errors import InputError
from ocplan.validate.result import PhysicsResult

_OURS = re.compile(r"^(step-\d+\.png|filmstrip\.png)$")


def prepare_dir(path: str | Path) -> Path:
    """Create the render folder; refuse one holding files we did not write."""
    d = Path(path)
    if d.exists() and not d.is_dir():
        raise InputError("--render needs a folder, this is a file", source=str(d))
    if d.is_dir():
        foreign = sorted(f.name for f in d.iterdir() if not _OURS.match(f.name))
        if foreign:
            raise InputError(f"the render folder holds other files ({', '.join(foreign[:3])}"
                             f"{', ...' if len(foreign) > 3 else ''}); give an empty or new folder",
                             source=str(d))
    try:
        d.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise InputError(f"cannot create the render folder: {e.strerror}", source=str(d)) from None
    return d


def write_images(result: PhysicsResult, images: Sequence, out_dir: str | Path) -> PhysicsResult:
    """Write step-00.png (the initial scene), step-01.png, ... and filmstrip.png."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    d = prepare_dir(out_dir)
    for old in d.glob("step-*.png"):
        old.unlink()
    labels = ["initial state"] + [f"{s.step}) {s.action}" + ("" if s.ok else "  [FAILS]") for s in result.steps]
    paths = []
    for i, img in enumerate(images):
        path = d / f"step-{i:02d}.png"
        plt.imsave(path, img)
        paths.append(str(path))
    steps = tuple(replace(s, image=paths[i + 1]) if i + 1 < len(paths) else s
                  for i, s in enumerate(result.steps))
    n = len(images)
    cols = min(n, 6) or 1
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 2.7 * rows), squeeze=False)
    for k, ax in enumerate(axes.flat):
        ax.axis("off")
        if k < n:
            ax.imshow(images[k])
            label = labels[k] if k < len(labels) else ""
            ax.set_title(_wrap(label), fontsize=7,
                         color="crimson" if "[FAILS]" in label else "black")
    verdict = "physically consistent" if result.valid else \
        f"fails at step {result.failed_step}: {result.check}"
    fig.suptitle(f"Plan replay ({verdict})", fontsize=10)
    fig.tight_layout()
    strip = d / "filmstrip.png"
    fig.savefig(strip, dpi=110)
    plt.close(fig)
    return replace(result, steps=steps, filmstrip=str(strip))


def _wrap(text: str, width: int = 44) -> str:
    if len(text) <= width:
        return text
    cut = text.rfind(" ", 0, width)
    cut = cut if cut > 0 else width
    return text[:cut] + "\n" + text[cut + 1:]
