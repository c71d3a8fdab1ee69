#!/usr/bin/env python3
"""journal_flip.py IN OUT WHICH: a copy of the campaign journal IN with one bit flipped.
WHICH: 'header' (the file magic), 'meta' (the first record, the campaign's identity),
'row:K' (the K-th row record's payload), 'last' (the last record's payload)."""
import struct
import sys


def records(b):
    off, out = 8, []
    while off + 32 <= len(b):
        magic, typ, index, zero, n = struct.unpack_from("<IIiIQ", b, off)
        if magic != 0x4A524344 or off + 24 + n + 8 > len(b):
            break
        out.append((off, typ, index, n))
        off += 24 + n + 8
    return out


def main():
    src, dst, which = sys.argv[1:4]
    b = bytearray(open(src, "rb").read())
    recs = records(b)
    if which == "header":
        at = 3
    elif which == "meta":
        at = recs[0][0] + 24 + recs[0][3] // 2
    elif which.startswith("row:"):
        rows = [r for r in recs if r[1] == 2]
        r = rows[int(which[4:])]
        at = r[0] + 24 + r[3] // 2
    elif which == "last":
        at = recs[-1][0] + 24 + recs[-1][3] // 2
    else:
        sys.exit("unknown WHICH " + which)
    b[at] ^= 0x10
    open(dst, "wb").write(b)
    print(sum(1 for r in recs if r[1] == 2))  # rows in the journal


main()
