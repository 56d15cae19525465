#!/usr/bin/env python3
"""Corrupted copies of a model file through ca-eval: how each one ends.

Makes N damaged copies of one .h5 file (random byte flips, truncations, NaN written over
float data), runs `ca-eval COPY --out patches.csv --sensors sensors.csv` on each with a time
limit, and tables the outcomes:

  refused    exit 1 with one "ca-eval: FILE: ..." message (the target: every copy)
  harmless   exit 0, every number in the CSVs finite (the damage changed nothing checked)
  NaN        exit 0 with a NaN or infinity in a CSV
  internal   exit 2 (an internal error)
  crash      killed by a signal (or any other exit code)
  hang       still running after the time limit

Usage: bench/corrupt_model.py --eval build/common/ca-eval --model room.h5 [--count 1000]
       [--seed 1] [--timeout 10] [--work DIR] [--keep]
The byte flips and truncations damage the file as written. NaN and infinity are written over
float data of an uncompressed, contiguous copy made with h5repack (it has no data checksums,
so the values reach the reader's checks); the offsets come from `h5ls -r -va`.
"""
import argparse
import collections
import math
import os
import random
import re
import shutil
import subprocess
import sys
import tempfile
import time


def float_regions(h5ls, path):
    """(offset, bytes, element size) of every contiguous float dataset of `path`."""
    text = subprocess.run([h5ls, "-r", "-va", path], capture_output=True, text=True).stdout
    regions = []
    for block in re.split(r"\n(?=/)", text):
        kind = re.search(r"Type:\s+native (float|double)|IEEE (32|64)-bit", block)
        address = re.search(r"Address:\s+(\d+)", block)
        storage = re.search(r"Storage:\s+(\d+) logical bytes, (\d+) allocated bytes", block)
        if not (kind and address and storage):
            continue
        size = 4 if ("float" == kind.group(1) or kind.group(2) == "32") else 8
        allocated = int(storage.group(2))
        if allocated >= size:
            regions.append((int(address.group(1)), allocated, size))
    return regions


def damage(kind, data, rng, regions):
    data = bytearray(data)
    if kind == "flip":
        for _ in range(rng.choice([1, 1, 1, 2, 4, 8])):
            at = rng.randrange(len(data))
            data[at] ^= rng.choice([0x01, 0x02, 0x10, 0x80, 0xFF, rng.randrange(1, 256)])
        return bytes(data), ""
    if kind == "truncate":
        return bytes(data[: rng.randrange(len(data))]), ""
    offset, size, element = rng.choice(regions)
    at = offset + element * rng.randrange(size // element)
    nan = {4: b"\x00\x00\xc0\x7f", 8: b"\x00\x00\x00\x00\x00\x00\xf8\x7f"}[element]
    inf = {4: b"\x00\x00\x80\x7f", 8: b"\x00\x00\x00\x00\x00\x00\xf0\x7f"}[element]
    data[at : at + element] = rng.choice([nan, inf])
    return bytes(data), ""


def csv_finite(paths):
    for p in paths:
        if not os.path.exists(p):
            continue
        with open(p) as f:
            next(f, None)
            for line in f:
                for field in line.rstrip("\n").split(","):
                    try:
                        if not math.isfinite(float(field)):
                            return False
                    except ValueError:
                        pass
    return True


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--eval", required=True, help="the ca-eval executable")
    ap.add_argument("--model", required=True, help="a model file (.h5) that ca-eval reads")
    ap.add_argument("--count", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--timeout", type=float, default=10.0)
    ap.add_argument("--work", default=None, help="folder for the copies (default: a temp dir)")
    ap.add_argument("--h5repack", default=shutil.which("h5repack") or "h5repack")
    ap.add_argument("--h5ls", default=shutil.which("h5ls") or "h5ls")
    ap.add_argument("--keep", action="store_true", help="keep the copies that were not refused")
    args = ap.parse_args()

    work = args.work or tempfile.mkdtemp(prefix="ca-corrupt-")
    os.makedirs(work, exist_ok=True)
    clean = subprocess.run([args.eval, args.model], capture_output=True, text=True)
    if clean.returncode != 0:
        sys.exit("corrupt_model: ca-eval fails on the undamaged file: " + clean.stderr)
    plain = os.path.join(work, "plain.h5")
    # Uncompressed and contiguous (no Fletcher-32: the NaN reaches the value checks), with the
    # same checksummed metadata format.
    subprocess.run([args.h5repack, "--low=2", "--high=2", "-f", "NONE", "-l", "CONTI", args.model,
                    plain], check=True)
    regions = float_regions(args.h5ls, plain)
    if not regions:
        sys.exit("corrupt_model: found no float datasets in " + plain)
    sources = {"flip": open(args.model, "rb").read(), "truncate": open(args.model, "rb").read(),
               "nan": open(plain, "rb").read()}

    rng = random.Random(args.seed)
    outcomes = collections.Counter()
    by_kind = collections.defaultdict(collections.Counter)
    examples = {}
    slowest = 0.0
    started = time.time()
    for i in range(args.count):
        kind = ("flip", "truncate", "nan")[i % 3]
        data, _ = damage(kind, sources[kind], rng, regions)
        copy = os.path.join(work, "copy-%d.h5" % i)
        with open(copy, "wb") as f:
            f.write(data)
        out = [os.path.join(work, "p.csv"), os.path.join(work, "s.csv")]
        for p in out:
            if os.path.exists(p):
                os.remove(p)
        t0 = time.time()
        try:
            r = subprocess.run([args.eval, copy, "--out", out[0], "--sensors", out[1]],
                               capture_output=True, text=True, timeout=args.timeout)
            code, err = r.returncode, r.stderr
        except subprocess.TimeoutExpired:
            code, err = None, ""
        slowest = max(slowest, time.time() - t0)
        if code is None:
            outcome = "hang"
        elif code == 1 and err.startswith("ca-eval: " + copy):
            outcome = "refused"
        elif code == 0:
            outcome = "harmless" if csv_finite(out) else "NaN"
        elif code == 2:
            outcome = "internal"
        else:
            outcome = "crash"
        outcomes[outcome] += 1
        by_kind[kind][outcome] += 1
        examples.setdefault((kind, outcome), (i, err.strip().splitlines()[-1:] if err else ""))
        if outcome == "refused" or not args.keep:
            os.remove(copy)

    names = ["refused", "harmless", "NaN", "internal", "crash", "hang"]
    print("%d corrupted copies of %s (seed %d, limit %g s), %.0f s, slowest run %.2f s\n"
          % (args.count, args.model, args.seed, args.timeout, time.time() - started, slowest))
    print("| damage | copies | " + " | ".join(names) + " |")
    print("|---|---:|" + "---:|" * len(names))
    for kind in ("flip", "truncate", "nan"):
        c = by_kind[kind]
        print("| %s | %d | %s |" % (kind, sum(c.values()), " | ".join(str(c[n]) for n in names)))
    total = sum(outcomes.values())
    print("| all | %d | %s |" % (total, " | ".join(str(outcomes[n]) for n in names)))
    print("\nrefused with a message: %.1f %%" % (100.0 * outcomes["refused"] / max(1, total)))
    for (kind, outcome), (i, msg) in sorted(examples.items()):
        if outcome != "refused":
            print("example %s/%s: copy %d %s" % (kind, outcome, i, msg))
    bad = outcomes["NaN"] + outcomes["internal"] + outcomes["crash"] + outcomes["hang"]
    if not args.work:
        shutil.rmtree(work, ignore_errors=True)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
