#!/usr/bin/env python3
"""Checks one real-input run (see .ci/real_input): the JSON lines an example printed with
--input-report and its two screenshots. Fails unless the pressed forearm was selected, turned
by more than 10 degrees the way eq. 10 turns it for the pointer's drag (axis within 25
degrees), stayed paused, and its pixels moved (more than 4x what changed at the head).

usage: input_check.py DIR   (DIR holds out.jsonl, before.png, after.png)
"""
import json
import struct
import sys
import zlib


def read_png(path):
    """8-bit RGB/RGBA, non-interlaced PNG -> (width, height, channels, rows of bytes)."""
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError(f"{path}: not a PNG")
    pos, idat, header = 8, b"", None
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos : pos + 4])
        kind = data[pos + 4 : pos + 8]
        body = data[pos + 8 : pos + 8 + length]
        pos += 12 + length
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        elif kind == b"IEND":
            break
    width, height, depth, colour, _, _, interlace = header
    if depth != 8 or colour not in (2, 6) or interlace:
        raise ValueError(f"{path}: unsupported PNG (depth {depth}, colour {colour})")
    channels = 3 if colour == 2 else 4
    raw = zlib.decompress(idat)
    stride = width * channels
    rows, previous, i = [], bytearray(stride), 0
    for _ in range(height):
        kind, line = raw[i], bytearray(raw[i + 1 : i + 1 + stride])
        i += 1 + stride
        for x in range(stride):
            a = line[x - channels] if x >= channels else 0
            b = previous[x]
            c = previous[x - channels] if x >= channels else 0
            if kind == 1:
                line[x] = (line[x] + a) & 255
            elif kind == 2:
                line[x] = (line[x] + b) & 255
            elif kind == 3:
                line[x] = (line[x] + (a + b) // 2) & 255
            elif kind == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                line[x] = (line[x] + pred) & 255
        rows.append(line)
        previous = line
    return width, height, channels, rows


def change_along(before, after, a, b, radius=4, samples=5):
    """Mean of `change` at `samples` points from a to b."""
    points = [[a[k] + (b[k] - a[k]) * i / (samples - 1) for k in range(2)] for i in range(samples)]
    return sum(change(before, after, p, radius) for p in points) / samples


def change(before, after, at, radius=5):
    """Mean absolute RGB difference of the two pictures in a square round `at`."""
    w, h, ch, rows_a = before
    _, _, ch_b, rows_b = after
    x0, y0 = int(round(at[0])), int(round(at[1]))
    total, n = 0, 0
    for y in range(max(0, y0 - radius), min(h, y0 + radius + 1)):
        for x in range(max(0, x0 - radius), min(w, x0 + radius + 1)):
            for k in range(3):
                total += abs(rows_a[y][x * ch + k] - rows_b[y][x * ch_b + k])
                n += 1
    return total / max(n, 1)


def mid(a, b):
    return [(a[0] + b[0]) / 2, (a[1] + b[1]) / 2]


def main(folder):
    events = {}
    for line in open(f"{folder}/out.jsonl"):
        line = line.strip()
        if line.startswith("{"):
            event = json.loads(line)
            events[event.get("event", "screenshot")] = event
    failures = []
    for needed in ("ready", "paused", "dragged"):
        if needed not in events:
            failures.append(f"no {needed!r} line")
    if failures:
        return failures, {}
    paused, dragged = events["paused"], events["dragged"]
    drag = [paused["to"][0] - paused["press"][0], paused["to"][1] - paused["press"][1]]
    moved = [dragged["hand_after"][i] - dragged["hand_before"][i] for i in range(2)]
    along = (moved[0] * drag[0] + moved[1] * drag[1]) / max(1e-6, (drag[0] ** 2 + drag[1] ** 2) ** 0.5)
    before, after = read_png(f"{folder}/before.png"), read_png(f"{folder}/after.png")
    figures = {
        "selected": dragged["selected"],
        "turned_degrees": dragged["turned_degrees"],
        "euler_before": dragged["euler_before"],
        "euler_after": dragged["euler_after"],
        "paused": dragged["paused"],
        "drag_px": dragged["drag_px"],
        "eq10_degrees": dragged["eq10_degrees"],
        "eq10_axis_agreement": dragged["eq10_axis_agreement"],
        "hand_moved_px_along_drag": round(along, 1),
        # The outer half of the forearm, before and after (the elbow end hardly moves).
        "pixels_changed_where_it_was": round(change_along(before, after, mid(paused["elbow"], dragged["hand_before"]), dragged["hand_before"]), 1),
        "pixels_changed_where_it_is": round(change_along(before, after, mid(dragged["elbow"], dragged["hand_after"]), dragged["hand_after"]), 1),
        "pixels_changed_at_head": round(change(before, after, dragged["still"]), 1),
    }
    if dragged["selected"] != paused["joint"]:
        failures.append(f"selected {dragged['selected']!r}, pressed on {paused['joint']!r}")
    if not dragged["turned_degrees"] > 10.0:
        failures.append(f"the joint turned {dragged['turned_degrees']} degrees, not > 10")
    if not dragged["paused"]:
        failures.append("the clip resumed by itself")
    if not dragged["eq10_axis_agreement"] > 0.9:
        failures.append(f"turned about another axis than eq. 10's: cos {dragged['eq10_axis_agreement']}")
    old, new, still = (
        figures["pixels_changed_where_it_was"],
        figures["pixels_changed_where_it_is"],
        figures["pixels_changed_at_head"],
    )
    if not ((old + new) / 2 > 8.0 and min(old, new) > 4.0 * still + 2.0):
        failures.append(f"the limb's pixels did not move: {old}, {new} vs {still} at the head")
    return failures, figures


if __name__ == "__main__":
    failures, figures = main(sys.argv[1])
    print(json.dumps(figures))
    for f in failures:
        print(f"real input: {f}", file=sys.stderr)
    sys.exit(1 if failures else 0)
