"""The report check: embedded results found in a Snakemake report, targets matched with twins."""

from replicate.report_check import missing_targets, report_entries

# the shape of the results index Snakemake embeds in its self-contained HTML report
HTML = (
    '<script>var results = {"results/c/figures/f.png": {"name": "f.png", "filename": "f.png", '
    '"caption": "<p>x</p>"}, "results/c/tables/t.csv": {"name": "t.csv", "size": "1 KB"}, '
    '"results/c/robustness/e_a=0.2/claims_report.md": {"name": "claims_report.md"}};</script>'
)


def test_report_entries():
    assert report_entries(HTML) == {
        "results/c/figures/f.png",
        "results/c/tables/t.csv",
        "results/c/robustness/e_a=0.2/claims_report.md",
    }


def test_missing_targets_accepts_twins_of_the_same_kind_only():
    entries = report_entries(HTML)
    targets = [
        "results/c/figures/f.png",
        "results/c/figures/f.pdf",  # twin of the png
        "results/c/tables/t.md",  # twin of the csv
        "results/c/tables/t.png",  # a figure is no twin of a table
        "results/c/figures/g.png",  # absent
        "results/c/fit/setup.json",  # absent
    ]
    assert missing_targets(targets, entries) == [
        "results/c/tables/t.png",
        "results/c/figures/g.png",
        "results/c/fit/setup.json",
    ]
    assert missing_targets(["results/c/tables/t.csv"], set()) == ["results/c/tables/t.csv"]
