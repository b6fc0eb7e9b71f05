"""The repository documents its own model: docs/model.md names every parameter key and switch
value that ``rotordrop params`` lists and every decision, and nothing in the repository reads or
cites a file outside it."""

import re
import subprocess
import sys
from pathlib import Path

from rotordrop.params import describe
from rotordrop.reporting.page import _decision_text, model_text

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "docs" / "model.md"


def test_every_parameter_key_and_switch_value_is_documented():
    text = MODEL.read_text(encoding="utf-8")
    listed = subprocess.run([sys.executable, "-m", "rotordrop", "params"], capture_output=True,
                            text=True, timeout=120, check=True).stdout.split("\n")
    keys = [line.split()[0] for line in listed if line.strip()]
    assert keys == [row["key"] for row in describe()]
    missing = [k for k in keys if f"`{k}`" not in text]
    assert missing == []
    for row in describe():
        for choice in row["choices"] or ():
            assert f"{row['key']} = {choice}" in text or f"`{choice}`" in text, (row["key"],
                                                                                  choice)


def test_every_decision_has_its_text_and_the_report_reads_it():
    text = MODEL.read_text(encoding="utf-8")
    codes = re.findall(r"^- \*\*(D\d+)\*\*", text, re.M)
    assert codes == [f"D{i}" for i in range(1, 23)]
    assert model_text() == text
    assert [d["code"] for d in _decision_text()] == codes


def test_nothing_reads_or_cites_a_file_outside_the_repository():
    # spelt apart so that this file does not match itself
    outside, spec = "../" + "shared", "MODEL" + ".md"
    tracked = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True,
                             timeout=60).stdout.split()
    files = [ROOT / f for f in tracked] or [p for p in ROOT.rglob("*") if ".nox" not in p.parts]
    offenders = [str(p.relative_to(ROOT)) for p in files
                 if p.is_file() and p.suffix in (".py", ".md", ".j2", ".toml", ".yml", ".txt")
                 and (outside in p.read_text(encoding="utf-8", errors="replace")
                      or spec in p.read_text(encoding="utf-8", errors="replace"))]
    assert offenders == []
