"""tools/bench.py runs end to end on a tiny case and writes its table (not a timing test)."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_bench_quick_writes_a_table(tmp_path):
    out = tmp_path / "bench.md"
    proc = subprocess.run(
        [
            sys.executable,
            str(ROOT / "tools" / "bench.py"),
            "--quick",
            "--end-time",
            "0.115",
            "--cases",
            "halfcar roll_50kNm",
            "--out",
            str(out),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    text = out.read_text()
    assert "| hisnet: CVODE BDF2, sparse LU, numba rhs (default) |" in text
    assert "Start-up in a fresh process: import, load and assembly" in text
    row = next(line for line in text.splitlines() if line.startswith("| hisnet: CVODE"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert float(cells[2]) > 0  # a wall time was measured
    # steps; all rhs calls, which CVODE's count (with hisnet's Jacobian calls added) is; Jacobians
    assert int(cells[4]) > 0 and int(cells[5]) >= int(cells[6]) > int(cells[7]) > 0


def test_bench_studies_write_their_sections_and_keep_the_rest(tmp_path):
    """--scaling and --pipe-models (tiny end times) add their sections and a plot, leaving the file's
    other content as it was."""
    out = tmp_path / "bench.md"
    out.write_text("# Benchmarks\n\nMeasured before.\n\n## halfcar roll_50kNm (152 states)\n\n| a table |\n")
    plot = tmp_path / "scaling.png"
    proc = subprocess.run(
        [
            sys.executable, str(ROOT / "tools" / "bench.py"), "--scaling", "--pipe-models",
            "--scaling-end-time", "0.02", "--scaling-segments", "4,8", "--scaling-cases", "halfcar,triaxle",
            "--scaling-repeats", "1", "--end-time", "0.02", "--plot", str(plot), "--out", str(out),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    text = out.read_text()
    assert text.startswith("# Benchmarks\n\nMeasured before.\n\n## halfcar roll_50kNm (152 states)\n\n| a table |\n")
    assert "## Scaling: segments per pipe and circuit size" in text and "## Pipe models on the paper" in text
    assert "| 8 | 264 |" in text and "| triaxle | roll_150kNm | 9 | 538 |" in text
    for model in ("resistive_inertive", "resistive"):
        assert f"| {model} |" in text
    assert plot.stat().st_size > 10_000
