"""Draw the warehouse of a spec: cells, racks, each robot's task and paths.

    python examples/render_grid.py [SPEC] [OUT.svg|OUT.png|OUT.pdf]

Defaults: ``specs/paper_case_study.des`` and ``grid.svg``.  The picture is
the paper's Figs. 3, 4 and 6 in one: numbered cells, racks in black, the
waiting area 0 above and the delivery 71 below, each robot's start (S),
item (I), goal (G) and shortest-path region in its own colour.
"""

import sys
from pathlib import Path

import lookahead_dsl as la

ROOT = Path(__file__).resolve().parent.parent


def main():
    spec = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "specs" / "paper_case_study.des"
    out = Path(sys.argv[2]) if len(sys.argv) > 2 else Path("grid.svg")
    model = la.load(str(spec))
    robots = la.robot_models(model)
    out.write_bytes(la.render_grid(model, robots, out.suffix.lstrip(".") or "svg"))
    cells = sorted({c for rm in robots for c in rm.cells if 0 < c <= model.warehouse.rows * model.warehouse.cols})
    print(f"wrote {out}: {len(robots)} robots, {len(cells)} cells on their paths")
    return 0


if __name__ == "__main__":
    sys.exit(main())
