"""Checks an X window dump (xwd) of the explorer: the resonance curve must be on screen.

Reads the XWD format directly (big-endian header, then the pixels) so CI needs no image tools.
Exit 0 when enough pixels have the first curve's colour, else 1 with the counts.
"""
import struct
import sys

CURVE = (31, 119, 180)  # the first series colour of src/app/views.rs
TOLERANCE = 40


def main(path):
    data = open(path, "rb").read()
    h = struct.unpack(">25I", data[:100])
    header_size, depth, width, height = h[0], h[3], h[4], h[5]
    byte_order, bpp, bytes_per_line, ncolors = h[7], h[11], h[12], h[19]
    if bpp != 32:
        print(f"unexpected {bpp} bits per pixel (depth {depth})")
        return 1
    pixels = data[header_size + 12 * ncolors:]
    close = distinct = 0
    seen = set()
    for y in range(0, height, 2):
        row = pixels[y * bytes_per_line:(y + 1) * bytes_per_line]
        for x in range(0, width, 2):
            p = row[4 * x:4 * x + 4]
            if len(p) < 4:
                break
            b, g, r = (p[0], p[1], p[2]) if byte_order == 0 else (p[3], p[2], p[1])
            seen.add((r, g, b))
            if all(abs(c - w) <= TOLERANCE for c, w in zip((r, g, b), CURVE)):
                close += 1
    distinct = len(seen)
    print(f"{width}x{height}: {distinct} distinct colours, {close} sampled pixels of the curve colour")
    return 0 if close >= 100 and distinct >= 50 else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
