"""`armlab.compare` returns the comparison's report as a dict: the report.json it writes, with
the SMC row's ISE equal to the same run made alone by `armlab.run` (an independent path)."""

from __future__ import annotations

import json
from pathlib import Path

import armlab
from conftest import PAPER_ARM


def test_compare_returns_the_report_it_writes(tmp_path: Path) -> None:
    scenario = {"urdf": str(PAPER_ARM), "duration": 0.2, "training": {"episodes": 1}}
    report = armlab.compare(seeds=1, out=tmp_path, scenario=scenario, logs=False, figures=False)
    assert report["kind"] and report["seeds"] == [1]
    assert report == json.loads((tmp_path / "report.json").read_text())
    assert (tmp_path / "report.md").is_file()
    smc = next(row for row in report["summary"] if row["controller"] == "smc")
    alone = armlab.run(scenario=scenario, controller="smc", seed=1)
    assert smc["runs"] == 1 and smc["ise"]["mean"] == alone.metrics["ise"]
