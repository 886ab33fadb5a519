"""Rewrite the README's Table 1 and Table 3 from actual runs of the commands.

    PYTHONPATH=src python benchmarks/readme_tables.py [--only table1|table3] [--out DIR]

Runs ``mintraj racetrack --table`` and/or ``mintraj warehouse`` (about a
minute each on a warm cache), and replaces the blocks between the README's
``<!-- table1:start -->`` / ``<!-- table1:end -->`` (and ``table3``) markers
with what the commands print.  ``tests/test_readme.py`` (slow) checks Table 1
against a fresh run.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
README = os.path.join(os.path.dirname(HERE), "README.md")


def table1_rows(stdout: str) -> tuple[list[str], list[list[str]]]:
    """Header and rows of the table that ``mintraj racetrack --table`` prints."""
    lines = [ln.split() for ln in stdout.splitlines() if ln.strip()]
    start = next(i for i, ln in enumerate(lines) if ln[:2] == ["N_seg", "N_free"])
    header, rows = lines[start], []
    for ln in lines[start + 1:]:
        if not ln[0].isdigit():
            break
        rows.append(ln)
    return header, rows


def table1_markdown(stdout: str) -> str:
    header, rows = table1_rows(stdout)
    names = ["N_seg", "N_free"] + [h.removesuffix("_s") for h in header[2:]]
    out = ["| " + " | ".join(names) + " |", "|" + "|".join([":---:"] * len(names)) + "|"]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(out) + "\n"


def readme_block(text: str, name: str) -> str:
    """The text between the README's markers of table `name`."""
    m = re.search(rf"<!-- {name}:start -->\n(.*?)<!-- {name}:end -->", text, flags=re.S)
    if m is None:
        raise SystemExit(f"README has no {name} markers")
    return m.group(1)


def replace_block(text: str, name: str, body: str) -> str:
    return re.sub(rf"(<!-- {name}:start -->\n).*?(<!-- {name}:end -->)",
                  lambda m: m.group(1) + body + m.group(2), text, flags=re.S)


def run(args: list[str]) -> str:
    print("$ mintraj " + " ".join(args), file=sys.stderr)
    done = subprocess.run([sys.executable, "-m", "mintraj", *args], capture_output=True,
                          text=True, check=False)
    if done.returncode != 0:
        raise SystemExit(f"mintraj {' '.join(args)} failed ({done.returncode}): {done.stderr}")
    return done.stdout


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--only", choices=["table1", "table3"])
    p.add_argument("--out", default=None, help="output folder of the runs (default: a temporary one)")
    a = p.parse_args()
    out = a.out or tempfile.mkdtemp(prefix="mintraj-readme-")
    text = open(README, encoding="utf-8").read()
    if a.only in (None, "table1"):
        stdout = run(["racetrack", "--table", "--quiet", "--out", os.path.join(out, "racetrack")])
        text = replace_block(text, "table1", table1_markdown(stdout))
    if a.only in (None, "table3"):
        stdout = run(["warehouse", "--quiet", "--out", os.path.join(out, "warehouse")])
        table = stdout[: stdout.rindex("\nwrote ") + 1] if "\nwrote " in stdout else stdout
        text = replace_block(text, "table3", table)
    with open(README, "w", encoding="utf-8") as fh:
        fh.write(text)
    print(f"README tables rewritten (runs in {out})", file=sys.stderr)


if __name__ == "__main__":
    main()
