"""Bounding boxes of what a picture draws, from its SVG: exact for shapes
(rectangles, Graphviz's polygons), estimated from the font size for text,
and measured by headless Chromium where it is installed.

A box is ``(left, top, right, bottom)`` in the SVG's user units (its viewBox).
"""

from __future__ import annotations

import json
import re
import subprocess
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

from lookahead_dsl.export.text_width import text_width

SVG = "{http://www.w3.org/2000/svg}"
Box = tuple[float, float, float, float]


def overlaps(a: Box, b: Box) -> bool:
    """Whether two boxes share an area (touching edges do not count)."""
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


def inside(a: Box, b: Box) -> bool:
    """Whether ``a`` lies within ``b``."""
    return b[0] <= a[0] and a[2] <= b[2] and b[1] <= a[1] and a[3] <= b[3]


def union(boxes) -> Box:
    boxes = list(boxes)
    return (min(b[0] for b in boxes), min(b[1] for b in boxes), max(b[2] for b in boxes), max(b[3] for b in boxes))


def viewbox(root: ET.Element) -> Box:
    x, y, w, h = map(float, root.get("viewBox").split())
    return (x, y, x + w, y + h)


def text_box(t: ET.Element, dx: float = 0.0, dy: float = 0.0) -> Box:
    """An upper estimate of a ``<text>``'s box (start-anchored or middle)."""
    size = float(t.get("font-size", "16"))
    width = text_width("".join(t.itertext()), size, t.get("font-weight") == "bold")
    x, y = float(t.get("x", "0")) + dx, float(t.get("y", "0")) + dy
    left = x - width / 2 if t.get("text-anchor") == "middle" else x
    return (left, y - size, left + width, y + 0.3 * size)


def _points_box(points: str, dx: float, dy: float) -> Box:
    xy = [tuple(map(float, p.split(","))) for p in points.split()]
    return union((x + dx, y + dy, x + dx, y + dy) for x, y in xy)


class GraphvizPicture:
    """A Graphviz SVG: node shapes by node name, and the rest of the graph's
    own drawing (its label) apart from the background."""

    def __init__(self, svg: bytes | str):
        self.root = ET.fromstring(svg)
        graph = self.root.find(f"{SVG}g")
        shift = re.search(r"translate\(([-\d.]+)[ ,]([-\d.]+)\)", graph.get("transform", ""))
        self.dx, self.dy = (float(shift.group(1)), float(shift.group(2))) if shift else (0.0, 0.0)
        self.nodes: dict[str, Box] = {}
        self.node_texts: dict[str, list[Box]] = {}
        for g in graph.iter(f"{SVG}g"):
            if g.get("class") == "node":
                name = g.find(f"{SVG}title").text
                shapes = [_points_box(p.get("points"), self.dx, self.dy) for p in g.iter(f"{SVG}polygon")]
                self.nodes[name] = union(shapes)
                self.node_texts[name] = [text_box(t, self.dx, self.dy) for t in g.iter(f"{SVG}text")]
        own = [p for p in graph.findall(f"{SVG}polygon")][1:]  # the first is the background
        self.label = union(_points_box(p.get("points"), self.dx, self.dy) for p in own) if own else None
        self.label_texts = [t for t in graph.findall(f"{SVG}text")]

    @property
    def viewbox(self) -> Box:
        return viewbox(self.root)


def browser_text_boxes(svg: bytes | str, chromium: str) -> list[tuple[str, Box]]:
    """Every ``<text>``'s box as Chromium lays it out: ``(text, box)`` in the
    SVG's user units (but the texts of the replay's moving discs)."""
    page = (
        "<!doctype html><html><body style='margin:0'>"
        + (svg.decode() if isinstance(svg, bytes) else svg)
        + "<pre id='boxes'></pre><script>"
        "const svg = document.querySelector('svg'); const r = svg.getBoundingClientRect();"
        "const vb = svg.viewBox.baseVal; const k = vb.width / r.width;"
        "document.getElementById('boxes').textContent = JSON.stringify([...svg.querySelectorAll('text')]"
        ".filter(t => !t.closest('.robot')).map(t => { const b = t.getBoundingClientRect(); return [t.textContent, vb.x + (b.left - r.left) * k,"
        " vb.y + (b.top - r.top) * k, vb.x + (b.right - r.left) * k, vb.y + (b.bottom - r.top) * k]; }));"
        "</script></body></html>"
    )
    folder = Path(tempfile.mkdtemp(prefix="boxes-"))
    (folder / "page.html").write_text(page, encoding="utf-8")
    cmd = [
        chromium,
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--no-first-run",
        "--disable-sync",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-dev-shm-usage",
        f"--user-data-dir={folder / 'profile'}",
        "--virtual-time-budget=2000",
        "--dump-dom",
        (folder / "page.html").as_uri(),
    ]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    found = re.search(r"<pre id=\"boxes\">(.*?)</pre>", done.stdout, re.S)
    assert found and found.group(1), "Chromium measured nothing:\n" + done.stderr[-2000:]
    data = json.loads(found.group(1).replace("&amp;", "&").replace("&lt;", "<").replace("&gt;", ">"))
    return [(text, (a, b, c, d)) for text, a, b, c, d in data]
