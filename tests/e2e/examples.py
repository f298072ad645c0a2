#!/usr/bin/python3
"""Extracts the example blocks of a man page (the .nf/.fi or .EX/.EE blocks of its EXAMPLES section) or of a
Markdown file (its ```sh fences), for tests/e2e/examples.bats. Usage: examples.py DOC OUTDIR

Writes OUTDIR/NN/ for block NN (01, 02, ... in document order):
  shown     the block as a reader sees it (a man page's text unescaped, and checked against what groff renders)
  script    the block to run: shown, with the block's substitutions applied
  outputs   the files its commands are told to write (the seven programs' -o, --output, --preview, --plot,
            --checkpoint, --export, ppo-train's -l and --log, chromium's --screenshot=), one a line, shell variables
            turned into the glob *
  where     the file and line the block starts at
  skip      present when the block is marked skip: its reason
  needs     the commands the block needs (skipped, not failed, where one is missing), one a line

Markers, written just before a block (in a man page: roff comments, `.\\" example-test: ...`, after the previous
block; in Markdown: HTML comments, `<!-- example-test: ... -->`, on the lines just above the fence):
  example-test: FROM => TO    run the block with every FROM replaced by TO (literal text as shown; FROM must occur)
  example-test: needs CMD...  skip the block where a command is not installed
  example-test: skip: REASON  never run the block (the reason says why)
Exit 1 with one line per problem: a marker that matches no block or no text, an unknown roff escape, a block line
that groff does not render as extracted."""
import os
import re
import shlex
import subprocess
import sys

MARKER = re.compile(r"example-test:\s*(.*?)\s*$")

# roff escapes that may appear in an example, and the text they stand for.
ESCAPES = [
    (r"\(aq", "'"), (r"\(dq", '"'), (r"\(ga", "`"), (r"\(ti", "~"), (r"\(ha", "^"), (r"\(rs", "\\"),
    (r"\-", "-"), (r"\e", "\\"), (r"\\", "\\"), (r"\~", " "), (r"\ ", " "), (r"\&", ""), (r"\|", ""), (r"\^", ""),
    (r"\fB", ""), (r"\fI", ""), (r"\fR", ""), (r"\fP", ""), (r"\f(CW", ""), (r"\fC", ""),
]


def unescape(line, where, problems):
    out, i = [], 0
    while i < len(line):
        if line[i] != "\\":
            out.append(line[i])
            i += 1
            continue
        for esc, text in ESCAPES:
            if line.startswith(esc, i):
                out.append(text)
                i += len(esc)
                break
        else:
            problems.append(f"{where}: unknown roff escape '{line[i:i + 4]}' in an example")
            out.append(line[i])
            i += 1
    return "".join(out)


def parse_marker(text, where, problems, block):
    """Applies one marker's text to the pending block settings."""
    if text.startswith("skip"):
        block["skip"] = text[4:].strip(" :") or "marked skip"
    elif text.startswith("needs "):
        block["needs"].extend(text[6:].split())
    elif "=>" in text:
        frm, to = (s.strip() for s in text.split("=>", 1))
        if not frm:
            problems.append(f"{where}: empty substitution")
        block["subs"].append((frm, to, where))
    else:
        problems.append(f"{where}: marker not understood: '{text}'")


def new_block():
    return {"lines": [], "subs": [], "needs": [], "skip": None, "where": None}


def man_blocks(path, problems):
    with open(path, encoding="utf-8") as f:
        lines = f.read().split("\n")
    blocks, pending, current, in_section, seen_section = [], new_block(), None, False, False
    for n, line in enumerate(lines, 1):
        where = f"{path}:{n}"
        if line.startswith(".SH"):
            in_section = re.match(r'\.SH\s+"?EXAMPLES"?\s*$', line) is not None
            seen_section = seen_section or in_section
            continue
        if not in_section:
            continue
        comment = re.match(r'^\.\s*\\"(.*)$', line)
        if comment:
            m = MARKER.search(comment.group(1))
            if m:
                parse_marker(m.group(1), where, problems, pending)
            continue
        if current is None:
            if re.match(r"^\.(nf|EX)\b", line):
                current = pending
                current["where"] = where
                pending = new_block()
            continue
        if re.match(r"^\.(fi|EE)\b", line):
            blocks.append(current)
            current = None
        elif line.startswith(".") or line.startswith("'"):
            continue  # requests inside the block (.RS, .RE, ...)
        else:
            current["lines"].append(unescape(line, where, problems))
    if not seen_section:
        problems.append(f"{path}: no EXAMPLES section")
    if current is not None:
        problems.append(f"{current['where']}: example block without its .fi")
    if pending["subs"] or pending["needs"] or pending["skip"]:
        problems.append(f"{path}: a marker after the last example block")
    check_rendered(path, blocks, problems)
    return blocks


def check_rendered(path, blocks, problems):
    """Every block's lines, as extracted, are lines groff renders, in a row: what a reader copies is what runs."""
    r = subprocess.run(["groff", "-man", "-Tutf8", "-P-cbou", path], capture_output=True, text=True)
    if r.returncode != 0:
        problems.append(f"{path}: groff failed: {r.stderr.strip()}")
        return
    rendered = [re.sub(r".\x08", "", l).strip() for l in r.stdout.split("\n")]
    for b in blocks:
        want = [l.strip() for l in b["lines"]]
        if not any(rendered[i:i + len(want)] == want for i in range(len(rendered) - len(want) + 1)):
            for l in want:
                if l not in rendered:
                    problems.append(f"{b['where']}: groff renders the example line '{l}' otherwise")
                    break
            else:
                problems.append(f"{b['where']}: groff does not render the example block as extracted")


def markdown_blocks(path, problems):
    with open(path, encoding="utf-8") as f:
        lines = f.read().split("\n")
    blocks, pending, current = [], new_block(), None
    for n, line in enumerate(lines, 1):
        where = f"{path}:{n}"
        if current is not None:
            if line.strip() == "```":
                blocks.append(current)
                current = None
            else:
                current["lines"].append(line)
            continue
        m = re.match(r"^\s*<!--\s*(.*?)\s*-->\s*$", line)
        if m and MARKER.match(m.group(1)):
            parse_marker(MARKER.match(m.group(1)).group(1), where, problems, pending)
            continue
        if re.match(r"^```(sh|bash|shell)\s*$", line):
            current = pending
            current["where"] = where
            pending = new_block()
            continue
        if pending["subs"] or pending["needs"] or pending["skip"]:
            problems.append(f"{where}: a marker not followed by a ```sh block")
            pending = new_block()
    if current is not None:
        problems.append(f"{current['where']}: example block without its closing fence")
    if pending["subs"] or pending["needs"] or pending["skip"]:
        problems.append(f"{path}: a marker after the last example block")
    return blocks


PROGRAMS = {"terrain-gen", "wheely-sim", "ppo-train", "rollout", "selector-fit", "moe-run", "metrics"}
# The options that name an output file, by program.
OUTPUT_FLAGS = {"-o", "--output", "--preview", "--plot", "--checkpoint", "--export"}
PROGRAM_OUTPUT_FLAGS = {"ppo-train": {"-l", "--log"}, "chromium": {"--screenshot"}}


def named_outputs(script):
    """The files that the block's commands (the seven programs, chromium) are told to write."""
    names = []
    for line in script.replace("\\\n", " ").split("\n"):
        try:
            lexer = shlex.shlex(line, posix=True, punctuation_chars=True)
            lexer.whitespace_split = True
            lexer.commenters = "#"
            tokens = list(lexer)
        except ValueError:
            continue
        command = None
        for i, t in enumerate(tokens):
            if t and set(t) <= set("|&;()<>"):
                command = None
                continue
            if command is None:
                if t in PROGRAMS or t in PROGRAM_OUTPUT_FLAGS:
                    command = t
                continue
            flag, _, value = t.partition("=")
            if flag not in OUTPUT_FLAGS | PROGRAM_OUTPUT_FLAGS.get(command, set()):
                continue
            if not value and "=" not in t:
                if i + 1 >= len(tokens):
                    continue
                value = tokens[i + 1]
            if command == "chromium" and flag != "--screenshot":
                continue
            if value == "-" or not value:
                continue
            value = re.sub(r"\$\{[^}]*\}|\$[A-Za-z_][A-Za-z0-9_]*|\$[0-9]", "*", value)
            if value not in names:
                names.append(value)
    return names


def main():
    doc, out = sys.argv[1], sys.argv[2]
    problems = []
    blocks = man_blocks(doc, problems) if doc.endswith(".1") else markdown_blocks(doc, problems)
    if not blocks:
        problems.append(f"{doc}: no example blocks")
    for i, b in enumerate(blocks, 1):
        shown = "\n".join(b["lines"]) + "\n"
        script = shown
        for frm, to, where in b["subs"]:
            if frm not in script:
                problems.append(f"{where}: substitution '{frm}' matches nothing in its block")
            script = script.replace(frm, to)
        d = os.path.join(out, f"{i:02d}")
        os.makedirs(d, exist_ok=True)
        with open(os.path.join(d, "where"), "w") as f:
            f.write(b["where"] + "\n")
        with open(os.path.join(d, "shown"), "w") as f:
            f.write(shown)
        with open(os.path.join(d, "script"), "w") as f:
            f.write(script)
        with open(os.path.join(d, "outputs"), "w") as f:
            f.writelines(n + "\n" for n in named_outputs(script))
        with open(os.path.join(d, "needs"), "w") as f:
            f.writelines(c + "\n" for c in b["needs"])
        if b["skip"]:
            with open(os.path.join(d, "skip"), "w") as f:
                f.write(b["skip"] + "\n")
    for p in problems:
        print(p)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
