"""The scaling benchmark (verification.bench_scaling) at tiny sizes: its files and their schema.

No timing is asserted (performance is measured by `make bench`, not by tests).
"""

import json
import math

import pytest

from verification import bench_nem, bench_scaling


def _positive(x) -> bool:
    return isinstance(x, float) and math.isfinite(x) and x > 0


def test_writes_every_part_and_slope_for_each_size(tmp_path, capsys):
    assert bench_scaling.main([str(tmp_path), "--sizes", "600", "300", "--repeats", "1"]) == 0
    result = json.loads((tmp_path / "scaling.json").read_text())
    assert result["machine"]["cores"] >= 1
    assert all(result["machine"][k] for k in ("numpy", "scipy", "numba"))
    sizes = result["sizes"]
    assert [r["nodes_target"] for r in sizes] == [300, 600]
    for row in sizes:
        nem, fem = row["nem"], row["fem"]
        assert "failed" not in nem and "failed" not in fem
        for key in (*bench_nem.PARTS, "total_s", "peak_memory_gib"):
            assert _positive(nem[key]), (key, nem[key])
        for key in (*bench_scaling.FEM_PARTS, "total_s", "peak_memory_gib"):
            assert _positive(fem[key]), (key, fem[key])
        # the step is its parts and the rest of the update, the solve its assembly and solve
        assert nem["total_s"] == pytest.approx(
            sum(nem[k] for k in bench_nem.PARTS) + nem["other_s"]
        )
        assert fem["total_s"] == pytest.approx(fem["assembly_s"] + fem["solve_s"])
        # two velocity components and a pressure per node, less the fixed ones
        assert 2 * nem["nodes"] < nem["unknowns"] <= 3 * nem["nodes"]
        # the FEM grid is chosen for the NEM's count: within the rounding of a structured grid
        assert 0.5 < fem["unknowns"] / nem["unknowns"] < 2.0
        assert nem["linear_method"] and fem["linear_method"]
        assert nem["linear_iterations"] >= 0 and fem["linear_iterations"] >= 0
    for method, parts in (("nem", bench_nem.PARTS), ("fem", bench_scaling.FEM_PARTS)):
        slopes = result["slopes"][method]
        assert set(slopes) == {"total_s", *parts}
        assert all(isinstance(s, float) and math.isfinite(s) for s in slopes.values())
    assert (tmp_path / "scaling.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "log–log slope vs unknowns, NEM" in capsys.readouterr().out


def test_a_million_nodes_only_when_asked(tmp_path):
    with pytest.raises(SystemExit):
        bench_scaling.main([str(tmp_path), "--sizes", "1000000"])
    assert not (tmp_path / "scaling.json").exists()


def test_a_child_that_runs_out_of_memory_is_recorded(tmp_path):
    # 0.05 GiB of address space cannot even hold the interpreter's libraries: the child fails,
    # the caller gets a failed row for both methods instead of an exception
    row = bench_scaling.measure_in_child(300, 1, 0.05)
    assert row["nodes_target"] == 300
    assert row["nem"]["failed"].startswith("child exited with")
    assert row["fem"]["failed"] == row["nem"]["failed"]


def test_a_child_still_running_after_its_timeout_is_stopped_and_recorded(tmp_path):
    # half a second is less than the child's imports take
    row = bench_scaling.measure_in_child(300, 1, 8.0, timeout_s=0.5)
    assert row["nem"]["failed"].startswith("timed out after")
    assert row["fem"]["failed"] == row["nem"]["failed"]
