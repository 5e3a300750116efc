#!/usr/bin/env python3
"""The Markdown table of a mutation run, for docs/mutations.md.

  tests/mutations/run.sh | tee mutations.log
  tests/mutations/table.py mutations.log [tests/mutations/mutations.txt]

One row per entry of the list, in its order, with the result run.sh printed for it
("killed", "killed (does not compile)", "SURVIVED", or "not run" when the log has no line).
"""
import os
import sys


def entries(path):
    for line in open(path, encoding="utf-8"):
        line = line.rstrip("\n")
        if not line or line.startswith("#"):
            continue
        f = [x.strip() for x in line.split(" @@ ")]
        yield f[0], f[4], f[3]  # file, why, tests


def main():
    if len(sys.argv) < 2:
        sys.exit("usage: table.py LOG [LIST]")
    here = os.path.dirname(os.path.abspath(__file__))
    listing = sys.argv[2] if len(sys.argv) > 2 else os.path.join(here, "mutations.txt")
    log = open(sys.argv[1], encoding="utf-8").read().splitlines()
    print("| file | what the mutation breaks | tests | result |")
    print("|---|---|---|---|")
    for file, why, tests in entries(listing):
        result = "not run"
        for l in log:
            for tag, name in (("killed (does not compile): ", "killed (does not compile)"),
                              ("killed: ", "killed"), ("SURVIVED: ", "**survived**")):
                if l.startswith(tag + file + ": " + why):
                    result = name
        t = tests.replace("|", "\\|")
        print(f"| `{file}` | {why} | `{t}` | {result} |")


if __name__ == "__main__":
    main()
