#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""No function in src/ or apps/ longer than 120 lines unless a comment says why.

Finds every function body (free functions, member functions defined in or out of their class,
constructors; lambdas count toward the function that holds them) with a small C++ scanner:
comments, string and character literals are blanked first, then braces are matched. A body
counts from the line of its signature to its closing brace. A longer function passes only when
one of the six lines above its signature has a comment starting `// long function:` followed by
the reason (CONTRIBUTING.md).

    python3 scripts/check-function-length.py [ROOT] [--limit N]

Exit status 1 and one line per offending function when any is over the limit, else 0.
"""
import pathlib
import re
import sys

LIMIT = 120
NOT_FUNCTIONS = re.compile(r"\b(namespace|struct|class|enum|union)\b")
CONTROL = re.compile(r"^\s*(if|for|while|switch|catch|do|else|try|return)\b")


def blank_comments_and_strings(text):
    """The text with comments and literals replaced by spaces (newlines kept)."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif text.startswith('R"', i):
            m = re.match(r'R"([^(]*)\(', text[i:])
            end = text.find(")" + m.group(1) + '"', i) if m else -1
            j = n if end < 0 else end + len(m.group(1)) + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            out.append(re.sub(r"[^\n]", " ", text[i:j + 1]))
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def functions(text):
    """(first line, last line, signature) of every function body outside other functions."""
    code = blank_comments_and_strings(text)
    stack = []  # per open brace: True if it is a function body (or inside one)
    found = []
    last_stop = 0  # where the current declaration began (after the last ; { or })
    for pos, c in enumerate(code):
        if c == "{":
            inside = bool(stack) and stack[-1][0]
            head = code[last_stop:pos]
            is_fn = False
            if not inside:
                h = " ".join(head.split())
                if (")" in h and "(" in h and not NOT_FUNCTIONS.search(h.split("(")[0])
                        and not re.search(r"=\s*$", h) and not CONTROL.match(h)):
                    is_fn = True
            start = last_stop + len(head) - len(head.lstrip())
            stack.append((inside or is_fn, is_fn, start, head.strip()))
            last_stop = pos + 1
        elif c == "}":
            if stack:
                _, is_fn, start, head = stack.pop()
                if is_fn:
                    first = code.count("\n", 0, start) + 1
                    last = code.count("\n", 0, pos) + 1
                    found.append((first, last, " ".join(head.split())[:90]))
            last_stop = pos + 1
        elif c == ";":
            if not (stack and stack[-1][0]):
                last_stop = pos + 1
    return found


def main(argv):
    root = pathlib.Path(argv[1]) if len(argv) > 1 and not argv[1].startswith("--") else pathlib.Path(".")
    limit = int(argv[argv.index("--limit") + 1]) if "--limit" in argv else LIMIT
    bad = []
    for sub in ("src", "apps"):
        for path in sorted((root / sub).rglob("*")):
            if path.suffix not in (".cpp", ".hpp", ".h", ".cc"):
                continue
            text = path.read_text(encoding="utf-8", errors="replace")
            lines = text.split("\n")
            for first, last, sig in functions(text):
                length = last - first + 1
                if length <= limit:
                    continue
                above = lines[max(0, first - 7):first - 1]
                if any(re.match(r"\s*// long function: \S", l) for l in above):
                    continue
                bad.append(f"{path.relative_to(root)}:{first}: {length} lines: {sig}")
    for b in bad:
        print(b)
    if bad:
        print(f"check-function-length: {len(bad)} function(s) over {limit} lines without a "
              "'// long function: why' comment")
        return 1
    print(f"check-function-length: no function in src/ or apps/ over {limit} lines")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
