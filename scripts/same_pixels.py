#!/usr/bin/env python3
"""Whether PNG figures in the working tree show the same pixels as at a git revision: the check
behind a figure that was only encoded again (tisim's PNGs are 8-bit RGB, not interlaced, as
plots.rs writes them), where the files' bytes differ.

    python3 scripts/same_pixels.py REVISION FILE.png [FILE.png ...]

Prints each file as `same pixels`, `different pixels (N of M)` or `new`, and exits 1 if any
differ. Needs only the standard library.
"""

import struct
import subprocess
import sys
import zlib


def pixels(data):
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError("not a PNG")
    at, idat, header = 8, b"", None
    while at < len(data):
        length, kind = struct.unpack(">I4s", data[at : at + 8])
        body = data[at + 8 : at + 8 + length]
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        at += 12 + length
    width, height, depth, color, _, _, interlace = header
    if (depth, color, interlace) != (8, 2, 0):
        raise ValueError(f"not an 8-bit RGB PNG without interlacing: {header}")
    raw, stride, rows, previous = zlib.decompress(idat), 3 * width, [], bytearray(3 * width)
    for y in range(height):
        start = y * (stride + 1)
        kind, line = raw[start], bytearray(raw[start + 1 : start + 1 + stride])
        for x in range(stride):
            left = line[x - 3] if x >= 3 else 0
            up, corner = previous[x], previous[x - 3] if x >= 3 else 0
            if kind == 1:
                line[x] = (line[x] + left) & 255
            elif kind == 2:
                line[x] = (line[x] + up) & 255
            elif kind == 3:
                line[x] = (line[x] + (left + up) // 2) & 255
            elif kind == 4:
                p = left + up - corner
                pa, pb, pc = abs(p - left), abs(p - up), abs(p - corner)
                line[x] = (line[x] + (left if pa <= pb and pa <= pc else up if pb <= pc else corner)) & 255
        rows.append(bytes(line))
        previous = line
    return (width, height), rows


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    revision, differ = sys.argv[1], False
    for path in sys.argv[2:]:
        old = subprocess.run(["git", "show", f"{revision}:{path}"], capture_output=True)
        if old.returncode != 0:
            print(f"{path}: new")
            continue
        (size, before), (new_size, after) = pixels(old.stdout), pixels(open(path, "rb").read())
        if size != new_size:
            print(f"{path}: different pixels (size {size} -> {new_size})")
            differ = True
            continue
        changed = sum(a != b for a, b in zip(before, after))
        print(f"{path}: same pixels" if changed == 0 else f"{path}: different pixels ({changed} of {size[1]} rows)")
        differ |= changed > 0
    sys.exit(1 if differ else 0)


if __name__ == "__main__":
    main()
