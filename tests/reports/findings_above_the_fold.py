#!/usr/bin/env python3
"""The campaign report as a reader first sees it: runs a small seeded campaign (two
measurement configurations), checks that report.html opens with the Findings section and its
verdict figure, renders the page in headless Chromium at 1400 x 900 and checks that the figure
is drawn above the fold (pixels of the H-infinity / EKF ratio markers' colour, the EKF's, inside
the screenshot).

Usage: findings_above_the_fold.py HINFMC_EXECUTABLE
Exit 0 when every check holds; otherwise the failed check on stderr and exit 1."""
import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile
import zlib

# vocabulary/estimator_table.hpp: EKF "#27ae60", the colour of the H∞ / EKF ratio markers
EKF_COLOUR = (0x27, 0xAE, 0x60)

CAMPAIGN = """
[campaign]
name = "above-the-fold"
seed = 5
trials = 6
plants = ["nlpv"]
scenarios = ["paper-1"]
measurements = ["full", "angles"]
estimators = ["hinf", "ekf", "direct"]
"""


def fail(message):
    print("findings_above_the_fold: " + message, file=sys.stderr)
    sys.exit(1)


def png_pixels(path):
    """(width, height, rows of RGB(A) bytes) of an 8-bit, non-interlaced PNG (what Chromium
    writes), decoded with zlib and the five PNG row filters."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        fail(path + ": not a PNG")
    pos, idat, header = 8, b"", None
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    width, height, depth, colour_type, _, _, interlace = header
    if depth != 8 or interlace != 0 or colour_type not in (2, 6):
        fail(path + ": unexpected PNG format %s" % (header,))
    channels = 3 if colour_type == 2 else 4
    raw = zlib.decompress(idat)
    stride = width * channels
    rows, previous, at = [], bytearray(stride), 0
    for _ in range(height):
        kind, line = raw[at], bytearray(raw[at + 1:at + 1 + stride])
        at += 1 + stride
        for i in range(stride):
            a = line[i - channels] if i >= channels else 0
            b = previous[i]
            c = previous[i - channels] if i >= channels else 0
            if kind == 1:
                line[i] = (line[i] + a) & 0xFF
            elif kind == 2:
                line[i] = (line[i] + b) & 0xFF
            elif kind == 3:
                line[i] = (line[i] + (a + b) // 2) & 0xFF
            elif kind == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                predictor = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                line[i] = (line[i] + predictor) & 0xFF
        rows.append(bytes(line))
        previous = line
    return width, height, channels, rows


def main():
    if len(sys.argv) != 2:
        fail("usage: findings_above_the_fold.py HINFMC_EXECUTABLE")
    hinfmc = sys.argv[1]
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if not chromium:
        fail("chromium is not installed (scripts/install-deps installs it)")
    work = tempfile.mkdtemp(prefix="hinfmc-fold-")
    try:
        config = os.path.join(work, "campaign.toml")
        with open(config, "w") as f:
            f.write(CAMPAIGN)
        out = os.path.join(work, "out")
        run = subprocess.run([hinfmc, "run", config, "--out", out, "--threads", "2"],
                             capture_output=True, text=True)
        if run.returncode != 0:
            fail("hinfmc run failed: " + run.stderr)
        if not run.stdout.startswith("Findings"):
            fail("run's stdout does not open with the findings: " + run.stdout[:200])

        html = open(os.path.join(out, "report.html"), encoding="utf-8").read()
        headings = [(m.start(), m.group(1)) for m in re.finditer(r"<h2[^>]*>(.*?)</h2>", html)]
        if not headings or headings[0][1] != "Findings":
            fail("the first section is %r, not Findings" % (headings[:1],))
        first_figure = html.find("<figure")
        if not (headings[0][0] < first_figure < headings[1][0]):
            fail("the first figure is not inside the Findings section")
        if 'src="fig/verdicts_full.svg"' not in html[first_figure:first_figure + 400]:
            fail("the first figure is not the verdict figure of the full measurement")

        shot = os.path.join(work, "fold.png")
        subprocess.run([chromium, "--headless", "--no-sandbox", "--disable-gpu",
                        "--no-first-run", "--disable-background-networking",
                        "--disable-component-update", "--disable-sync",
                        "--hide-scrollbars", "--user-data-dir=" + os.path.join(work, "profile"),
                        "--window-size=1400,900", "--screenshot=" + shot,
                        "file://" + os.path.join(out, "report.html")],
                       capture_output=True, timeout=120)
        if not os.path.exists(shot):
            fail("chromium wrote no screenshot")
        width, height, channels, rows = png_pixels(shot)
        if (width, height) != (1400, 900):
            fail("screenshot is %dx%d, expected 1400x900" % (width, height))
        near = 0
        for row in rows:
            for x in range(0, width * channels, channels):
                if all(abs(row[x + k] - EKF_COLOUR[k]) <= 12 for k in range(3)):
                    near += 1
        # A marker with its error bar is ~100 pixels; the figure holds 4 H∞ / EKF markers.
        if near < 200:
            fail("only %d pixels of the H∞ / EKF markers' colour above the fold: the verdict "
                 "figure is not rendered there" % near)
        print("findings first; %d marker pixels above the fold" % near)
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
