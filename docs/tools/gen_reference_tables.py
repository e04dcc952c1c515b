"""Write the reference case's parameter tables from the validated scenario tables.

The ``[sadm]``, ``[aocs]`` and ``[budget]`` tables of ``docs/reference-case.md`` are generated from
:mod:`mbs_jitter.config` (every field's key, default, unit, source and description, as the
scenario loader validates them), so the document cannot drift from the code: the test
``tests/test_docs_reference.py`` regenerates them and compares with the committed page.

    python docs/tools/gen_reference_tables.py            # rewrite the generated part of the page
    python docs/tools/gen_reference_tables.py --check    # exit 1 when the page is out of date
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

PAGE = Path(__file__).resolve().parents[1] / "reference-case.md"
BEGIN = "<!-- generated: docs/tools/gen_reference_tables.py -->"
END = "<!-- end of generated part -->"


def _value(v) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    return str(v)


def table_markdown(table, title: str) -> str:
    """One markdown table of a resolved scenario table: key, the reference case's value, the
    table's default where the reference scenario sets another, unit, source, meaning."""
    cls = type(table)
    default = cls()
    units, sources = table.units(), table.sources()
    rows = [f"### `[{title}]`", "", "| key | reference case | unit | source | meaning |", "|---|---|---|---|---|"]
    for name, f in cls.model_fields.items():
        desc = (f.description or "").rsplit(" [", 1)[0].replace("|", "\\|")
        val, dflt = getattr(table, name), getattr(default, name)
        shown = _value(val) + ("" if val == dflt else f" (table default {_value(dflt)}; set by the reference scenario)")
        rows.append(f"| `{name}` | {shown} | {units.get(name, '-')} | {sources.get(name, '-')} | {desc} |")
    return "\n".join(rows)


def generated() -> str:
    """The generated part of the page (between its markers): the reference scenario's tables."""
    from mbs_jitter.scenario import load_scenario

    sadm, aocs, budget = load_scenario().tables()
    parts = [BEGIN, "", table_markdown(sadm, "sadm"), "", table_markdown(aocs, "aocs"), "",
             table_markdown(budget, "budget"), "", END]
    return "\n".join(parts)


def render(text: str) -> str:
    """``text`` with its generated part replaced by :func:`generated`."""
    pat = re.compile(re.escape(BEGIN) + r".*?" + re.escape(END), re.S)
    if not pat.search(text):
        raise SystemExit(f"{PAGE}: the markers {BEGIN!r} ... {END!r} are missing")
    return pat.sub(lambda _m: generated(), text)


def main(argv: list[str]) -> int:
    text = PAGE.read_text()
    new = render(text)
    if "--check" in argv:
        if new != text:
            print(f"{PAGE} is out of date: run python docs/tools/gen_reference_tables.py", file=sys.stderr)
            return 1
        return 0
    if new != text:
        PAGE.write_text(new)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
