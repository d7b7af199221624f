"""Shared helpers of ite's figure scripts (Debian's python3-matplotlib, no display needed)."""
import os
import sys

import matplotlib

matplotlib.use("Agg")  # headless: files only, no window
import matplotlib.pyplot as plt  # noqa: E402


def fail(message):
    """Prints one clear error line and exits with code 2."""
    print(f"error: {message}", file=sys.stderr)
    sys.exit(2)


def save(fig, out):
    """Saves a figure atomically (temp + rename); OUT's suffix chooses the format (.png, .svg, .pdf)."""
    save_many(fig, [out])


def save_many(fig, outs):
    """Saves one figure to several files (formats by suffix), each atomically, then closes it."""
    for out in outs:
        _save_one(fig, out)
    plt.close(fig)


def _save_one(fig, out):
    ext = os.path.splitext(out)[1].lower()
    if ext not in (".png", ".svg", ".pdf"):
        fail(f"{out}: unknown figure format '{ext}' (expected .png, .svg or .pdf)")
    folder = os.path.dirname(os.path.abspath(out))
    os.makedirs(folder, exist_ok=True)
    tmp = os.path.join(folder, f".{os.path.basename(out)}.tmp{os.getpid()}{ext}")
    fig.savefig(tmp, dpi=150, bbox_inches="tight")
    os.replace(tmp, out)


def read_csv(path, required=()):
    """Reads a CSV with a header row into a list of dicts; errors name the file and the column."""
    import csv

    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        fail(f"{path}: cannot read ({e.strerror})")
    if rows:
        missing = [c for c in required if c not in rows[0]]
        if missing:
            fail(f"{path}: missing column(s) {', '.join(missing)}")
    return rows
