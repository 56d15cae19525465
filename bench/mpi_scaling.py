#!/usr/bin/env python3
"""Distributed precompute on this machine (docs/distributed.md): strong scaling (1 vs N ranks, same
scene, settings and threads per rank, time ratio per stage) and the exchanged volume against
building size.

  bench/mpi_scaling.py --precompute build-mpi/precompute/ca-precompute \\
      --examples build-mpi/common/ca-examples [--ranks 2] [--threads 1] [--repeat 3] \\
      [--preset draft] [--strong storey-20] [--variant ''] [--variant '--exact-bounces 1'] \\
      [--storeys 1,4,20] [--json out.json]

Rank scaling is measured at equal threads per rank (--threads, default 1, passed to every
run): without it ca-precompute gives one rank all hardware threads and N ranks a share each,
which compares threads with threads, not ranks with ranks. Runs are interleaved (1 rank,
N ranks, 1 rank, ...) and each number is the median of --repeat runs; an N-rank stage time is
its slowest rank's. Wall seconds are what the target is about; CPU seconds (user + system of
the process) show the work a rank did, and wall / CPU is the share of a core it got: on a
machine that other jobs share, a low share caps the wall ratio whatever the split. The
1-minute load average before each run is printed beside the numbers.

Reads ca-precompute's --report JSON ("stage_seconds", "stage_cpu_seconds", "ranks"). Nothing
is asserted (the numbers depend on the machine)."""
import argparse, json, os, shutil, statistics, subprocess, sys, tempfile, time

RAY_STAGES = ("direct_light_s", "form_factors_s")


def load_average():
    with open("/proc/loadavg") as f:
        return float(f.read().split()[0])


def run(a, scene, ranks, out, extra):
    report = out + ".json"
    cmd = ["mpirun", "-n", str(ranks), "--oversubscribe"]
    if os.geteuid() == 0:
        cmd.append("--allow-run-as-root")
    cmd += [a.precompute, scene, "--preset", a.preset, "--threads", str(a.threads), "-q",
            "-o", out, "--report", report] + extra
    load = load_average()
    start = time.monotonic()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    wall = time.monotonic() - start
    with open(report) as f:
        r = json.load(f)
    os.remove(out)
    r["bench"] = {"load_before": load, "command_wall_s": wall, "ranks": ranks}
    return r


def stage_times(r, key):
    """Per stage: the seconds of a one-process run, or the slowest rank's; plus the sums.
    NaN where the report has no such times (older builds report no CPU seconds)."""
    ranks = r.get("ranks") or [r]
    if key not in r:
        return {s: float("nan") for s in list(r["stage_seconds"]) + ["ray casting", "all stages"]}
    t = {s: max(x[key][s] for x in ranks) for s in r[key]}
    t["ray casting"] = max(sum(x[key][s] for s in RAY_STAGES) for x in ranks)
    t["all stages"] = max(sum(x[key].values()) for x in ranks)
    return t


def strong_scaling(a, scene, extra, work):
    ones, manys = [], []
    for k in range(a.repeat):
        ones.append(run(a, scene, 1, os.path.join(work, "one.h5"), extra))
        manys.append(run(a, scene, a.ranks, os.path.join(work, "many.h5"), extra))
    med = lambda runs, key: {s: statistics.median(stage_times(r, key)[s] for r in runs)
                             for s in stage_times(runs[0], key)}
    w1, wn = med(ones, "stage_seconds"), med(manys, "stage_seconds")
    c1, cn = med(ones, "stage_cpu_seconds"), med(manys, "stage_cpu_seconds")
    cmd1 = statistics.median(r["bench"]["command_wall_s"] for r in ones)
    cmdn = statistics.median(r["bench"]["command_wall_s"] for r in manys)
    ratio = lambda x, y: x / y if x >= 0.01 and y >= 0.01 else float("nan")  # nan: too short to compare
    n = a.ranks
    print(f"Strong scaling: {scene} {' '.join(extra)}, preset {a.preset}, {ones[0]['patches']} patches, "
          f"{a.threads} thread(s) per rank, median of {a.repeat}")
    loads = lambda runs: ", ".join(f"{r['bench']['load_before']:.1f}" for r in runs)
    print(f"  load (1 min) before the 1-rank runs: {loads(ones)}; before the {n}-rank runs: {loads(manys)}")
    print(f"  {'stage':<14}{'1 rank s':>10}{f'{n} ranks s':>11}{'ratio':>7}{'1 rank cpu':>12}"
          f"{f'{n} ranks cpu':>13}{'ratio':>7}{'core share 1/' + str(n):>17}")
    for s in w1:
        print(f"  {s.removesuffix('_s'):<14}{w1[s]:>10.2f}{wn[s]:>11.2f}{ratio(w1[s], wn[s]):>7.2f}"
              f"{c1[s]:>12.2f}{cn[s]:>13.2f}{ratio(c1[s], cn[s]):>7.2f}"
              f"{ratio(c1[s], w1[s]):>11.2f} /{ratio(cn[s], wn[s]):>4.2f}")
    print(f"  {'command wall':<14}{cmd1:>10.2f}{cmdn:>11.2f}{ratio(cmd1, cmdn):>7.2f}   (startup and file write included)")
    last = manys[-1]["ranks"]
    if "exchange_transfer_seconds" in last[0]:
        print(f"  {n} ranks (last run): patches " + ", ".join(str(x["patches"]) for x in last) +
              "; rays " + ", ".join(f"{x['rays'] / 1e6:.2f} M (estimated {x['estimated_rays'] / 1e6:.2f} M)"
                                   for x in last) +
              "; fetch s " + ", ".join(f"{x['exchange_fetch_seconds']:.2f} (transfer {x['exchange_transfer_seconds']:.2f})"
                                      for x in last) +
              "; peak MB " + ", ".join(f"{x['peak_memory_bytes'] / 1e6:.0f}" for x in last) +
              f" (1 rank {ones[-1]['peak_memory_bytes'] / 1e6:.0f})")
    print()
    return {"scene": scene, "extra": extra, "one": ones, "many": manys}


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--precompute", required=True)
    p.add_argument("--examples", required=True, help="ca-examples binary (writes the storeys)")
    p.add_argument("--ranks", type=int, default=2)
    p.add_argument("--threads", type=int, default=1, help="threads per rank, in every run (default 1)")
    p.add_argument("--repeat", type=int, default=3, help="runs per configuration; medians are printed")
    p.add_argument("--preset", default="draft")
    p.add_argument("--strong", default="storey-20",
                   help="strong-scaling scene: storey-N (generated) or a scene.json")
    p.add_argument("--variant", action="append",
                   help="extra ca-precompute flags of one strong-scaling configuration (repeatable; "
                        "default: '' and '--exact-bounces 1', whose 3 symbolic bounces exercise the exchange)")
    p.add_argument("--storeys", default="1,4,20", help="rooms per generated storey (exchange volume table)")
    p.add_argument("--extra", default="", help="more ca-precompute flags for every run")
    p.add_argument("--json", help="also write every run's report here")
    a = p.parse_args()
    variants = a.variant if a.variant is not None else ["", "--exact-bounces 1"]
    extra = a.extra.split()
    work = tempfile.mkdtemp(prefix="ca-mpi-bench-")

    def scene_of(name):
        if not name.startswith("storey-"):
            return name
        subprocess.run([a.examples, "--storey", name.split("-")[1], work], check=True, stdout=subprocess.DEVNULL)
        return os.path.join(work, name, "scene.json")

    results = {"strong": [], "volume": []}
    strong = scene_of(a.strong)
    for v in variants:
        results["strong"].append(strong_scaling(a, strong, extra + v.split(), work))

    print(f"Exchange volume vs building size ({a.ranks} ranks, preset {a.preset} {' '.join(extra + variants[-1].split())})")
    print(f"{'scene':<14}{'patches':>9}{'remote read':>13}{'fraction':>10}{'MB sent':>10}{'MB/bounce':>11}{'terms':>12}")
    window_room = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "examples", "window-room", "scene.json")
    scenes = [("window-room", window_room)] + [(f"storey-{n}", scene_of(f"storey-{n}"))
                                                for n in (int(s) for s in a.storeys.split(",") if s)]
    for name, scene in scenes:
        r = run(a, scene, a.ranks, os.path.join(work, "volume.h5"), extra + variants[-1].split())
        results["volume"].append({"scene": name, "report": r})
        remote = sum(x["remote_patches_read"] for x in r["ranks"])
        sent = sum(x["exchange_bytes_sent"] for x in r["ranks"]) / 1e6
        bounces = max(1, r["bounces"])
        print(f"{name:<14}{r['patches']:>9}{remote:>13}{remote / max(1, r['patches']):>10.3f}"
              f"{sent:>10.2f}{sent / bounces:>11.2f}{r['terms_per_patch']['total']:>12}")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(results, f, indent=1)
    shutil.rmtree(work)


if __name__ == "__main__":
    sys.exit(main())
