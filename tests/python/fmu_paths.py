"""Where the FMUs and the hotpress binary are (set by scripts/test)."""

import os
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
FMU_DIR = pathlib.Path(os.environ.get("HOTPRESS_FMU_DIR", ROOT / "target" / "fmu"))
BIN = pathlib.Path(os.environ.get("HOTPRESS_BIN", ROOT / "target" / "release" / "hotpress"))


def fmu(version: int, model: str = "hotpress_chain") -> str:
    path = FMU_DIR / f"fmi{version}" / f"{model}.fmu"
    if not path.is_file():
        pytest.fail(f"{path} missing: run `hotpress fmu --out {FMU_DIR}` (scripts/test does)")
    return str(path)


def all_fmus():
    return sorted(str(p) for p in FMU_DIR.glob("fmi*/*.fmu"))
