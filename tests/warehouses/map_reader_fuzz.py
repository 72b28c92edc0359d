"""The fuzz run of the map readers, in its own process under an address-space cap.

``python map_reader_fuzz.py LIMIT_MB EXAMPLES`` sets ``RLIMIT_AS`` to ``LIMIT_MB``, then
lets hypothesis write random map YAMLs (mutated keys and values, anchors and aliases,
odd encodings) and random PGM images (P2/P5, any header, any body) and loads each with
``warehouses.load_map``. Any exception but ``MapFormatError`` (a ``MemoryError`` too)
fails the run; the parent test reads the exit code and the last line.
"""

from __future__ import annotations

import os
import resource
import sys
import tempfile
from pathlib import Path


def main() -> int:
    limit = int(sys.argv[1]) * 2**20
    examples = int(sys.argv[2])
    resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    from hypothesis import HealthCheck, given, settings
    from hypothesis import strategies as st

    from warehouses import MapFormatError, load_map

    numbers = st.one_of(
        st.floats(allow_nan=True, allow_infinity=True).map(repr),
        st.integers(-10**30, 10**30).map(str),
        st.sampled_from(["5e-2", "1e-05", ".5", "1.", "-0", "0x1f", "1_000", "'0.05'",
                         "1e999", "-.inf", ".nan", "~", "null", "yes", "[]", "{}", "*a"]),
    )
    scalars = st.one_of(numbers, st.text(max_size=20).map(repr),
                        st.sampled_from(["m.pgm", "m.png", "/dev/zero", "..", "'m.pgm'"]))
    values = st.recursive(scalars, lambda inner: st.lists(inner, max_size=4).map(
        lambda xs: "[" + ", ".join(xs) + "]"), max_leaves=8)
    keys = ["image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh",
            "mode"]
    good = {"image": "m.pgm", "resolution": "0.05", "origin": "[0, 0, 0]", "negate": "0",
            "occupied_thresh": "0.65", "free_thresh": "0.196", "mode": "trinary"}

    @st.composite
    def yaml_bytes(draw: st.DrawFn) -> bytes:
        doc = dict(good)
        for k in draw(st.lists(st.sampled_from(keys), max_size=4)):
            if draw(st.booleans()):
                doc[k] = draw(values)
            else:
                doc.pop(k, None)
        lines = [f"{k}: {v}" for k, v in doc.items()]
        if draw(st.booleans()):  # anchors and aliases, nested
            depth = draw(st.integers(1, 6))
            lines.insert(0, "a0: &a0 [x, x, x, x]")
            for d in range(1, depth):
                lines.insert(d, f"a{d}: &a{d} [*a{d - 1}, *a{d - 1}, *a{d - 1}]")
            lines.append(f"extra: *a{depth - 1}")
        text = "\n".join(lines) + "\n"
        codec = draw(st.sampled_from(["utf-8", "utf-8", "utf-16", "utf-16-le", "latin-1"]))
        raw = text.encode(codec, errors="replace")
        if draw(st.booleans()):
            raw = draw(st.binary(max_size=8)) + raw + draw(st.binary(max_size=8))
        return raw

    @st.composite
    def pgm_bytes(draw: st.DrawFn) -> bytes:
        if draw(st.booleans()):  # a well-formed image, to reach the decoding too
            w, h = draw(st.integers(1, 12)), draw(st.integers(1, 12))
            maxval = draw(st.sampled_from([1, 100, 255, 256, 65535]))
            px = draw(st.lists(st.integers(0, maxval), min_size=w * h, max_size=w * h))
            if draw(st.booleans()):
                return f"P2\n# c\n{w} {h}\n{maxval}\n".encode() + " ".join(map(str, px)).encode()
            fmt = ">u1" if maxval < 256 else ">u2"
            import numpy as np

            return f"P5\n{w} {h}\n{maxval}\n".encode() + np.array(px, fmt).tobytes()
        magic = draw(st.sampled_from([b"P5", b"P2", b"P6", b"\x89PNG\r\n\x1a\n", b""]))
        dims = draw(st.sampled_from(["small", "huge", "text"]))
        if dims == "small":
            w, h = draw(st.integers(0, 6)), draw(st.integers(0, 6))
            size = f"{w} {h}"
        elif dims == "huge":
            size = f"{draw(st.integers(10**4, 10**12))} {draw(st.integers(10**4, 10**12))}"
        else:
            size = draw(st.text(max_size=10))
        maxval = draw(st.sampled_from(["255", "65535", "0", "70000", "-1", "1"]))
        head = magic + f"\n{size}\n{maxval}\n".encode(errors="replace")
        if magic == b"P2" and draw(st.booleans()):
            body = " ".join(str(v) for v in draw(st.lists(
                st.integers(-10**25, 10**25), max_size=40))).encode()
        else:
            body = draw(st.binary(max_size=80))
        return head + body

    folder = Path(tempfile.mkdtemp())
    seen = {"ok": 0, "MapFormatError": 0}

    @settings(max_examples=examples, deadline=None, database=None, derandomize=True,
              suppress_health_check=list(HealthCheck))
    @given(yaml_bytes(), pgm_bytes())
    def check(y: bytes, img: bytes) -> None:
        (folder / "m.yaml").write_bytes(y)
        (folder / "m.pgm").write_bytes(img)
        (folder / "m.png").write_bytes(img)
        try:
            load_map(folder / "m.yaml")
            seen["ok"] += 1
        except MapFormatError:
            seen["MapFormatError"] += 1

    check()
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss // 1024
    print(f"fuzz ok: {seen}, peak RSS {rss} MB")
    return 0


if __name__ == "__main__":
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    sys.exit(main())
