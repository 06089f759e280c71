#!/usr/bin/env python3
"""Lists the C++ function bodies longer than a limit (default 80 lines).

Usage: function_lengths.py [--limit N] [--allow FILE] SOURCE_DIR FOLDER...

A function body is a brace block that opens after a parameter list's ')' (possibly followed
by const, noexcept, override, an initializer list or a trailing return type) at namespace
or class scope; lambdas and blocks inside a body count towards the enclosing function.
Strings, character literals and comments are skipped. A body's length is the number of
lines from its signature's first line to its closing brace. --allow names a file of
"path:function" lines (data tables such as migrations) that may be longer; each must
still exist, so the list cannot go stale. Exit 1 when a body is over the limit.
"""
import argparse
import os
import re
import sys

SKIP_KEYWORDS = ("namespace", "struct", "class", "enum", "union", "extern")


def strip_code(text):
    """Returns text with comments, strings and char literals blanked (newlines kept)."""
    out = []
    i, n = 0, len(text)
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
        elif c == 'R' and text.startswith('R"', i) and (i == 0 or not text[i - 1].isalnum()):
            m = re.match(r'R"([^(\s]*)\(', text[i:])
            if not m:
                out.append(c)
                i += 1
                continue
            end = ")" + m.group(1) + '"'
            j = text.find(end, i + m.end())
            j = n if j < 0 else j + len(end)
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c in "\"'":
            if c == "'" and i > 0 and text[i - 1].isalnum() and i + 1 < n and text[i + 1].isalnum():
                out.append(" ")  # a digit separator (1'000)
                i += 1
                continue
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            out.append(re.sub(r"[^\n]", " ", text[i:j + 1]))
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def blank_preprocessor(text):
    lines = text.split("\n")
    keep = []
    cont = False
    for line in lines:
        if cont or line.lstrip().startswith("#"):
            cont = line.endswith("\\")
            keep.append("")
        else:
            keep.append(line)
    return "\n".join(keep)


def function_bodies(text):
    """Yields (name, first_line, last_line) of every function body in a source text."""
    code = blank_preprocessor(strip_code(text))
    line_of = []
    line = 1
    for ch in code:
        line_of.append(line)
        if ch == "\n":
            line += 1
    stack = []  # (kind, start_line, name) per open brace: kind 'scope' | 'function' | 'block'
    stmt_start = 0  # index where the current statement / declaration began
    for i, ch in enumerate(code):
        if ch == "{":
            in_function = any(kind == "function" for kind, _, _ in stack)
            head = code[stmt_start:i]
            kind, name = "block", ""
            if not in_function:
                kind, name = classify(head)
            first = line_of[stmt_start + len(head) - len(head.lstrip())] if head.strip() else line_of[i]
            stack.append((kind, first, name))
            stmt_start = i + 1
        elif ch == "}":
            if stack:
                kind, first, name = stack.pop()
                if kind == "function" and not any(k == "function" for k, _, _ in stack):
                    yield name, first, line_of[i]
            stmt_start = i + 1
        elif ch == ";":
            stmt_start = i + 1
        elif ch == ":" and not any(kind == "function" for kind, _, _ in stack):
            # access specifiers (public:) end a declaration head inside a class
            prev = code[stmt_start:i].strip()
            if prev in ("public", "private", "protected"):
                stmt_start = i + 1


def classify(head):
    """Tells whether a brace after `head` opens a function body, and its name."""
    flat = " ".join(head.split())
    if not flat:
        return "block", ""
    first_word = flat.split(" ", 1)[0]
    if first_word in SKIP_KEYWORDS or flat.startswith("template") and re.search(
            r"\b(struct|class|union)\b[^()]*$", flat):
        return "scope", ""
    if re.search(r"\b(struct|class|enum|union)\b\s*[\w:<>]*\s*(final\s*)?(:[^()]*)?$", flat):
        return "scope", ""
    if "=" in flat.split("(")[0] or flat.endswith("="):
        return "block", ""  # an initializer: T x = {...}, or a table
    m = re.search(r"([~\w:<>=!+\-*/\[\]&|^%]+)\s*\(", flat)
    if not m or ")" not in flat:
        return "block", ""
    return "function", m.group(1)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--limit", type=int, default=80)
    parser.add_argument("--allow", help="file of path:function lines allowed to be longer")
    parser.add_argument("--list", action="store_true", help="print every body over the limit, even allowed")
    parser.add_argument("src")
    parser.add_argument("folders", nargs="+")
    args = parser.parse_args()
    allowed = set()
    if args.allow:
        with open(args.allow) as f:
            for line in f:
                line = line.split("#", 1)[0].strip()
                if line:
                    allowed.add(line)
    seen_allowed = set()
    failures = 0
    for folder in args.folders:
        for root, _, files in os.walk(os.path.join(args.src, folder)):
            for name in sorted(files):
                if not name.endswith((".cc", ".h")):
                    continue
                path = os.path.join(root, name)
                rel = os.path.relpath(path, args.src)
                with open(path, encoding="utf-8") as f:
                    text = f.read()
                for fn, first, last in function_bodies(text):
                    length = last - first + 1
                    if length <= args.limit:
                        continue
                    key = f"{rel}:{fn}"
                    if key in allowed:
                        seen_allowed.add(key)
                        if not args.list:
                            continue
                    print(f"{rel}:{first}: {fn} is {length} lines (limit {args.limit})")
                    failures += key not in allowed
    for key in sorted(allowed - seen_allowed):
        print(f"{args.allow}: {key} is allowed but no longer over {args.limit} lines: drop it")
        failures += 1
    if failures:
        sys.exit(1)
    print(f"function lengths ok (limit {args.limit} lines)")


if __name__ == "__main__":
    main()
