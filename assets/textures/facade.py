# Writes assets/textures/facade.png: one storey of a facade (128x128, repeats in u and v):
# a light wall with a recessed window of four panes and a sill. Generated, no source image.
import struct, zlib
W = H = 128
def px(x, y):
    wall = (214, 208, 196)
    u, v = x / W, y / H
    # window 22%..78% wide, 20%..78% tall; frame 3 px; mullions
    if 0.22 <= u <= 0.78 and 0.20 <= v <= 0.78:
        fx = min(abs(u - 0.22), abs(u - 0.78)) * W
        fy = min(abs(v - 0.20), abs(v - 0.78)) * H
        if fx < 3 or fy < 3 or abs(u - 0.5) * W < 1.5 or abs(v - 0.47) * H < 1.5:
            return (92, 88, 82)
        # glass: sky reflection darker at the bottom
        t = (v - 0.20) / 0.58
        return (int(120 - 50 * t), int(146 - 50 * t), int(170 - 40 * t))
    if 0.20 <= u <= 0.80 and 0.78 < v <= 0.82:
        return (176, 170, 160)  # sill
    if v > 0.96:
        return (190, 184, 172)  # storey band
    return wall
rows = b"".join(b"\x00" + bytes(c for x in range(W) for c in px(x, y)) for y in range(H))
def chunk(t, d):
    return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", W, H, 8, 2, 0, 0, 0)) + chunk(b"IDAT", zlib.compress(rows, 9)) + chunk(b"IEND", b"")
open("assets/textures/facade.png", "wb").write(png)
