"""Checkpoints: resume after the driver is killed; refuse corrupt and foreign files."""

import os
import signal
import subprocess
import sys

import pytest
from test_dask_cluster import _wait_for_records

import aspect_dist as ad
from aspect_dist.cli import main
from scheduler import CheckpointError
from scheduler.checkpoint import MAGIC


def _cli(*args):
    return [sys.executable, "-m", "aspect_dist", "solve", *args]


def test_driver_killed_then_resumed(tmp_path, capsys):
    checkpoint, out = tmp_path / "c6.ckpt", tmp_path / "c6.json"
    # the total-degree start: 720 paths, long enough to be killed in the middle
    command = _cli("cyclic6", "--start-system", "total_degree", "--checkpoint", str(checkpoint), "--json", str(out))
    driver = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        assert _wait_for_records(checkpoint, 2), "no task finished in time"
    finally:
        os.kill(driver.pid, signal.SIGKILL)
        driver.wait()
    assert not out.exists()                          # killed before the end
    rerun = subprocess.run(command, capture_output=True, text=True, timeout=300)
    assert rerun.returncode == 0, rerun.stderr
    resumed = int(rerun.stdout.split(" resumed from the checkpoint")[0].rsplit(", ", 1)[1])
    assert 0 < resumed < 720
    reference = tmp_path / "fresh.json"
    assert main(["solve", "cyclic6", "--start-system", "total_degree", "--json", str(reference)]) == 0
    capsys.readouterr()
    assert out.read_text() == reference.read_text()


def test_library_resume_tracks_only_what_is_missing(tmp_path):
    checkpoint = tmp_path / "k5.ckpt"
    first = ad.solve(ad.example_system("katsura5"), checkpoint=checkpoint)
    again = ad.solve(ad.example_system("katsura5"), checkpoint=checkpoint)
    assert first.stats["paths_tracked"] == 32
    assert again.stats["paths_tracked"] == 0 and again.stats["paths_resumed"] == 32
    assert again.to_json() == first.to_json()


def test_torn_last_record_is_dropped_and_redone(tmp_path):
    checkpoint = tmp_path / "k5.ckpt"
    fresh = ad.solve(ad.example_system("katsura5"), checkpoint=checkpoint)
    data = checkpoint.read_bytes()
    checkpoint.write_bytes(data[:-7])                # a write cut short by a kill
    again = ad.solve(ad.example_system("katsura5"), checkpoint=checkpoint)
    assert 0 < again.stats["paths_tracked"] < 32
    assert again.to_json() == fresh.to_json()


def _error_line(capsys, argv):
    code = main(argv)
    out, err = capsys.readouterr()
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1
    return err


def test_foreign_checkpoint_is_refused_and_kept(tmp_path, capsys):
    checkpoint = tmp_path / "k5.ckpt"
    ad.solve(ad.example_system("katsura5"), seed=1, checkpoint=checkpoint)
    before = checkpoint.read_bytes()
    err = _error_line(capsys, ["solve", "katsura5", "--seed", "2", "--checkpoint", str(checkpoint)])
    assert "different system, seed or options" in err
    err = _error_line(capsys, ["solve", "cyclic5", "--seed", "1", "--checkpoint", str(checkpoint)])
    assert "different system" in err
    assert checkpoint.read_bytes() == before


@pytest.mark.parametrize("content, message", [
    (b"this is not a checkpoint\n", "not an aspect-dist checkpoint"),
    (MAGIC + b"\x00\x00\x00\x05\x00\x00\x00\x00abcdeXYZ more bytes after the bad record", "corrupt"),
])
def test_corrupt_checkpoint_is_refused_and_kept(tmp_path, capsys, content, message):
    checkpoint = tmp_path / "bad.ckpt"
    checkpoint.write_bytes(content)
    err = _error_line(capsys, ["solve", "katsura5", "--checkpoint", str(checkpoint)])
    assert message in err and checkpoint.read_bytes() == content
    with pytest.raises(CheckpointError):
        ad.solve(ad.example_system("katsura5"), checkpoint=checkpoint)


def test_checkpoint_survives_a_failed_connection(tmp_path, capsys, quick_connect):
    checkpoint = tmp_path / "k5.ckpt"
    ad.solve(ad.example_system("katsura5"), checkpoint=checkpoint)
    before = checkpoint.read_bytes()
    err = _error_line(capsys, ["solve", "katsura5", "--backend", "dask", "--scheduler", "tcp://127.0.0.1:9",
                               "--checkpoint", str(checkpoint)])
    assert "cannot connect" in err and checkpoint.read_bytes() == before
