#!/usr/bin/env python3
"""Checks that an HTML file is a well-formed, self-contained HTML5 page.

Usage: check_html.py FILE

Checks: the <!DOCTYPE html> declaration, <html lang>, <meta charset="utf-8">, a non-empty
<title>, every non-void element closed in order (no stray or self-closed ones), every table
with <thead> and <tbody>, every <img> with src and alt, no <script>/<link>/<iframe>/<object>/
<embed>, no absolute or remote reference, no bare '&' (text must be escaped), and every SVG it shows
that exists is well-formed XML (browsers show nothing of one that is not).

Prints each local file the page references (img src, a href) on its own line and exits 0;
on a problem prints every problem to stderr and exits 1.
"""
import os
import re
import sys
from xml.etree import ElementTree
from html.parser import HTMLParser

VOID = {"area", "base", "br", "col", "embed", "hr", "img", "input", "link", "meta", "source",
        "track", "wbr"}
FORBIDDEN = {"script", "link", "iframe", "object", "embed"}


class Checker(HTMLParser):
    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.stack = []
        self.errors = []
        self.refs = []
        self.doctype = None
        self.first_item = None
        self.lang = None
        self.charset = False
        self.title = ""
        self.tables = []

    def error_at(self, message):
        line, column = self.getpos()
        self.errors.append(f"line {line}, column {column}: {message}")

    def note_first(self, kind):
        if self.first_item is None:
            self.first_item = kind

    def handle_decl(self, decl):
        self.note_first("decl")
        self.doctype = decl

    def reference(self, attribute, value):
        if value is None or value == "":
            self.error_at(f"empty {attribute}")
            return
        if "://" in value or value.startswith("/") or value.startswith("data:"):
            self.error_at(f"{attribute}={value!r} is not a relative local file")
        self.refs.append(value.split("#")[0])

    def handle_starttag(self, tag, attrs):
        self.note_first("tag")
        a = dict(attrs)
        if tag in FORBIDDEN:
            self.error_at(f"<{tag}> has no place in a self-contained page")
        if tag == "html":
            self.lang = a.get("lang")
        if tag == "meta" and (a.get("charset") or "").lower() == "utf-8":
            self.charset = True
        if tag == "img":
            if not a.get("alt"):
                self.error_at("<img> without alt text")
            self.reference("src", a.get("src"))
        if tag == "a" and a.get("href") is not None and not a["href"].startswith("#"):
            self.reference("href", a["href"])
        if tag == "table":
            self.tables.append({"thead": False, "tbody": False, "line": self.getpos()[0]})
        if tag in ("thead", "tbody"):
            if not self.stack or self.stack[-1][0] != "table":
                self.error_at(f"<{tag}> outside a <table>")
            elif self.tables:
                self.tables[-1][tag] = True
        if tag not in VOID:
            self.stack.append((tag, self.getpos()))

    def handle_startendtag(self, tag, attrs):
        if tag not in VOID:
            self.error_at(f"<{tag}/> self-closed; HTML5 needs </{tag}>")
        self.handle_starttag(tag, attrs)
        if tag not in VOID:
            self.stack.pop()

    def handle_endtag(self, tag):
        if tag in VOID:
            self.error_at(f"end tag </{tag}> for a void element")
            return
        if not self.stack:
            self.error_at(f"</{tag}> closes nothing")
            return
        open_tag, (line, column) = self.stack.pop()
        if open_tag != tag:
            self.error_at(f"</{tag}> closes <{open_tag}> opened at line {line}, column {column}")

    def handle_data(self, data):
        if data.strip():
            self.note_first("text")
        if self.stack and self.stack[-1][0] == "title":
            self.title += data


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    with open(sys.argv[1], encoding="utf-8") as f:
        text = f.read()
    checker = Checker()
    checker.feed(text)
    checker.close()
    errors = checker.errors
    if checker.first_item != "decl" or (checker.doctype or "").lower() != "doctype html":
        errors.append("the page does not start with <!DOCTYPE html>")
    if not checker.lang:
        errors.append("<html> has no lang attribute")
    if not checker.charset:
        errors.append('no <meta charset="utf-8">')
    if not checker.title.strip():
        errors.append("no non-empty <title>")
    for tag, (line, column) in checker.stack:
        errors.append(f"<{tag}> opened at line {line}, column {column} is never closed")
    for table in checker.tables:
        if not (table["thead"] and table["tbody"]):
            errors.append(f"table at line {table['line']} lacks <thead> or <tbody>")
    # Every SVG the page shows must be well-formed XML (in UTF-8): a browser shows nothing of
    # one that is not.
    base = os.path.dirname(os.path.abspath(sys.argv[1]))
    for ref in checker.refs:
        path = os.path.join(base, ref)
        if ref.endswith(".svg") and os.path.exists(path):
            try:
                ElementTree.parse(path)
            except ElementTree.ParseError as error:
                errors.append(f"{ref}: not well-formed SVG ({error})")
    for number, line in enumerate(text.splitlines(), 1):
        if re.search(r"&(?!(?:[A-Za-z][A-Za-z0-9]*|#[0-9]+|#x[0-9A-Fa-f]+);)", line):
            errors.append(f"line {number}: bare '&' (unescaped text)")
    if errors:
        for e in errors:
            print(e, file=sys.stderr)
        return 1
    for ref in checker.refs:
        print(ref)
    return 0


if __name__ == "__main__":
    sys.exit(main())
