#!/usr/bin/python3
"""Render a `tmux capture-pane -e -p` dump (SGR 256-colour escapes) to a PNG, to look at a TUI
screen as an image: each cell is 6x12 px; half blocks are drawn as two colours, other glyphs as a
small block of the foreground colour (no font). Standard library only.
usage: tmux capture-pane -e -p -t SESSION | tools/ansi_to_png.py OUT.png"""
import re
import struct
import sys
import zlib

CW, CH = 6, 12


def xterm_rgb(i):
    if i < 16:
        base = [(0, 0, 0), (205, 0, 0), (0, 205, 0), (205, 205, 0), (0, 0, 238), (205, 0, 205), (0, 205, 205),
                (229, 229, 229), (127, 127, 127), (255, 0, 0), (0, 255, 0), (255, 255, 0), (92, 92, 255),
                (255, 0, 255), (0, 255, 255), (255, 255, 255)]
        return base[i]
    if i < 232:
        i -= 16
        steps = [0, 95, 135, 175, 215, 255]
        return steps[i // 36], steps[(i // 6) % 6], steps[i % 6]
    v = 8 + 10 * (i - 232)
    return v, v, v


def parse(text):
    rows = []
    default_fg, default_bg = (200, 200, 200), (0, 0, 0)
    fg, bg, rev = default_fg, default_bg, False  # tmux carries the attributes over line ends
    for line in text.split("\n"):
        cells = []
        for tok in re.split(r"(\x1b\[[0-9;]*m)", line):
            if tok.startswith("\x1b["):
                codes = [int(c) if c else 0 for c in tok[2:-1].split(";")]
                k = 0
                while k < len(codes):
                    c = codes[k]
                    if c == 0:
                        fg, bg, rev = default_fg, default_bg, False
                    elif c == 7:
                        rev = True
                    elif c == 27:
                        rev = False
                    elif c in (38, 48) and k + 2 < len(codes) and codes[k + 1] == 5:
                        col = xterm_rgb(codes[k + 2])
                        if c == 38:
                            fg = col
                        else:
                            bg = col
                        k += 2
                    elif c == 39:
                        fg = default_fg
                    elif c == 49:
                        bg = default_bg
                    elif 30 <= c <= 37:
                        fg = xterm_rgb(c - 30)
                    elif 40 <= c <= 47:
                        bg = xterm_rgb(c - 40)
                    k += 1
            else:
                for ch in tok:
                    f, b = (bg, fg) if rev else (fg, bg)
                    cells.append((ch, f, b))
        rows.append(cells)
    return rows


def render(rows, path):
    w = max(len(r) for r in rows) * CW
    h = len(rows) * CH
    px = bytearray(w * h * 3)

    def rect(x0, y0, x1, y1, col):
        for y in range(y0, y1):
            base = (y * w + x0) * 3
            px[base:base + (x1 - x0) * 3] = bytes(col) * (x1 - x0)

    for r, cells in enumerate(rows):
        for c, (ch, f, b) in enumerate(cells):
            x, y = c * CW, r * CH
            rect(x, y, x + CW, y + CH, b)
            if ch == "\u2580":
                rect(x, y, x + CW, y + CH // 2, f)
            elif ch == "\u2588":
                rect(x, y, x + CW, y + CH, f)
            elif ch != " ":
                rect(x + 1, y + 3, x + CW - 1, y + CH - 3, f)
    raw = b"".join(b"\x00" + bytes(px[y * w * 3:(y + 1) * w * 3]) for y in range(h))

    def chunk(t, d):
        return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xFFFFFFFF)

    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b"")
    with open(path, "wb") as f:
        f.write(png)


if __name__ == "__main__":
    render(parse(sys.stdin.read()), sys.argv[1])
