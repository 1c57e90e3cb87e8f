"""The peer comparison's YADE side run as compare.py runs it: one spec through
bench/peer/yade_rans.py in the real YADE (`yade -j 1 -n -x`)."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "bench" / "peer"))

import settings  # noqa: E402

YADE = shutil.which("yade")


def run_yade(spec: dict, workdir: Path) -> dict:
    """Run `spec` (its mode, bed and out set) in workdir; the JSON it wrote to spec["out"]."""
    (workdir / "spec.json").write_text(json.dumps(spec))
    proc = subprocess.run([YADE, "-j", "1", "-n", "-x", str(settings.YADE_SCRIPT),
                           str(workdir / "spec.json")], cwd=workdir, capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    return json.loads(Path(spec["out"]).read_text())
