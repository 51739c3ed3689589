import pytest

from aspect_dist import SystemFormatError, example_names, example_system, parse_phc, read_phc, write_phc


def test_reference_file_reads_with_phcpack_variable_order(data_dir):
    s = read_phc(data_dir / "katsura5.phc")
    assert s.n_equations == 6 and s.variable_names == [f"u{i}" for i in range(6)]
    assert s.degrees() == [1, 2, 2, 2, 2, 2]


def test_header_with_one_count_and_trailing_solutions(data_dir):
    s = read_phc(data_dir / "noon3.phc")
    assert s.variable_names == ["x1", "x2", "x3"] and s.degrees() == [3, 3, 3]


def test_polynomials_spread_over_lines_and_complex_coefficients():
    s = parse_phc("2\n x^2 +\n (1+2*i)*y;\n x - y\n ;\n")
    assert s.variable_names == ["x", "y"]
    assert any(abs(c - (1 + 2j)) < 1e-15 for c in s.compile().coefficients)


def test_write_then_read_roundtrip():
    s = parse_phc("2\n x^2 + 3*I*y - 1;\n x*y - 2;\n")
    again = parse_phc(write_phc(s))
    assert [p.as_expr() for p in again.equations] == [p.as_expr() for p in s.equations]


@pytest.mark.parametrize("text, message", [
    ("", "empty"),
    ("   \n\n", "empty"),
    ("two\n x;\n", "first line"),
    ("2\n x + y;\n", "expected 2 polynomials"),
    ("2 3\n x + y;\n x - y;\n", "declares 3 unknowns"),
    ("1\n x +* 2;\n", "not a valid expression"),
])
def test_malformed_files(text, message):
    with pytest.raises(SystemFormatError, match=message):
        parse_phc(text)


def test_unreadable_file(tmp_path):
    with pytest.raises(SystemFormatError, match="cannot read"):
        read_phc(tmp_path / "missing.phc")


def test_examples_are_built_in():
    assert {"cyclic5", "katsura5", "noon3", "eco6", "cyclic7"} <= set(example_names())
    assert example_system("cyclic5").n_variables == 5
