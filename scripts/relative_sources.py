#!/usr/bin/env python3
"""Rewrites results folders written before tisim recorded each shape's file relative to the
data directory: in every manifest*.json, each shape's absolute `source` becomes its path
relative to DATA_DIR, and shapes.csv gets the same `source` and the file's SHA-256 (the
manifest's `input_sha256`) as a last column, as a run today writes them. Nothing is
recomputed: only those strings change, so distances, scores and plots stay as they are.

    python3 scripts/relative_sources.py DATA_DIR FOLDER [FOLDER ...]

DATA_DIR is the data directory the folders were computed with (for the committed folders,
/work/shared/data). A folder that already names no absolute path is left as it is; a source
outside DATA_DIR is an error, and nothing of its folder is written.
"""

import csv
import io
import json
import re
import sys
from pathlib import Path


def rewrite(data_dir, folder):
    manifests = sorted(folder.glob("manifest*.json"))
    if not manifests:
        sys.exit(f"{folder}: no manifest.json")
    prefix = data_dir.rstrip("/") + "/"
    quoted = re.compile(r'("source": ")(/[^"]*)(")')
    texts = {}
    for path in manifests:
        text = path.read_text()

        def relative(match):
            source = match.group(2)
            if not source.startswith(prefix):
                sys.exit(f"{path}: source {source} is not under {prefix}")
            return match.group(1) + source[len(prefix):] + match.group(3)

        texts[path] = quoted.sub(relative, text)
    shapes = json.loads(texts[folder / "manifest.json"])["shapes"]
    rows = list(csv.reader((folder / "shapes.csv").open()))
    header, body = rows[0], rows[1:]
    if header[-1] != "input_sha256":
        if header[-1] != "source" or len(body) != len(shapes):
            sys.exit(f"{folder}/shapes.csv: not the columns or shapes of its manifest")
        header.append("input_sha256")
        for row, shape in zip(body, shapes):
            if row[1] != shape["name"]:
                sys.exit(f"{folder}/shapes.csv: row {row[0]} is {row[1]}, the manifest's {shape['name']}")
            row[-1] = shape["source"]
            row.append(shape["input_sha256"])
    out = io.StringIO()
    csv.writer(out, lineterminator="\n").writerows([header] + body)
    for path, text in texts.items():
        path.write_text(text)
    (folder / "shapes.csv").write_text(out.getvalue())


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    for folder in sys.argv[2:]:
        rewrite(sys.argv[1], Path(folder))


if __name__ == "__main__":
    main()
