"""Both methods over data seeds, from the files ``reproduce --method both`` wrote (issue 13).

    for S in 0 1 2 3 4 5; do
      python -m discrete_actions simulate --seed $S --out /tmp/s2_$S.npz
      python -m discrete_actions reproduce --data /tmp/s2_$S.npz --method both --out /tmp/s2_out_$S
    done
    python benchmarks/methods_seeds.py /tmp/s2_out_{0..5}

Prints one Markdown row per (seed, method): actions, distinct motion names, mean experience
purity and mean recall against the world's true motion (over the actions that have them),
and how many actions survive Holm and BH across the tested centroids (actions.json, schema 2).
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

METHODS = ("paper", "all-centroids")


def _mean(xs: list) -> str:
    xs = [x for x in xs if x is not None and not math.isnan(x)]
    return f"{sum(xs) / len(xs):.2f}" if xs else "n/a"


def rows(dirs: list[Path]) -> list[str]:
    out = [
        "| data seed | method | actions | distinct names | names | mean exp. purity | mean recall | Holm | BH |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for d in dirs:
        for m in METHODS:
            doc = json.loads((d / m / "actions.json").read_text())
            if doc.get("schema") != "discrete-actions/actions/2":
                raise SystemExit(f"{d / m / 'actions.json'}: not an actions.json of schema 2")
            acts = doc["actions"]
            names = sorted({a["label"] for a in acts})
            seed = doc["config"].get("data", str(d))
            out.append(
                f"| {seed} | {m} | {len(acts)} | {len(names)} | {', '.join(names) or '-'} "
                f"| {_mean([a['experience_purity'] for a in acts])} | {_mean([a['recall'] for a in acts])} "
                f"| {sum(a['survives_holm'] for a in acts)} | {sum(a['survives_bh'] for a in acts)} |"
            )
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dirs", nargs="+", type=Path, help="reproduce --method both output folders")
    print("\n".join(rows(parser.parse_args().dirs)))


if __name__ == "__main__":
    main()
