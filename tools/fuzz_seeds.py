#!/usr/bin/env python3
"""Write a seed corpus for tests/fuzz/fuzz_rx.c from tests/golden/frames.txt.

Each golden frame becomes one seed (prefixed by the fuzzer's chunk-size byte),
plus one seed with all frames back to back and one with garbage between them.
Usage: fuzz_seeds.py FRAMES_TXT CORPUS_DIR
"""
import sys
from pathlib import Path


def main() -> int:
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    src, out = Path(sys.argv[1]), Path(sys.argv[2])
    try:
        lines = src.read_text(encoding="ascii").splitlines()
    except OSError as exc:
        print(f"fuzz_seeds: {exc}", file=sys.stderr)
        return 2
    frames = []
    for n, line in enumerate(lines, 1):
        if not line.strip() or line.startswith("#"):
            continue
        parts = line.split()
        if len(parts) != 4:
            print(f"fuzz_seeds: {src}:{n}: expected 4 columns, got {len(parts)}", file=sys.stderr)
            return 2
        frames.append((parts[0], bytes.fromhex(parts[3])))
    out.mkdir(parents=True, exist_ok=True)
    for name, fr in frames:
        (out / f"golden_{name}").write_bytes(bytes([7]) + fr)
    (out / "stream_all").write_bytes(bytes([0]) + b"".join(f for _, f in frames))
    (out / "stream_garbage").write_bytes(
        bytes([13]) + b"\x55\xaa\x01".join(f for _, f in frames) + b"\x03\x02"
    )
    (out / "datagram_payload").write_bytes(bytes([1]) + frames[0][1])
    return 0


if __name__ == "__main__":
    sys.exit(main())
