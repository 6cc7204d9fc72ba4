# Image input for the checks: 8-bit RGB through ImageMagick, and hm_render's --exr output.
import struct, subprocess, zlib
import numpy as np


def load(p):
    w, h = map(int, subprocess.run(["identify", "-format", "%w %h", p], capture_output=True, text=True).stdout.split())
    raw = subprocess.run(["convert", p, "-depth", "8", "rgb:-"], capture_output=True).stdout
    return np.frombuffer(raw, np.uint8).reshape(h, w, 3).astype(int)


def read_exr(path):
    """Minimal reader for hm_render's --exr output: scanline, HALF channels, ZIP (16 lines) or none."""
    b = open(path, "rb").read()
    assert b[:4] == b"\x76\x2f\x31\x01"
    p = 8; attrs = {}
    while b[p] != 0:
        n = b.index(b"\0", p); name = b[p:n].decode(); p = n + 1
        n = b.index(b"\0", p); typ = b[p:n].decode(); p = n + 1
        size = struct.unpack_from("<i", b, p)[0]; p += 4
        attrs[name] = (typ, b[p:p + size]); p += size
    p += 1
    chl = attrs["channels"][1]; chans = []; q = 0
    while chl[q] != 0:
        n = chl.index(b"\0", q); nm = chl[q:n].decode(); q = n + 1
        pt = struct.unpack_from("<i", chl, q)[0]; q += 16; chans.append((nm, pt))
    assert all(pt == 1 for _, pt in chans), "HALF only"
    comp = attrs["compression"][1][0]
    x0, y0, x1, y1 = struct.unpack("<4i", attrs["dataWindow"][1]); w, h = x1 - x0 + 1, y1 - y0 + 1
    lines = {0: 1, 2: 1, 3: 16}[comp]
    nblocks = (h + lines - 1) // lines
    offsets = struct.unpack_from("<%dQ" % nblocks, b, p)
    img = {nm: np.zeros((h, w), np.float32) for nm, _ in chans}
    for off in offsets:
        y, size = struct.unpack_from("<ii", b, off); data = b[off + 8: off + 8 + size]
        n = min(lines, y1 + 1 - y)
        if comp == 3 and size < n * w * 2 * len(chans):
            t = np.frombuffer(zlib.decompress(data), np.uint8).astype(np.int32)
            t = np.cumsum(np.concatenate([t[:1], t[1:] - 128])) & 0xFF
            t = t.astype(np.uint8); half = (len(t) + 1) // 2
            raw = np.empty_like(t); raw[0::2] = t[:half]; raw[1::2] = t[half:]
        else:
            raw = np.frombuffer(data, np.uint8)
        v = np.frombuffer(raw.tobytes(), np.float16).reshape(n, len(chans), w)
        for ci, (nm, _) in enumerate(chans): img[nm][y - y0:y - y0 + n] = v[:, ci]
    return img
