"""A results table as markdown, as every results page and table script writes it (docs/results/)."""

from __future__ import annotations

import pandas as pd


def markdown(table: pd.DataFrame, float_format: str | None = None) -> str:
    """``table`` as a markdown table: a header row, then one row per row of ``table``; with
    ``float_format`` (e.g. ``".2f"``) every float cell is written with it, else as ``str`` writes it."""

    def cell(value) -> str:
        return format(value, float_format) if float_format and isinstance(value, float) else str(value)

    lines = ["| " + " | ".join(map(str, table.columns)) + " |", "|" + " --- |" * len(table.columns)]
    lines += ["| " + " | ".join(cell(v) for v in row) + " |" for row in table.itertuples(index=False)]
    return "\n".join(lines)
