#!/usr/bin/python3
"""Prints this machine's apt sources for one Debian suite as one-line
entries, for mmdebstrap (which would otherwise use its own default mirror):

    sources.py SUITE [COMPONENT]

Reads /etc/apt/sources.list, /etc/apt/sources.list.d/*.list (one-line
style) and /etc/apt/sources.list.d/*.sources (deb822); keeps "deb" entries
whose suite is SUITE, SUITE-updates or SUITE-security and which carry
COMPONENT (main), so a third-party repository on the machine is left out.
Exit 1 with a message when there is none.
"""

import glob
import re
import sys

APT = "/etc/apt"


def one_line(path):
    with open(path) as f:
        for line in f:
            line = line.split("#", 1)[0].strip()
            if not line.startswith("deb "):
                continue
            words = line.split()[1:]
            if words and words[0].startswith("["):    # [signed-by=...]
                while words and not words[0].endswith("]"):
                    words.pop(0)
                words.pop(0)
            if len(words) >= 3:
                yield words[0], [words[1]], words[2:]


def deb822(path):
    with open(path) as f:
        text = f.read()
    for stanza in re.split(r"\n\s*\n", text):
        fields = {}
        for line in stanza.splitlines():
            if line.startswith("#") or ":" not in line or line[0] in " \t":
                continue
            key, _, value = line.partition(":")
            fields[key.strip().lower()] = value.split()
        if "deb" not in fields.get("types", []):
            continue
        if fields.get("enabled", ["yes"])[0].lower() == "no":
            continue
        for uri in fields.get("uris", []):
            yield uri, fields.get("suites", []), fields.get("components", [])


def main():
    if len(sys.argv) not in (2, 3):
        sys.exit("usage: sources.py SUITE [COMPONENT]")
    suite = sys.argv[1]
    component = sys.argv[2] if len(sys.argv) == 3 else "main"
    wanted = (suite, suite + "-updates", suite + "-security")
    entries = []
    files = glob.glob(APT + "/sources.list") + sorted(
        glob.glob(APT + "/sources.list.d/*.list"))
    for path in files:
        entries += one_line(path)
    for path in sorted(glob.glob(APT + "/sources.list.d/*.sources")):
        entries += deb822(path)
    lines = []
    for uri, suites, components in entries:
        for s in suites:
            if s in wanted and component in components:
                line = "deb %s %s %s" % (uri, s, component)
                if line not in lines:
                    lines.append(line)
    if not any(l.split()[2] == suite for l in lines):
        sys.exit("sources.py: no '%s %s' entry in %s's apt sources"
                 % (suite, component, APT))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
