#!/usr/bin/env python3
"""Are two benchmark runs the same episode for episode? For refactors that must not change
behaviour: run `orchard-nav bench` with the same scenarios, seeds and configurations before and
after, then

    python3 scripts/compare_episodes.py BEFORE_DIR AFTER_DIR

Every episodes.jsonl below each folder is read; episodes are matched by (folder, configuration,
seed) and every per-episode figure is compared exactly, except the wall-clock ones (decision
times, wall and CPU seconds). Exit status 0 when all are equal, 1 otherwise (the first
differences are printed).
"""
import json
import pathlib
import sys

#: Figures measured in wall-clock time: they differ from run to run by themselves.
WALL_CLOCK = ("decision_ms", "decision_ms_median", "decision_ms_p99", "wall_s", "cpu_s")


def load(root):
    rows = {}
    for path in sorted(pathlib.Path(root).rglob("episodes.jsonl")):
        folder = str(path.parent.relative_to(root))
        for line in path.read_text().splitlines():
            if line.strip():
                r = json.loads(line)
                rows[(folder, r["config"], r["seed"])] = r
    return rows


def figures(row):
    out = {k: v for k, v in row.items() if k not in WALL_CLOCK and k != "figures"}
    out.update({f"figures.{k}": v for k, v in row.get("figures", {}).items() if k not in WALL_CLOCK})
    return out


def main(before, after):
    a, b = load(before), load(after)
    if a.keys() != b.keys():
        print("episodes differ:", sorted(set(a) ^ set(b), key=str))
        return 1
    compared, differing = 0, []
    for key in sorted(a, key=str):
        fa, fb = figures(a[key]), figures(b[key])
        for name in sorted(set(fa) | set(fb)):
            compared += 1
            if fa.get(name) != fb.get(name):
                differing.append((key, name, fa.get(name), fb.get(name)))
    per_run = {}
    for folder, config, seed in a:
        per_run.setdefault((folder, config), []).append(seed)
    for (folder, config), seeds in sorted(per_run.items()):
        print(f"{folder} {config}: seeds {sorted(seeds)}")
    print(f"{len(a)} episodes, {compared} figures compared, {len(differing)} differ")
    for d in differing[:20]:
        print("  differs:", d)
    return 1 if differing else 0


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    sys.exit(main(sys.argv[1], sys.argv[2]))
