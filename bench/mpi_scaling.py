#!/usr/bin/env python3
"""Distributed precompute on this machine (design §7): strong scaling (1 vs N ranks, same
scene and settings, time ratio per stage) and the exchanged volume against building size.

  bench/mpi_scaling.py --precompute build-mpi/precompute/ca-precompute \
      --examples build-mpi/common/ca-examples [--ranks 2] [--preset draft] [--storeys 1,4,20]

Runs ca-precompute under mpirun and reads its --report JSON ("stage_seconds", "ranks").
Prints two tables; nothing is asserted (the numbers depend on the machine)."""
import argparse, json, os, shutil, subprocess, sys, tempfile

def run(precompute, scene, ranks, preset, out, extra):
    report = out + ".json"
    cmd = ["mpirun", "-n", str(ranks), "--oversubscribe"]
    if os.geteuid() == 0:
        cmd.append("--allow-run-as-root")
    cmd += [precompute, scene, "--preset", preset, "-q", "-o", out, "--report", report] + extra
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    with open(report) as f:
        return json.load(f)

def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--precompute", required=True)
    p.add_argument("--examples", required=True, help="ca-examples binary (writes the storeys)")
    p.add_argument("--ranks", type=int, default=2)
    p.add_argument("--preset", default="draft")
    p.add_argument("--scene", default=os.path.join(os.path.dirname(__file__), "..", "examples", "window-room", "scene.json"))
    p.add_argument("--storeys", default="1,4,20", help="rooms per generated storey")
    p.add_argument("--extra", default="", help="more ca-precompute flags")
    a = p.parse_args()
    extra = a.extra.split()
    work = tempfile.mkdtemp(prefix="ca-mpi-bench-")

    one = run(a.precompute, a.scene, 1, a.preset, os.path.join(work, "one.h5"), extra)
    many = run(a.precompute, a.scene, a.ranks, a.preset, os.path.join(work, "many.h5"), extra)
    print(f"Strong scaling: {a.scene}, preset {a.preset}, {one['patches']} patches")
    print(f"{'stage':<16}{'1 rank s':>10}{str(a.ranks) + ' ranks s':>12}{'ratio':>8}   (N ranks: slowest rank)")
    stages = one["stage_seconds"]
    total1 = totaln = 0.0
    for key in stages:
        t1 = stages[key]
        tn = max(r["stage_seconds"][key] for r in many["ranks"])
        total1 += t1
        totaln += tn
        print(f"{key[:-2]:<16}{t1:>10.3f}{tn:>12.3f}{(t1 / tn if tn > 0 else 0):>8.2f}")
    print(f"{'total':<16}{total1:>10.3f}{totaln:>12.3f}{total1 / totaln:>8.2f}")
    print(f"peak memory per rank MB: 1 rank {one['peak_memory_bytes'] / 1e6:.0f}; "
          f"{a.ranks} ranks " + ", ".join(f"{r['peak_memory_bytes'] / 1e6:.0f}" for r in many["ranks"]))
    print()

    print(f"Exchange volume vs building size ({a.ranks} ranks, preset {a.preset})")
    print(f"{'scene':<14}{'patches':>9}{'remote read':>13}{'fraction':>10}{'MB sent':>10}{'MB/bounce':>11}{'terms':>12}")
    rows = [("window-room", many)]
    for n in [int(s) for s in a.storeys.split(",") if s]:
        subprocess.run([a.examples, "--storey", str(n), work], check=True, stdout=subprocess.DEVNULL)
        scene = os.path.join(work, f"storey-{n}", "scene.json")
        rows.append((f"storey-{n}", run(a.precompute, scene, a.ranks, a.preset, os.path.join(work, f"s{n}.h5"), extra)))
    for name, r in rows:
        remote = sum(x["remote_patches_read"] for x in r["ranks"])
        sent = sum(x["exchange_bytes_sent"] for x in r["ranks"]) / 1e6
        bounces = max(1, r["bounces"])
        print(f"{name:<14}{r['patches']:>9}{remote:>13}{remote / max(1, r['patches']):>10.3f}"
              f"{sent:>10.2f}{sent / bounces:>11.2f}{r['terms_per_patch']['total']:>12}")
    shutil.rmtree(work)

if __name__ == "__main__":
    sys.exit(main())
