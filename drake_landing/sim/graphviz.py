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
