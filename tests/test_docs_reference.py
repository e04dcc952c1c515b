"""The documents the code cites exist, and the reference case's tables are the code's.

``docs/reference-case.md``'s parameter tables are generated from the reference scenario's
validated tables (``docs/tools/gen_reference_tables.py``); a docstring or comment that cites a
project document (``reference-case.md``, ``pointing-metrics.md``, ``architecture.md``) names a
file of ``docs/``.
"""

import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
TOOL = DOCS / "tools" / "gen_reference_tables.py"


def test_reference_case_tables_are_generated_from_the_code():
    # the committed page equals what the generator writes from the current tables
    out = subprocess.run([sys.executable, str(TOOL), "--check"], capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    text = (DOCS / "reference-case.md").read_text()
    # a value the reference scenario sets differently from its table's default is said so
    # (the calibrated gearbox stiffness, mbs_jitter/data/reference.toml)
    assert re.search(r"`k_gear_N_m_per_rad` \| 1000 \(table default 10000; set by the reference scenario\)", text)


def test_a_stale_page_is_detected(tmp_path, monkeypatch):
    # the check fails when a generated row no longer matches the code
    sys.path.insert(0, str(TOOL.parent))
    try:
        import gen_reference_tables as gen
    finally:
        sys.path.pop(0)
    page = tmp_path / "reference-case.md"
    page.write_text((DOCS / "reference-case.md").read_text().replace("| `mu` | 4 |", "| `mu` | 8 |"))
    monkeypatch.setattr(gen, "PAGE", page)
    assert gen.main(["--check"]) == 1
    assert gen.main([]) == 0 and gen.main(["--check"]) == 0


def test_cited_documents_exist():
    cited = re.compile(r"\b([A-Za-z-]+\.md)\b")
    missing = []
    for path in list((ROOT / "mbs_jitter").rglob("*.py")) + list((ROOT / "structures").rglob("*.py")) + \
            list((ROOT / "nastran_io").rglob("*.py")) + list((ROOT / "tests").rglob("*.py")):
        for k, line in enumerate(path.read_text().splitlines(), 1):
            for name in cited.findall(line):
                if name.lower() in ("reference-case.md", "pointing-metrics.md", "architecture.md") and \
                        not (DOCS / name).is_file():
                    missing.append(f"{path.relative_to(ROOT)}:{k}: {name}")
    assert not missing, missing
