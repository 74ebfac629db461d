"""auv-campaign end to end: a tiny spec through the installed command, rerun, listing."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pyarrow.parquet as pq
import pytest
import yaml

from auv_bringup_scripts.campaign import cli
from auv_bringup_scripts.campaign.shipped import shipped_specs

TINY = {"name": "tiny", "grid": {
    "vehicle": "auvdh", "scenario": "step_y", "duration": 2, "rate": 20,
    "controller": ["smc", "pid"], "current_speed": [0.0, 2.0], "current_direction_deg": 90},
    "success": {"position_error_final_m": {"below": 0.3}}}


def command() -> list[str]:
    exe = shutil.which("auv-campaign", path=str(Path(sys.executable).parent))
    return [exe] if exe else [sys.executable, "-m", "auv_bringup_scripts.campaign.cli"]


def run(args: list[str], cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([*command(), *args], cwd=cwd, capture_output=True, text=True,
                          timeout=240, check=False)


def test_a_tiny_campaign_end_to_end_then_resumed(tmp_path: Path) -> None:
    (tmp_path / "tiny.yaml").write_text(yaml.safe_dump(TINY))
    done = run(["tiny.yaml", "--workers", "2"], tmp_path)
    assert done.returncode == 0, done.stderr
    out = tmp_path / "campaigns" / "tiny"
    table = pq.read_table(out / "runs.parquet").to_pylist()
    assert len(table) == 4 and all(r["status"] == "ok" for r in table)
    assert {r["success"] for r in table} == {True, False}
    assert (out / "runs.csv").read_text().count("\n") == 5
    assert (out / "summary.md").exists() and (out / "spec.yaml").exists()
    assert "ran 4 runs (0 failed), skipped 0" in done.stdout
    assert "campaigns/tiny/summary.md" in done.stdout
    assert "run/s" in done.stderr or "it/s" in done.stderr  # the progress bar
    again = run(["tiny.yaml", "--workers", "1", "--no-progress"], tmp_path)
    assert again.returncode == 0 and "ran 0 runs (0 failed), skipped 4" in again.stdout


def test_list_names_the_shipped_specs(capsys: pytest.CaptureFixture) -> None:
    assert cli.main(["--list"]) == 0
    text = capsys.readouterr().out
    for name in shipped_specs():
        assert name in text


def test_dry_run_runs_nothing(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    assert cli.main(["auvdh_smc_1000", "--dry-run", "--out", str(tmp_path / "c")]) == 0
    text = capsys.readouterr().out
    assert "1000 cases" in text and "1000 to run" in text and "auv-sim --vehicle=auvdh" in text
    assert not (tmp_path / "c").exists()


def test_bad_spec_exits_2_naming_the_key(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump({"name": "bad", "grid": {"vehical": "auvdh"}}))
    assert cli.main([str(path), "--workers", "1"]) == 2
    err = capsys.readouterr().err
    assert "vehical" in err and "vehicle" in err
    with pytest.raises(SystemExit):
        cli.main([])


def test_run_spec_is_the_command_as_a_function(tmp_path: Path) -> None:
    path = tmp_path / "tiny.yaml"
    path.write_text(yaml.safe_dump(TINY))
    result = cli.run_spec(path, out=tmp_path / "out", workers=1, progress=False)
    assert (result.ran, result.failed, len(result.rows)) == (4, 0, 4)
    assert result.table == tmp_path / "out" / "runs.parquet" and result.table.exists()


def test_set_fixes_an_option_in_every_run_and_tags_the_default_directory(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture) -> None:
    (tmp_path / "tiny.yaml").write_text(yaml.safe_dump(TINY))
    monkeypatch.chdir(tmp_path)
    argv = ["tiny.yaml", "--workers", "1", "--no-progress", "--set", "duration=1",
            "--set", "controller=[smc]"]
    assert cli.main(argv) == 0
    (out,) = (tmp_path / "campaigns").iterdir()
    assert out.name.startswith("tiny-") and len(out.name) == len("tiny-") + 8
    table = pq.read_table(out / "runs.parquet").to_pylist()
    assert len(table) == 2  # controller no longer a dimension: the two currents
    assert {(r["duration"], r["controller"]) for r in table} == {(1.0, "smc")}
    assert (out / "spec.yaml").read_text().endswith(
        '# with --set {"controller": ["smc"], "duration": 1}\n')
    assert "ran 2 runs (0 failed)" in capsys.readouterr().out
    assert cli.main([*argv, "--dry-run"]) == 0
    assert "2 already done" in capsys.readouterr().out  # the same settings: the same place


@pytest.mark.parametrize("bad", ["duration", "=2", "duration=[1"])
def test_a_bad_setting_is_refused(bad: str, capsys: pytest.CaptureFixture) -> None:
    with pytest.raises(SystemExit):
        cli.main(["auvdh_smc_1000", "--dry-run", "--set", bad])
    assert "--set" in capsys.readouterr().err
