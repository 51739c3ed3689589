import json
import subprocess
import sys

import pytest

import aspect_dist as ad
from aspect_dist.cli import main


def _run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_solve_writes_the_contract_json(tmp_path, capsys, data_dir):
    out = tmp_path / "k5.json"
    code, stdout, _ = _run(capsys, "solve", str(data_dir / "katsura5.phc"), "--json", str(out))
    assert code == 0 and "32 nonsingular" in stdout
    doc = json.loads(out.read_text())
    assert doc["variables"] == [f"u{i}" for i in range(6)]
    assert set(doc["summary"]) == {"paths", "nonsingular", "singular", "at_infinity", "failed", "real"}
    assert doc["summary"]["nonsingular"] == 32 and doc["summary"]["real"] == 16
    sol = doc["solutions"][0]
    assert {"x", "kind", "multiplicity", "real", "residual", "condition"} <= set(sol)
    assert len(sol["x"]) == 6 and all(len(z) == 2 for z in sol["x"])
    assert len(doc["solutions"]) == 32


def test_same_seed_gives_bit_identical_json(tmp_path, capsys):
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    for path in (a, b):
        assert _run(capsys, "solve", "cyclic5", "--seed", "3", "--json", str(path))[0] == 0
    assert a.read_bytes() == b.read_bytes()


def _write(tmp_path, text):
    path = tmp_path / "system.phc"
    path.write_text(text)
    return str(path)


@pytest.mark.parametrize("text, message", [
    ("2\n sin(x) + y;\n x - y;\n", "not polynomial"),
    ("3 2\n x + y;\n x - y;\n x*y;\n", "3 equations in 2 unknowns"),
    ("2\n nan*x + y;\n x - y;\n", "not a finite number"),
    ("", "empty"),
    ("2 2\n x + y;\n x*z - 1;\n", "declares 2 unknowns but the polynomials use 3"),
    ("2\n x + y\n x - y;\n", "expected 2 polynomials"),
    ("2\n x + (y;\n x - y;\n", "not a valid expression"),
])
def test_bad_input_gives_one_error_line_and_exit_2(tmp_path, capsys, text, message):
    code, out, err = _run(capsys, "solve", _write(tmp_path, text))
    assert code == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("aspect-dist: error: ") and message in lines[0]


@pytest.mark.parametrize("argv, message", [
    (["solve", "no-such-file.phc"], "no such file"),
    (["solve", "cyclic5", "--backend", "cuda"], "invalid choice"),
    (["solve", "cyclic5", "--workers", "0"], "positive integer"),
    (["solve", "cyclic5", "--seed", "-4"], "non-negative"),
    (["solve", "cyclic5", "--scheduler", "tcp://127.0.0.1:1"], "only the dask backend"),
    (["solve", "cyclic5", "--backend", "dask", "--scheduler", "tcp://127.0.0.1:9"], "cannot connect"),
    (["solve", "cyclic5", "--backend", "dask", "--scheduler", "127.0.0.1"], "tcp://HOST:PORT"),
    (["solve", "cyclic5", "--backend", "mpi"], "mpiexec"),
])
def test_bad_options(capsys, quick_connect, argv, message):
    try:
        code = main(argv)           # errors found by the solver return 2
    except SystemExit as exc:       # errors found by argparse exit with 2
        code = exc.code
    _, err = capsys.readouterr()
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1


def test_module_entry_point_exit_code(tmp_path):
    bad = _write(tmp_path, "1\n x^2 + 1/x;\n")
    proc = subprocess.run([sys.executable, "-m", "aspect_dist", "solve", bad], capture_output=True, text=True)
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1 and "not polynomial" in proc.stderr
    good = subprocess.run([sys.executable, "-m", "aspect_dist", "solve", "noon3"], capture_output=True, text=True)
    assert good.returncode == 0 and '"nonsingular": 21' in good.stdout


@pytest.mark.parametrize("equations, count", [(["x^100000000 - 1"], 100000000),
                                              ([f"x{i}^10 - x{(i + 1) % 9}" for i in range(9)], 10 ** 9)])
def test_a_start_system_too_large_is_refused_before_any_work(tmp_path, capsys, equations, count):
    path = tmp_path / "huge.phc"
    path.write_text(f"{len(equations)}\n" + "".join(f"{e};\n" for e in equations))
    code = main(["solve", str(path)])
    out, err = capsys.readouterr()
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1
    assert f"{count} paths" in err


def test_the_path_limit_is_an_option(tmp_path, capsys):
    path = tmp_path / "cubics.phc"
    path.write_text(ad.write_phc(ad.PolynomialSystem(["x^3 - y", "y^3 - 1"])))
    assert main(["solve", str(path), "--max-paths", "8"]) == 2
    assert "has 9 paths, more than the limit of 8 (raise it with max_paths=, --max-paths)" in capsys.readouterr().err
    assert main(["solve", str(path), "--max-paths", "9"]) == 0
