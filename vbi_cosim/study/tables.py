"""A small table type: written as CSV (15 significant digits) and as Markdown (rounded)."""
from __future__ import annotations

import csv
import io as _io
import math
from dataclasses import dataclass, field

from .. import io


@dataclass
class Table:
    """Rows of cells under named columns (units in the names, e.g. ``IM mean [%]``).

    ``digits`` gives the decimals of each numeric column in Markdown (default 1)."""

    name: str
    """File stem of the CSV (``tables/<name>.csv``)."""
    title: str
    columns: list
    rows: list = field(default_factory=list)
    digits: dict = field(default_factory=dict)
    note: str = ""

    def add(self, *cells) -> None:
        if len(cells) != len(self.columns):
            raise ValueError(f"table {self.name}: row of {len(cells)} cells, "
                             f"{len(self.columns)} columns")
        self.rows.append(list(cells))

    def column(self, name: str) -> list:
        j = self.columns.index(name)
        return [r[j] for r in self.rows]

    def csv_text(self) -> str:
        buf = _io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(self.columns)
        for r in self.rows:
            w.writerow([csv_cell(c) for c in r])
        return buf.getvalue()

    def write_csv(self, path: str) -> None:
        io.write_text(path, self.csv_text())

    def _cell(self, column: str, value) -> str:
        if value is None:
            return "-"
        if isinstance(value, float):
            if not math.isfinite(value):
                return "-"
            text = f"{value:.{self.digits.get(column, 1)}f}"
            return text[1:] if text.startswith("-") and not text.strip("-0.") else text
        return str(value)

    def report_block(self, csv_dir: str = "tables") -> str:
        """The table for a Markdown report: bold title with a link to its CSV, the
        table, its note."""
        parts = [f"**{self.title}** ([CSV]({csv_dir}/{self.name}.csv))", "", self.markdown()]
        if self.note:
            parts += ["", self.note]
        return "\n".join(parts) + "\n"

    def markdown(self) -> str:
        head = "| " + " | ".join(self.columns) + " |"
        text = [i == 0 or (bool(self.rows) and isinstance(self.rows[0][i], str))
                for i in range(len(self.columns))]
        sep = "|" + "|".join("---" if t else "--:" for t in text) + "|"
        body = ["| " + " | ".join(self._cell(c, v) for c, v in zip(self.columns, r)) + " |"
                for r in self.rows]
        return "\n".join([head, sep] + body)


def csv_cell(value) -> str:
    """A cell as CSV text: floats with 15 significant digits (every digit a double
    carries meaningfully, without the noise of 6.1000000000000005), None empty."""
    if value is None:
        return ""
    if isinstance(value, float):
        return f"{value:.15g}"
    return str(value)

