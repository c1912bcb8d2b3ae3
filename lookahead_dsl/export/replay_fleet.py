"""The replay page for grids too large for numbered cells (a fleet on a MovingAI map).

The SVG replay of :mod:`.replay` keys every robot's disc at every step; at
1,000 robots and 80,000 events that is 80 million keyframes.  This page
draws on a ``<canvas>`` instead: the warehouse once (free cells white,
``oneway`` lane cells tinted with an arrow per run of them, racks dark,
blocked cells grey, no cell numbers: the cell under the pointer
is named below the picture), every robot as a square in its colour at its
cell, and then each animation frame only the cells the frame's events
changed (the whole picture again after a seek).  The page embeds the trace as it is
recorded: the snapshots (every robot's cell every few events, so a seek is
one snapshot and at most that many moves) and one pair (robot, cell) per
event, so its size follows the events, not robots x events.  Playing
advances ``speed`` events per animation frame (by default the whole run
takes about a minute); space plays or pauses, the arrow keys step, the
slider seeks, ``page.html#event=500`` opens paused at event 500.

``window.replayStats`` counts the animation frames seen and the pictures
drawn, so a test can check the page keeps up with the display.  Nothing
depends on time or paths: the output is deterministic.
"""

from __future__ import annotations

import html
import json
import math
from typing import Any

from ..online.trace import Trace
from ..semantics.model import Model, Warehouse
from .lanes import lane_marks
from .palette import BLOCKED, LANE, PALETTE, RACK

MAX_CANVAS_W, MAX_CANVAS_H = 1300, 800  # 8-pixel cells on the 161 x 63 map
PLAY_SECONDS = 60  # a whole run plays in about this long at 60 frames per second

STYLE = """
body{font-family:Helvetica,Arial,sans-serif;margin:16px;color:#222}
h1{font-size:22px;margin:0 0 8px}
#controls{display:flex;gap:8px;align-items:center;margin:8px 0;max-width:1000px}
#controls button{font-size:15px;padding:4px 12px;white-space:nowrap}
#slider{flex:1}
#status{font-size:14px;white-space:nowrap}
canvas{border:1px solid #999;image-rendering:pixelated}
#outcome{margin-top:8px;font-size:14px}
"""

SCRIPT = r"""
(function(){
const d = JSON.parse(document.getElementById('replay-data').textContent);
const canvas = document.getElementById('grid'), ctx = canvas.getContext('2d');
const S = d.cell, E = d.moves.length / 2, N = d.robots.length;
const slider = document.getElementById('slider'), button = document.getElementById('play');
const status = document.getElementById('status'), here = document.getElementById('here');
const back = document.createElement('canvas'); back.width = canvas.width; back.height = canvas.height;
const bctx = back.getContext('2d');
const stats = window.replayStats = {animationFrames: 0, drawn: 0, event: 0};
bctx.fillStyle = '#fff'; bctx.fillRect(0, 0, back.width, back.height);
function cellXY(c){ const k = c - 1; return [(k % d.cols) * S, Math.floor(k / d.cols) * S]; }
function fillRuns(runs, colour){
  bctx.fillStyle = colour;
  for (let i = 0; i < runs.length; i += 2) {
    for (let c = runs[i]; c < runs[i] + runs[i + 1]; c++) { const p = cellXY(c); bctx.fillRect(p[0], p[1], S, S); }
  }
}
fillRuns(d.lanes, d.colours.lane); fillRuns(d.blocked, d.colours.blocked); fillRuns(d.racks, d.colours.rack);
if (S >= 6) {  // one arrow per run of one-way lane cells
  bctx.fillStyle = '#555'; bctx.font = S + 'px sans-serif'; bctx.textAlign = 'center'; bctx.textBaseline = 'middle';
  for (const a of d.laneArrows) bctx.fillText(a[0], a[1], a[2]);
}
const where = new Int32Array(N);  // each robot's cell, in d.robots order
const occupant = new Int32Array(d.rows * d.cols + 2);  // per grid cell: robot index + 1, 0 when free
const index = new Map(d.robots.map((r, k) => [r, k]));
const changed = new Set();  // grid cells to draw again
let at = 0, playing = true, whole = true;
function inGrid(c){ return c >= 1 && c <= d.rows * d.cols; }
function load(s){
  where.fill(-1); occupant.fill(0); whole = true;
  s[1].forEach((r, k) => { const i = index.get(r); if (i !== undefined) place(i, s[2][k]); });
}
function place(i, c){
  const old = where[i];
  if (inGrid(old) && occupant[old] === i + 1) { occupant[old] = 0; changed.add(old); }
  where[i] = c;
  if (inGrid(c)) { occupant[c] = i + 1; changed.add(c); }
}
function seek(e){
  let lo = 0, hi = d.snapshots.length - 1;  // the last snapshot at or before event e
  while (lo < hi) { const mid = (lo + hi + 1) >> 1; if (d.snapshots[mid][0] <= e) lo = mid; else hi = mid - 1; }
  load(d.snapshots[lo]);
  for (let i = d.snapshots[lo][0]; i < e; i++) apply(i);
  at = e;
}
function apply(i){
  const r = d.moves[2 * i], c = d.moves[2 * i + 1];
  if (r >= 0) place(r, c);
  const s = d.snapshotAt[i + 1];
  if (s !== undefined) load(d.snapshots[s]);
}
function paint(c){
  const p = cellXY(c), k = occupant[c];
  if (k === 0) { ctx.drawImage(back, p[0], p[1], S, S, p[0], p[1], S, S); return; }
  ctx.fillStyle = '#fff'; ctx.fillRect(p[0], p[1], S, S);
  ctx.fillStyle = d.palette[(d.robots[k - 1] - 1) % d.palette.length];
  ctx.fillRect(p[0] + 0.5, p[1] + 0.5, S - 1, S - 1);
}
function draw(){  // the whole picture after a seek, else only the cells that changed
  if (whole) {
    ctx.drawImage(back, 0, 0);
    for (let c = 1; c <= d.rows * d.cols; c++) if (occupant[c]) paint(c);
    whole = false;
  } else changed.forEach(paint);
  changed.clear();
  if (!playing || stats.drawn % 10 === 0) {  // the slider and text cost more to draw than the cells
    status.textContent = 'event ' + at + ' / ' + E; slider.value = at;
  }
  stats.drawn++; stats.event = at;
}
function step(n){ const end = Math.min(E, at + n); while (at < end) apply(at++); }
function frame(){
  stats.animationFrames++;
  if (playing) { step(d.speed); if (at >= E) setPlaying(false); }
  draw();
  requestAnimationFrame(frame);
}
function setPlaying(p){ playing = p; button.textContent = p ? '❚❚ Pause' : '▶ Play'; }
button.addEventListener('click', () => { if (!playing && at >= E) seek(0); setPlaying(!playing); });
slider.max = E;
slider.addEventListener('input', () => { setPlaying(false); seek(+slider.value); });
document.addEventListener('keydown', e => {
  if (e.key === ' ') { e.preventDefault(); button.click(); }
  if (e.key === 'ArrowRight') { setPlaying(false); step(1); }
  if (e.key === 'ArrowLeft') { setPlaying(false); seek(Math.max(0, at - 1)); }
});
canvas.addEventListener('mousemove', e => {
  const b = canvas.getBoundingClientRect();
  const col = Math.floor((e.clientX - b.left) / S), row = Math.floor((e.clientY - b.top) / S);
  here.textContent = (col >= 0 && col < d.cols && row >= 0 && row < d.rows)
    ? 'cell ' + (row * d.cols + col + 1) + ' (row ' + row + ', column ' + col + ')' : '';
});
const wanted = /event=(\d+)/.exec(location.hash);
load(d.snapshots[0]);
if (wanted) { setPlaying(false); seek(Math.min(E, +wanted[1])); }
requestAnimationFrame(frame);
})();
"""


def is_fleet_size(w: Warehouse) -> bool:
    """Whether the grid is too large for the numbered replay (the same bound
    as the overview of ``render --grid``)."""
    from .grid import PITCH
    from .grid_overview import MAX_HEIGHT, MAX_WIDTH

    return w.cols * PITCH > MAX_WIDTH or w.rows * PITCH > MAX_HEIGHT


def _lane_arrows(w: Warehouse, cell: int) -> list[list[str | float]]:
    """[arrow, x, y] in canvas pixels at the middle of each run of lane cells."""
    return [[m.arrow, (m.col + 0.5) * cell, (m.row + 0.5) * cell] for m in lane_marks(w)]


def _runs(cells: set[int]) -> list[int]:
    """Sorted cells as flat (first, length) pairs."""
    out: list[int] = []
    for c in sorted(cells):
        if out and out[-2] + out[-1] == c:
            out[-1] += 1
        else:
            out += [c, 1]
    return out


def _moves(trace: Trace, ids: list[int]) -> list[int]:
    """Per event: the index of the robot that moved (-1: none) and its new cell."""
    where = {r: k for k, r in enumerate(ids)}
    out: list[int] = []
    for e in trace.events:
        moved = e.robot is not None and e.target is not None and e.robot in where
        out += [where[e.robot], e.target] if moved else [-1, 0]  # type: ignore[index, list-item]
    return out


def _data(w: Warehouse, trace: Trace) -> dict[str, Any]:
    ids = sorted({r for s in trace.snapshots for r in s.robots} | set(trace.header.robots) | set(trace.end.robots))
    cell = max(1, min(MAX_CANVAS_W // w.cols, MAX_CANVAS_H // w.rows))
    snapshots = [[s.index, list(s.robots), list(s.cells)] for s in trace.snapshots]
    if not snapshots or snapshots[0][0] != 0:
        snapshots.insert(0, [0, list(trace.header.robots), list(trace.header.start)])
    events = len(trace.events)
    snapshots.append([events, list(trace.end.robots), list(trace.end.cells)])
    return {
        "rows": w.rows,
        "cols": w.cols,
        "cell": cell,
        "robots": ids,
        "palette": list(PALETTE),
        "colours": {"blocked": BLOCKED, "rack": RACK, "lane": LANE},
        "blocked": _runs(set(w.blocked)),
        "lanes": _runs({c for lane in w.lanes for c in lane.cells} - w.walls()),
        "laneArrows": _lane_arrows(w, cell),
        "racks": _runs(set(w.rack_cells)),
        "snapshots": snapshots,
        "snapshotAt": {str(s[0]): k for k, s in enumerate(snapshots) if s[0]},
        "moves": _moves(trace, ids),
        "speed": max(1, math.ceil(events / (PLAY_SECONDS * 60))),
    }


def script_json(data: Any) -> str:
    """``data`` as JSON that is safe inside ``<script>``: no ``<`` may start a
    tag or comment, so ``<``, ``>`` and ``&`` are written as JSON escapes."""
    text = json.dumps(data, sort_keys=True, separators=(",", ":"), ensure_ascii=False)
    return text.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")


def fleet_replay_html(model: Model, trace: Trace) -> str:
    """The canvas replay page of ``trace`` over the warehouse of ``model``."""
    w = model.warehouse
    if w is None:
        raise ValueError("the spec has no warehouse to replay on")
    data = _data(w, trace)
    name = html.escape(model.file.replace("\\", "/").split("/")[-1])
    sizes = max((max(e.sizes, default=0) for e in trace.events), default=0)
    outcome = (
        f"{trace.end.outcome}: {trace.events_fired} events, {len(data['robots'])} robots, "
        f"largest local supervisor {sizes} states"
    )
    if trace.end.reason:
        outcome += f". {trace.end.reason}"
    s = trace.header.settings_dict()
    settings = ", ".join(f"{k} {json.dumps(s[k])}" for k in sorted(s))
    width, height = w.cols * data["cell"], w.rows * data["cell"]
    return (
        '<!DOCTYPE html>\n<html><head><meta charset="utf-8"><title>lookahead replay</title>'
        f"<style>{STYLE}</style></head><body>\n<h1>Replay of {name}</h1>\n"
        '<div id="controls"><button id="play">❚❚ Pause</button>'
        '<input id="slider" type="range" min="0" max="0" value="0"><span id="status"></span></div>\n'
        f'<canvas id="grid" width="{width}" height="{height}"></canvas>\n'
        f'<div id="here">&nbsp;</div>\n<div id="outcome">{html.escape(outcome)}<br>'
        f"<small>{html.escape(settings)}</small></div>\n"
        f'<script type="application/json" id="replay-data">{script_json(data)}</script>\n'
        f"<script>{SCRIPT}</script>\n</body></html>\n"
    )
