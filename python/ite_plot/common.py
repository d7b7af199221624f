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


def write_report(folder, lines):
    """Writes FOLDER/report.md (the markdown lines) and FOLDER/report.html (a static page of the
    same: headings, paragraphs, images and pipe tables; a last column reading 'agrees' or
    'differs' is coloured), each atomically."""
    import html

    md = "\n".join(lines)
    tmp = os.path.join(folder, ".report.md.tmp")
    with open(tmp, "w") as f:
        f.write(md)
    os.replace(tmp, os.path.join(folder, "report.md"))

    body = []
    in_table = False
    for line in lines:
        if line.startswith("|"):
            cells = [html.escape(c.strip()) for c in line.strip("|").split("|")]
            if set(line) <= set("|-"):
                continue
            if not in_table:
                body.append("<table>")
                in_table = True
                body.append("<tr>" + "".join(f"<th>{c}</th>" for c in cells) + "</tr>")
                continue
            cls = ""
            if cells and cells[-1] in ("agrees", "differs"):
                cls = f' class="{cells[-1]}"'
            body.append(f"<tr{cls}>" + "".join(f"<td>{c}</td>" for c in cells) + "</tr>")
            continue
        if in_table:
            body.append("</table>")
            in_table = False
        if line.startswith("# "):
            body.append(f"<h1>{html.escape(line[2:])}</h1>")
        elif line.startswith("## "):
            body.append(f"<h2>{html.escape(line[3:])}</h2>")
        elif line.startswith("!["):
            src = line[line.index("(") + 1:-1]
            body.append(f'<p><img src="{html.escape(src)}" style="max-width:100%"></p>')
        elif line:
            body.append(f"<p>{html.escape(line)}</p>")
    if in_table:
        body.append("</table>")
    title = lines[0][2:] if lines and lines[0].startswith("# ") else "ite report"
    page = ("<!doctype html><html><head><meta charset='utf-8'><title>" + html.escape(title)
            + "</title><style>body{font-family:sans-serif;max-width:1100px;margin:2em auto}"
            "table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:3px 8px;"
            "font-size:90%}tr.agrees td:last-child{color:#070}tr.differs td:last-child"
            "{color:#b00}</style></head><body>" + "\n".join(body) + "</body></html>\n")
    tmp = os.path.join(folder, ".report.html.tmp")
    with open(tmp, "w") as f:
        f.write(page)
    os.replace(tmp, os.path.join(folder, "report.html"))
