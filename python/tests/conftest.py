"""Shared paths for the tests: the repository's root, its shipped URDFs, and the command-line
binary that `cargo test --release` (or `cargo build --release`) builds."""

from __future__ import annotations

import os
from pathlib import Path
from typing import List

import pytest

REPO = Path(__file__).resolve().parents[2]
PAPER_ARM = REPO / "urdf" / "two_link.urdf"
THREE_LINK = REPO / "urdf" / "arms" / "three_link.urdf"


def shipped_arms() -> List[Path]:
    """Every URDF the repository ships."""
    return sorted(REPO.glob("urdf/**/*.urdf"))


@pytest.fixture(scope="session")
def cli() -> Path:
    """The `armlab` binary: $ARMLAB_CLI, or target/release/armlab of this checkout. Missing, the
    test fails (it never skips): build it with `cargo build --release`."""
    path = Path(os.environ.get("ARMLAB_CLI", REPO / "target" / "release" / "armlab"))
    if not path.is_file():
        pytest.fail(f"{path}: the armlab binary is missing: run `cargo build --release` first, or set ARMLAB_CLI")
    return path
