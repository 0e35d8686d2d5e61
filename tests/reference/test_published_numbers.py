"""Every number in ``data/published/`` that comes from the paper is in the paper's text, where it
belongs, with the digits as printed; and every number of those paper tables is in ``data/published/``.

Checked against the paper text (``tests/conftest.py: PAPER``, ``../shared/paper/`` from the
repository root; skipped without it on a developer's machine, a failure when ``CI`` is set):

* ``table1_coefficients.csv``: parsed from the paper's coefficient table (header ``... 3rd Order
  Fit 5th Order Fit ...``, rows ``$x^p$`` whose k-th number belongs to the k-th order >= p), each
  cell compared as a *string* (``0.28330`` keeps its trailing zero: the rounding check of Table 1
  needs the printed digits);
* ``adopted_polynomial.csv``: the ``\\alpha_p = value`` list after the displayed formula;
* ``parameters.yaml``: the rows of the parameter table, matched by the paper's symbol
  (``symbol: xi_11`` is ``$\\xi_{11}$``) and compared as numbers.

Not checked here, because they are not the paper's numbers: ``claims.yaml`` (every threshold in it
is ours, as its header says) and ``reference_lyapunov_exponents.yaml`` (Sprott's book).
"""

from __future__ import annotations

import csv
import re

import pytest
import yaml

from conftest import REPO

PUBLISHED = REPO / "data" / "published"
GREEK = {"alpha", "beta", "gamma", "delta", "zeta", "eta", "theta", "xi", "phi", "omega", "mu", "nu"}


def _csv_strings(name: str, keys: tuple[str, ...]) -> dict[tuple[int, ...], str]:
    """The CSV's `coefficient` column as printed (a string), keyed by the integer ``keys``."""
    with (PUBLISHED / name).open(newline="") as handle:
        return {tuple(int(row[k]) for k in keys): row["coefficient"].strip() for row in csv.DictReader(handle)}


def paper_table1(text: str) -> dict[tuple[int, int], str]:
    """{(order, power): printed coefficient} from the paper's coefficient table."""
    lines = text.splitlines()
    header = [i for i, line in enumerate(lines) if re.search(r"\d+(st|nd|rd|th) Order Fit", line)]
    assert len(header) == 1, f"expected one coefficient-table header in the paper, found {len(header)}"
    orders = [int(o) for o in re.findall(r"(\d+)(?:st|nd|rd|th) Order Fit", lines[header[0]])]
    cells = {}
    for line in lines[header[0] + 1 :]:
        m = re.match(r"\$x\^(\d+)\$\s+(.*)$", line.strip())
        if not m:
            break
        power, values = int(m.group(1)), m.group(2).split()
        columns = [o for o in orders if o >= power]
        assert len(values) == len(columns), f"paper row x^{power}: {values} for orders {columns}"
        cells.update({(order, power): value for order, value in zip(columns, values)})
    return cells


def paper_adopted(text: str) -> dict[int, str]:
    """{power: printed coefficient} from the ``\\alpha_p = value`` list of the adopted polynomial."""
    found = re.findall(r"\\alpha_(\d+) = (-?\d+(?:\.\d+)?)", text)
    assert found, "no `\\alpha_p = value` list in the paper"
    return {int(p): v for p, v in found}


def paper_parameter_rows(text: str) -> list[tuple[list[str], str]]:
    """[(symbols of the row, printed value)] from the parameter table (header ``... Symbol Value``)."""
    lines = text.splitlines()
    start = [i for i, line in enumerate(lines) if line.strip().endswith("Symbol Value")]
    assert len(start) == 1, f"expected one parameter-table header in the paper, found {len(start)}"
    rows = []
    for line in lines[start[0] + 1 :]:
        if not line.strip():
            break
        symbols = re.findall(r"\$([^$]+)\$", line)
        value = line.split()[-1]
        assert symbols and re.fullmatch(r"-?\d+(\.\d+)?", value), f"unparsed parameter row: {line!r}"
        rows.append((symbols, value))
    return rows


def latex_symbol(symbol: str) -> str:
    """``xi_11`` -> ``\\xi_{11}``, ``k_33`` -> ``k_{33}``, ``f_m`` -> ``f_m``, ``k`` -> ``k``."""
    name, _, sub = symbol.partition("_")
    head = "\\" + name if name in GREEK else name
    if not sub:
        return head
    return f"{head}_{{{sub}}}" if len(sub) > 1 else f"{head}_{sub}"


def differences(ours: dict, paper: dict) -> list[str]:
    """Every key whose printed value differs, or that only one side has."""
    out = [f"{k}: ours {ours[k]!r}, paper {paper[k]!r}" for k in ours.keys() & paper.keys() if ours[k] != paper[k]]
    out += [f"{k}: ours {ours[k]!r}, not in the paper" for k in ours.keys() - paper.keys()]
    out += [f"{k}: paper {paper[k]!r}, not in data/published" for k in paper.keys() - ours.keys()]
    return sorted(out)


def test_table1_coefficients_are_the_papers_digits(paper_text):
    ours = _csv_strings("table1_coefficients.csv", ("order", "power"))
    paper = paper_table1(paper_text)
    assert len(paper) == 14  # 2 + 3 + 4 + 5 coefficients of orders 3, 5, 7, 9
    assert differences(ours, paper) == []


def test_adopted_polynomial_is_the_papers_digits(paper_text):
    ours = _csv_strings("adopted_polynomial.csv", ("power",))
    paper = {(p,): v for p, v in paper_adopted(paper_text).items()}
    assert differences(ours, paper) == []


def test_parameters_are_the_papers_table(paper_text):
    params = yaml.safe_load((PUBLISHED / "parameters.yaml").read_text())["parameters"]
    rows = paper_parameter_rows(paper_text)
    by_symbol = {s: value for symbols, value in rows for s in symbols}
    problems = []
    for key, entry in params.items():
        symbol = latex_symbol(entry["symbol"])
        if symbol not in by_symbol:
            problems.append(f"{key}: symbol ${symbol}$ is not in the paper's parameter table")
        elif float(by_symbol[symbol]) != float(entry["value"]):
            problems.append(f"{key}: ours {entry['value']!r}, paper {by_symbol[symbol]!r}")
    ours_symbols = {latex_symbol(e["symbol"]) for e in params.values()}
    problems += [f"paper symbol ${s}$ = {v} is not in parameters.yaml" for s, v in by_symbol.items() if s not in ours_symbols]
    assert problems == []


def test_the_comparisons_catch_a_changed_digit():
    # The checks above compare strings: a value equal as a number but printed differently, a
    # changed digit, or a missing coefficient are all reported.
    paper = {(7, 3): "0.28330", (9, 9): "8.38e-6"}
    assert differences({(7, 3): "0.2833", (9, 9): "8.38e-6"}, paper) == ["(7, 3): ours '0.2833', paper '0.28330'"]
    assert differences({(7, 3): "0.28330"}, paper) == ["(9, 9): paper '8.38e-6', not in data/published"]
    assert latex_symbol("xi_33") == "\\xi_{33}" and latex_symbol("f_m") == "f_m"


@pytest.mark.parametrize(
    "parse, text",
    [
        (paper_table1, "no table here"),
        (paper_parameter_rows, "no table here"),
        (paper_adopted, "no list here"),
    ],
)
def test_parsers_fail_on_a_paper_without_the_table(parse, text):
    with pytest.raises(AssertionError):
        parse(text)
