#!/usr/bin/env python3
"""The README's Results section quotes the committed studies, not numbers of its own.

Every "value [low, high]" in it (a success rate, a difference or a correlation with its 95 % interval)
must be one that a committed results/**/summary.json holds, to its two decimals; and in a table whose
columns are a study's tasks, the row of a space quotes that study's cell (the study is the one whose
results/<study>/REPORT.md the section linked last). Run from ctest with the source directory.
"""
import json
import pathlib
import re
import sys

ROOT = pathlib.Path(sys.argv[1])

# Quoted on purpose though no committed summary holds them, each with where it comes from. A quote
# listed here that the README no longer has fails the test, so the list cannot go stale.
_WITHIN_500 = ("Wilson's interval of the successes within 500 steps, results/pick_place-282/summary.json's "
               "success_rate_within_paper_limit of 50 rollouts (the frozen binary predates the summary's own interval)")
_COMPARE = ("lookat compare results/pick_place-282/runs/pick_place_{0}/eval/epoch_{1} "
            "results/cpu/runs/pick_place_{0}/eval/epoch_12")
NOT_IN_RESULTS = {
    (0.52, 0.39, 0.65): _WITHIN_500 + ", L_E (26 of 50)",
    (0.68, 0.54, 0.79): _WITHIN_500 + ", E_E (34 of 50)",
    (0.36, 0.24, 0.50): _WITHIN_500 + ", C (18 of 50)",
    (0.14, -0.01, 0.29): _COMPARE.format("L_E", 28),
    (0.24, 0.12, 0.37): _COMPARE.format("E_E", 32),
    (0.46, 0.28, 0.59): _COMPARE.format("C", 36),
}

QUOTE = re.compile(r"([+−-]?\d+\.\d\d)\**\s*\[([+−-]?\d+\.\d\d), ([+−-]?\d+\.\d\d)\]")
REPORT_LINK = re.compile(r"results/([\w-]+)/REPORT\.md")


def number(text):
    return float(text.replace("−", "-"))


def rounded(triple):
    return tuple(round(x, 2) for x in triple)


def quoted_by(summary, found):
    """Every (value, low, high) a summary holds: any number beside a two-number list in one object."""
    if isinstance(summary, dict):
        values = [v for v in summary.values() if isinstance(v, (int, float)) and not isinstance(v, bool)]
        for ci in summary.values():
            if isinstance(ci, list) and len(ci) == 2 and all(isinstance(x, (int, float)) for x in ci):
                found.update(rounded((v, ci[0], ci[1])) for v in values)
        for v in summary.values():
            quoted_by(v, found)
    elif isinstance(summary, list):
        for v in summary:
            quoted_by(v, found)
    return found


def same(a, b):
    return all(abs(x - y) < 0.0051 for x, y in zip(a, b))


def results_section(readme):
    start = readme.index("\n## Results")
    end = readme.find("\n## ", start + 1)
    return readme[start:end if end > 0 else len(readme)]


def check_tables(section, studies, problems):
    study = None
    header = None
    for line in section.splitlines():
        link = REPORT_LINK.findall(line)
        if link:
            study = link[-1]
        if not line.startswith("|"):
            header = None
            continue
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if header is None:
            header = cells
            continue
        if study not in studies or set("".join(cells)) <= set("-: "):  # another study's table, or the rule
            continue
        space = cells[0].strip("*` ")
        for column, text in zip(header, cells):
            cell = studies[study].get((column, space))
            quote = QUOTE.search(text)
            if cell is None or quote is None:
                continue
            want = rounded((cell["success_rate"], *cell["success_ci95"]))
            got = tuple(number(g) for g in quote.groups())
            if not same(got, want):
                problems.append(f"the table's {column} {space} says {quote.group(0)}; results/{study}/summary.json "
                                f"has {want[0]:.2f} [{want[1]:.2f}, {want[2]:.2f}]")


def main():
    known = set()
    studies = {}
    for path in sorted((ROOT / "results").glob("**/summary.json")):
        summary = json.loads(path.read_text())
        quoted_by(summary, known)
        if path.parent.parent == ROOT / "results":
            studies[path.parent.name] = {(c["task"], c["space"]): c for c in summary.get("cells", [])
                                         if c.get("success_ci95")}
    if not studies:
        sys.exit(f"no study summary under {ROOT / 'results'} (results/<study>/summary.json)")
    section = results_section((ROOT / "README.md").read_text())
    problems = [f"it links results/{study}/REPORT.md, but results/{study}/summary.json is not there (commit the "
                f"study's light outputs, or drop the link)"
                for study in sorted(set(REPORT_LINK.findall(section)) - set(studies))]
    used = set()
    count = 0
    for quote in QUOTE.finditer(section):
        count += 1
        got = tuple(number(g) for g in quote.groups())
        exception = [k for k in NOT_IN_RESULTS if same(k, got)]
        used.update(exception)
        if not exception and not any(same(got, k) for k in known):
            context = " ".join(section[max(0, quote.start() - 70):quote.end()].split())
            problems.append(f"{quote.group(0)} is in no results/**/summary.json: ...{context}")
    for stale in set(NOT_IN_RESULTS) - used:
        problems.append(f"NOT_IN_RESULTS lists {stale} ({NOT_IN_RESULTS[stale]}), which the README no longer "
                        "quotes: remove it")
    check_tables(section, studies, problems)
    if problems:
        sys.exit("README.md's Results section and the committed results disagree:\n- " + "\n- ".join(problems))
    print(f"the README quotes {count} intervals, each found in the summaries of the {len(studies)} committed studies")


main()
