#!/usr/bin/env python3
"""Fails on an intra-doc link that rustdoc left as literal text, and on a
doc comment whose LaTeX markdown would eat a backslash of.

rustdoc renders a link it could not resolve without a warning (a crate
documented later in a cold build, say) as the bracketed text itself:
`[core]`, or `[<code>MpcDesign</code>]` for a backticked name. This scans
the visible text of every page under the doc directory for both shapes.
Units in brackets ([s], [m], [rpm], [m/s], [dB], [-]) are not links and
are skipped: a bare-word match must be a path of at least three
characters that is not a unit.
"""
import html
import os
import pathlib
import re
import sys

UNITS = {"bytes", "rpm", "deg", "rad", "bar", "ohm", "min", "kHz", "mm", "um", "ns", "us", "ms"}
CODE = re.compile(r"\[<code>([^<]{1,80})</code>\]")
WORD = re.compile(r"\[([a-z_][a-z0-9_]*(?:::[A-Za-z0-9_]+)*)\]")
TAG = re.compile(r"<[^>]+>")
SKIP = re.compile(r"<(script|style|pre|code)\b.*?</\1>", re.S)


# in a doc comment, markdown turns `\,` into `,` before KaTeX sees it:
# LaTeX spacing and punctuation commands need `\\,` there
ESCAPE = re.compile(r"(?<!\\)\\[,;:!]")


def eaten_escapes(src: pathlib.Path) -> list:
    bad = []
    files = []
    for d, dirs, names in os.walk(src):
        dirs[:] = [x for x in dirs if x not in ("target", ".git")]
        files += [pathlib.Path(d, x) for x in names if x.endswith(".rs")]
    for f in sorted(files):
        for n, line in enumerate(f.read_text(encoding="utf-8").splitlines(), 1):
            doc = re.match(r"\s*//[/!](.*)", line)
            if doc and ESCAPE.search(doc.group(1)):
                bad.append(f"{f}:{n}: {line.strip()}")
    return bad


def main(root: str) -> int:
    bad = [f"markdown eats the backslash: {b}" for b in eaten_escapes(pathlib.Path("."))]
    for page in sorted(pathlib.Path(root).rglob("*.html")):
        if "/src/" in str(page) or page.name in ("help.html", "settings.html"):
            continue
        raw = page.read_text(encoding="utf-8", errors="replace")
        body = raw.split("<body", 1)[-1]
        # blanket impls carry the docs of other crates' traits (tracing's
        # `Instrument` links `Span`), documented without their crate
        body = body.split('id="blanket-implementations"', 1)[0]
        for m in CODE.finditer(body):
            bad.append(f"{page}: [`{html.unescape(m.group(1))}`]")
        text = html.unescape(TAG.sub(" ", SKIP.sub(" ", body)))
        for m in WORD.finditer(text):
            name = m.group(1)
            if len(name) >= 3 and name not in UNITS:
                bad.append(f"{page}: [{name}]")
    for b in bad:
        print(b if b.startswith("markdown") else f"literal link: {b}")
    print(f"{len(bad)} literal intra-doc links")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else "target/doc"))
