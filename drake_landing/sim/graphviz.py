"""The built landing diagram as Graphviz DOT, the same text in any process
(docs/diagram.dot)."""

from __future__ import annotations

import re
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from drake_landing.sim.diagram import LandingDiagram


def graphviz_dot(landing: LandingDiagram, max_depth: int = 1) -> str:
    """The built diagram's Graphviz DOT (Drake's ``GetGraphvizString``) with its system ids
    renumbered in order of appearance: the ids count every system the process has made, so
    the same diagram gets the same text in any process (docs/diagram.dot)."""
    text = landing.diagram.GetGraphvizString(max_depth=max_depth)
    ids: dict[str, str] = {}

    def renumber(match: re.Match) -> str:
        return match.group(1) + ids.setdefault(match.group(2), str(len(ids)))

    text = re.sub(r"(\b(?:digraph _|cluster|clusters|s))(\d+)", renumber, text)
    # Drake lists the connections in an order that varies between processes: sort them.
    lines, out, edges = text.splitlines(), [], []
    for line in lines + [""]:
        if " -> " in line:
            edges.append(line)
            continue
        out += sorted(edges, key=lambda e: [int(n) if n.isdigit() else n
                                            for n in re.split(r"(\d+)", e)])
        edges = []
        out.append(line)
    return "\n".join(out[:-1]) + "\n"


# The subpackage each kind of Drake system of the diagram belongs with.
_DRAKE_BLOCKS = {"SceneGraph": "world", "RgbdSensor": "camera",
                 "TrajectorySource": "control"}
# Top to bottom, as the signal flows from the scene to the command; an edge against it
# (the UAV's state fed back, the estimator's crop to the camera) does not rank the layout.
_BLOCK_ORDER = ("world", "vehicle", "camera", "cue_pose", "estimation", "control", "flight",
                "monitor", "mavlink", "gym", "sim")
_LOGGER = "VectorLogSink"


def _block_of(system) -> str:
    module = type(system).__module__
    if module.startswith("drake_landing."):
        return module.split(".")[1]
    return _DRAKE_BLOCKS.get(type(system).__name__, "sim")


def readable_dot(landing: LandingDiagram) -> str:
    """The built diagram laid out to read at a page's width (docs/diagram.dot): top to
    bottom, one box per system grouped in a cluster per subpackage, one edge per pair of
    connected systems labelled with the signals it carries, the loggers folded into one
    box. The same text in any process (systems in the order they were added)."""
    diagram = landing.diagram
    connections = diagram.connection_map()
    systems = list(diagram.GetSystems())
    index = {id(s): i for i, s in enumerate(systems)}
    loggers = [s for s in systems if type(s).__name__ == _LOGGER]
    signals: dict[tuple[int, int], list[str]] = {}
    for (dst, _), (src, out) in connections.items():
        if type(dst).__name__ == _LOGGER:
            continue
        pair = (index[id(src)], index[id(dst)])
        name = src.get_output_port(out).get_name()
        if name not in signals.setdefault(pair, []):
            signals[pair].append(name)
    lines = ["digraph drake_landing {", "  rankdir=TB; newrank=true; nodesep=0.25; "
             "ranksep=0.35; compound=true;",
             '  node [shape=box, style="rounded,filled", fillcolor="#ffffff", '
             'fontname="Helvetica", fontsize=11, margin="0.08,0.04"];',
             '  edge [fontname="Helvetica", fontsize=9, color="#555555", arrowsize=0.6];',
             '  graph [fontname="Helvetica", fontsize=12, style="rounded,filled", '
             'color="#b0b8c0", fillcolor="#f3f5f7"];']
    by_block: dict[str, list[int]] = {}
    for i, s in enumerate(systems):
        if type(s).__name__ != _LOGGER:
            by_block.setdefault(_block_of(s), []).append(i)
    def rank(b):
        return _BLOCK_ORDER.index(b) if b in _BLOCK_ORDER else len(_BLOCK_ORDER)

    order = sorted(by_block, key=lambda b: (rank(b), b))
    for block in order:
        lines.append(f'  subgraph cluster_{block} {{ label="{block}";')
        for i in by_block[block]:
            s = systems[i]
            kind = type(s).__name__
            lines.append(f'    s{i} [label=<<b>{s.get_name()}</b><br/><font point-size="9">'
                         f"{kind}</font>>];")
        lines.append("  }")
    if loggers:
        sources = [connections[(s, s.get_input_port(0).get_index())] for s in loggers]
        logged = "<br/>".join(f"{src.get_name()}.{src.get_output_port(out).get_name()}"
                              for src, out in sources)
        lines.append(f'  loggers [shape=note, fillcolor="#fffbe6", label=<<b>{len(loggers)} '
                     f'loggers</b> (LogVectorOutput, every tick)<br/><font point-size="9">'
                     f"{logged}</font>>]; {{ rank=sink; loggers; }}")
    blocks = [_block_of(s) for s in systems]
    back_edges = _feedback_edges(signals, blocks)
    for (a, b), names in sorted(signals.items()):
        back = rank(blocks[a]) > rank(blocks[b]) or (a, b) in back_edges
        style = ", constraint=false, style=dashed" if back else ""
        lines.append(f'  s{a} -> s{b} [label="{", ".join(names)}"{style}];')
    lines.append("}")
    return "\n".join(lines) + "\n"


def _feedback_edges(signals: dict, blocks: list[str]) -> set[tuple[int, int]]:
    """The edges inside a block that close a loop (a depth-first search's back edges, the
    systems visited in the order they were added)."""
    inside: dict[int, list[int]] = {}
    for a, b in sorted(signals):
        if blocks[a] == blocks[b]:
            inside.setdefault(a, []).append(b)
    back, state = set(), {}  # state: 1 on the search's path, 2 done

    def visit(a):
        state[a] = 1
        for b in inside.get(a, []):
            if state.get(b) == 1:
                back.add((a, b))
            elif b not in state:
                visit(b)
        state[a] = 2

    for a in sorted(inside):
        if a not in state:
            visit(a)
    return back
