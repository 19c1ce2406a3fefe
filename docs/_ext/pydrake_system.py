"""The ``.. pydrake_system::`` directive of Drake's docstrings, rendered as a table: the
system's input ports, its name, its output ports (Drake's own docs draw the same block)."""
from __future__ import annotations

import yaml
from docutils import nodes
from docutils.parsers.rst import Directive


class PydrakeSystem(Directive):
    has_content = True

    def run(self):
        try:
            spec = yaml.safe_load("\n".join(self.content)) or {}
        except yaml.YAMLError as e:
            raise self.error(f"pydrake_system: not YAML: {e}") from None
        if not isinstance(spec, dict) or "name" not in spec:
            raise self.error("pydrake_system: needs a 'name' (and input_ports, output_ports)")
        inputs = [str(p) for p in spec.get("input_ports", []) or []]
        outputs = [str(p) for p in spec.get("output_ports", []) or []]
        table = nodes.table(classes=["pydrake-system"])
        group = nodes.tgroup(cols=3)
        table += group
        for width in (1, 1, 1):
            group += nodes.colspec(colwidth=width)
        body = nodes.tbody()
        group += body
        row = nodes.row()
        for cell_lines, strong in ((inputs, False), ([str(spec["name"])], True),
                                   (outputs, False)):
            entry = nodes.entry()
            for line in cell_lines:
                text = nodes.literal(text=line) if not strong else nodes.strong(text=line)
                entry += nodes.paragraph("", "", text)
            row += entry
        body += row
        return [table]


def setup(app):
    app.add_directive("pydrake_system", PydrakeSystem)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
