#!/usr/bin/env python3
"""Compares two dfc checkpoints (common/checkpoint/checkpoint.proto behind the 20-byte header of
checkpoint_io.cc) for tests/bench/same_results.sh: every field of the training state byte for
byte (step, tensors, counters, rng state), the config text byte for byte once the fields a newer
binary records and an older one leaves out are dropped from both, and, where the new checkpoint
records its numerics (fields 8-10, since matmul_precision), that it ran fp32.

Usage: same_checkpoint.py OLD.pb NEW.pb   exit 0 when the training state is the same."""
import sys

HEADER = 20
# Top-level fields: 1 version, 2 step, 3 config_text, 4 tensors, 5 counters, 6 rng_state,
# 7 created_by, 8-10 the numerics record (matmul_precision requested / effective, kernel set).
STATE = (2, 4, 5, 6)
# Config lines an older binary does not write (its default is the same).
NEW_CONFIG_LINES = ('matmul_precision: "fp32"',)


def varint(b, i):
    v = s = 0
    while True:
        c = b[i]
        i += 1
        v |= (c & 0x7F) << s
        s += 7
        if c < 0x80:
            return v, i


def fields(path):
    data = open(path, "rb").read()
    if data[:8] != b"DFCCKPT1":
        sys.exit(f"{path}: not a dfc checkpoint")
    b, i, out = data[HEADER:], 0, {}
    while i < len(b):
        key, i = varint(b, i)
        num, wire = key >> 3, key & 7
        if wire == 0:
            v, i = varint(b, i)
            val = v.to_bytes(10, "little")
        elif wire == 2:
            n, i = varint(b, i)
            val, i = b[i:i + n], i + n
        elif wire == 5:
            val, i = b[i:i + 4], i + 4
        elif wire == 1:
            val, i = b[i:i + 8], i + 8
        else:
            sys.exit(f"{path}: unexpected wire type {wire}")
        out.setdefault(num, []).append(val)
    return out


def config(f):
    text = b"".join(f.get(3, [])).decode()
    return [l for l in text.splitlines() if l.strip() not in NEW_CONFIG_LINES]


old, new = fields(sys.argv[1]), fields(sys.argv[2])
ok = True
for num in STATE:
    if old.get(num) != new.get(num):
        print(f"field {num} differs", file=sys.stderr)
        ok = False
if config(old) != config(new):
    print("config text differs", file=sys.stderr)
    ok = False
if 9 in new and new[9] != [b"fp32"]:
    print(f"the new checkpoint ran {new[9]}, not fp32", file=sys.stderr)
    ok = False
sys.exit(0 if ok else 1)
