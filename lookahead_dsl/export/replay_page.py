"""The replay as one self-contained HTML page: the animated SVG of
:mod:`.replay`, play/pause and a step slider driving its SMIL clock
(``pauseAnimations`` / ``setCurrentTime``), and a panel showing, for the
current step, the cells, SUP(q), the windows, the enabled events, the fired
event and the disabled moves.  Space plays or pauses, the arrow keys step, and
``page.html#step=12`` opens paused at step 12.  The frames are embedded as JSON
(``<script type="application/json" id="replay-data">``); no file or network
is fetched and nothing depends on time or paths.
"""

from __future__ import annotations

import html
import json
from typing import Sequence

from ..online.trace import Trace
from ..semantics.model import Model
from ..warehouse.robots import RobotModel
from .palette import DISABLED, PALETTE
from .replay import STEP_SECONDS, outcome_line, replay_svg
from .replay_fleet import script_json
from .replay_frames import replay_frames

STYLE = """
body{font-family:Helvetica,Arial,sans-serif;margin:16px;color:#222}
h1{font-size:22px;margin:0 0 8px}
#main{display:flex;gap:20px;align-items:flex-start}
#picture svg{max-width:calc(100vw - 460px);height:auto}
#panel{width:400px;flex:none}
#controls{display:flex;gap:8px;align-items:center;margin-bottom:10px}
#controls button{font-size:15px;padding:4px 12px;white-space:nowrap}
#stepno{white-space:nowrap;min-width:6em}
#slider{flex:1;min-width:0}
#info td{padding:2px 8px;vertical-align:top}
#info td:first-child{font-weight:bold;white-space:nowrap}
.chip{display:inline-block;padding:1px 7px;margin:1px;border-radius:9px;color:#fff;font-weight:bold}
.off{color:DISABLED}
#steps{max-height:330px;overflow-y:auto;border:1px solid #ccc;margin-top:10px}
#steps table{border-collapse:collapse;font-size:13px;width:100%}
#steps td,#steps th{padding:1px 6px;text-align:left}
#steps tr.now{background:#ffe9a8}
#outcome{margin-top:8px;font-size:14px}
""".replace("DISABLED", DISABLED)

SCRIPT = r"""
(function(){
const data = JSON.parse(document.getElementById('replay-data').textContent);
const svg = document.querySelector('#picture svg');
const F = data.frames.length, T = data.step_seconds;
const slider = document.getElementById('slider'), button = document.getElementById('play');
const rows = document.querySelectorAll('#steps tbody tr'), box = document.getElementById('steps');
let playing = true, shown = -1;
function esc(x){ return String(x).replace(/[&<>"']/g, c => '&#' + c.charCodeAt(0) + ';'); }
function colour(r){ return data.palette[(r - 1) % data.palette.length]; }
function chip(r, text){ return '<span class="chip" style="background:' + esc(colour(r)) + '">' + esc(text) + '</span>'; }
function owner(f, lab){ const r = data.owner[lab]; return r === undefined ? 0 : r; }
function show(i){
  if (i === shown) return;
  shown = i; slider.value = i;
  const f = data.frames[i];
  const final = f.supervisor_states === null;
  document.getElementById('stepno').textContent = (final ? 'final' : 'step ' + i) + ' / ' + (F - 1);
  const cells = f.robots.map((r, k) => chip(r, 'robot ' + r) + ' cell ' + esc(f.state[k])).join('<br>');
  const fired = f.fired === null ? (final ? '–' : '<b>none: the run halts</b>')
    : chip(f.fired_robot, f.fired) + ' robot ' + esc(f.fired_robot) + ' ' + esc(f.fired_direction);
  const enabled = f.enabled.length ? f.enabled.map(l => chip(owner(f, l), l)).join(' ') : '∅';
  const off = f.disabled.length ? f.disabled.map(d => '<span class="off">×</span> ' + chip(d[0], d[1])
      + ' ' + esc(d[2]) + ' → ' + esc(d[3])).join('<br>') : 'none';
  document.getElementById('info').innerHTML =
    '<tr><td>state q</td><td>' + cells + '</td></tr>' +
    (final ? '' : '<tr><td>|SUP(q)|</td><td>' + esc(f.supervisor_states) + ' states (windows ' +
      esc(f.window_states.join(', ')) + ')</td></tr><tr><td>enabled γ(q)</td><td>' + enabled +
      '</td></tr><tr><td>fired</td><td>' + fired + '</td></tr><tr><td>disabled</td><td>' + off +
      '</td></tr>');
  rows.forEach((row, k) => row.classList.toggle('now', k === i));
  if (rows[i]) box.scrollTop = rows[i].offsetTop - box.clientHeight / 2;
}
function frameAt(t){ return Math.min(F - 1, Math.floor((t % (F * T)) / T + 1e-6)); }
function seek(i){ svg.setCurrentTime(i * T + 0.001); show(i); }
function setPlaying(p){
  playing = p; button.textContent = p ? '❚❚ Pause' : '▶ Play';
  if (p) svg.unpauseAnimations(); else svg.pauseAnimations();
}
button.addEventListener('click', () => setPlaying(!playing));
slider.addEventListener('input', () => { setPlaying(false); seek(+slider.value); });
document.getElementById('prev').addEventListener('click', () => { setPlaying(false); seek(Math.max(0, shown - 1)); });
document.getElementById('next').addEventListener('click', () => { setPlaying(false); seek(Math.min(F - 1, shown + 1)); });
document.addEventListener('keydown', e => {
  if (e.key === ' ') { e.preventDefault(); setPlaying(!playing); }
  if (e.key === 'ArrowRight') document.getElementById('next').click();
  if (e.key === 'ArrowLeft') document.getElementById('prev').click();
});
slider.max = F - 1;
const wanted = /step=(\d+)/.exec(location.hash);
if (wanted) { setPlaying(false); seek(Math.min(F - 1, +wanted[1])); } else show(0);
setInterval(() => { if (playing) show(frameAt(svg.getCurrentTime())); }, 50);
})();
"""


def _page_data(robots: Sequence[RobotModel], trace: Trace) -> str:
    frames = replay_frames(robots, trace)
    owner = {str(lab): rm.robot for rm in robots for lab in sorted(rm.automaton.events)}
    data = {
        "step_seconds": STEP_SECONDS,
        "palette": list(PALETTE),
        "owner": owner,
        "outcome": trace.end.outcome,
        "reason": trace.end.reason,
        "frames": [f.as_json() for f in frames],
    }
    return script_json(data)


def _step_table(trace: Trace) -> str:
    rows = []
    for i, ((_, state), e) in enumerate(zip(trace.states(), trace.events)):
        fired = "" if e.label is None else e.label
        sup = e.supervisor_states if e.supervisor_states is not None else max(e.sizes, default=0)
        cells = [" ".join(map(str, state)), sup, " ".join(map(str, e.enabled or ())), fired]
        rows.append(f"<tr><td>{i}</td>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in cells) + "</tr>")
    return (
        '<div id="steps"><table><thead><tr><th>step</th><th>cells</th><th>SUP(q)</th>'
        "<th>enabled</th><th>fired</th></tr></thead><tbody>\n" + "\n".join(rows) + "\n</tbody></table></div>"
    )


def replay_html(model: Model, robots: Sequence[RobotModel], trace: Trace) -> str:
    """A self-contained page: the animated SVG with controls, the current step and the step list."""
    svg = replay_svg(model, robots, trace)
    name = html.escape(model.file.replace("\\", "/").split("/")[-1])
    outcome = outcome_line(trace)
    if trace.end.reason:
        outcome += f". {trace.end.reason}"
    s = trace.header.settings_dict()
    settings = ", ".join(f"{k} {json.dumps(s[k])}" for k in sorted(s))
    return (
        '<!DOCTYPE html>\n<html><head><meta charset="utf-8"><title>lookahead replay</title>'
        f"<style>{STYLE}</style></head><body>\n"
        f'<h1>Replay of {name}</h1>\n<div id="main"><div id="picture">\n{svg}</div>\n'
        '<div id="panel"><div id="controls"><button id="play">❚❚ Pause</button>'
        '<button id="prev">◀</button><input id="slider" type="range" min="0" max="0" value="0">'
        '<button id="next">▶</button><span id="stepno"></span></div>\n'
        '<table id="info"></table>\n'
        f'<div id="outcome">{html.escape(outcome)}<br><small>{html.escape(settings)}</small></div>\n'
        f"{_step_table(trace)}</div></div>\n"
        f'<script type="application/json" id="replay-data">{_page_data(robots, trace)}</script>\n'
        f"<script>{SCRIPT}</script>\n</body></html>\n"
    )
