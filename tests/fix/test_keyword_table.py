"""The keyword table of fixes/README.md is the fix's own: parsed from the one table in
fixes/src/mbs_flow_keywords.cpp (name, kind, range, words, unit, meaning, default), row for row,
with the allowed values stated as the fix states them in its errors (value_text)."""

import re
from pathlib import Path

FIXES = Path(__file__).resolve().parents[2] / "fixes"
TOKEN = re.compile(r'"(?:[^"\\]|\\.)*"|&?[A-Za-z_][\w:]*|-?\d+(?:\.\d*)?(?:e-?\d+)?|[{},]')
FIELDS = ["name", "kind", "lower", "lo", "upper", "hi", "words", "unit", "meaning", "default",
          "derived", "real", "integer"]


def source_keywords() -> list[dict]:
    """The entries of KEYWORDS[] in the fix's source, adjacent string literals joined."""
    text = (FIXES / "src" / "mbs_flow_keywords.cpp").read_text()
    body = text[text.index("const Keyword KEYWORDS[] = {") + len("const Keyword KEYWORDS[] = "):]
    entries, fields, depth, last_string = [], [], 0, False
    for token in TOKEN.findall(re.sub(r"//[^\n]*", "", body)):
        if token == "{":
            depth += 1
            fields, last_string = [], False
        elif token == "}":
            depth -= 1
            if depth == 0:
                break
            entries.append(dict(zip(FIELDS, fields, strict=True)))
        elif token == ",":
            last_string = False
        elif token.startswith('"'):
            value = token[1:-1]
            if last_string:
                fields[-1] += value
            else:
                fields.append(value)
            last_string = True
        else:
            fields.append(token)
    return entries


def number(text: str) -> str:
    return "%g" % float(text)


def value_text(keyword: dict) -> str:
    """The allowed values as the fix words them (value_text in mbs_flow_keywords.cpp)."""
    def bounds():
        if keyword["lower"] == keyword["upper"] == "BOUND_OPEN":
            return f"between {number(keyword['lo'])} and {number(keyword['hi'])}"
        parts = []
        if keyword["lower"] != "BOUND_NONE":
            parts.append((">" if keyword["lower"] == "BOUND_OPEN" else ">=") + " " + number(keyword["lo"]))
        if keyword["upper"] != "BOUND_NONE":
            parts.append(("<" if keyword["upper"] == "BOUND_OPEN" else "<=") + " " + number(keyword["hi"]))
        return " and ".join(parts)

    kind = keyword["kind"]
    if kind == "KIND_REAL":
        text = bounds() + (f", or `{keyword['words']}`" if keyword["words"] else "")
    elif kind == "KIND_LEVEL":
        text = "number"
    elif kind == "KIND_COUNT":
        text = "integer " + bounds()
    elif kind == "KIND_SWITCH":
        text = "`yes` or `no`"
    else:
        words = [f"`{w}`" for w in keyword["words"].split("|")]
        text = ", ".join(words[:-1]) + " or " + words[-1]
    return text + (f" ({keyword['unit']})" if keyword["unit"] else "")


def readme_rows() -> list[list[str]]:
    """The rows of the keyword table under 'Syntax' in fixes/README.md."""
    text = (FIXES / "README.md").read_text()
    start = text.index("| keyword | value | meaning | default |")
    rows = []
    for line in text[start:].splitlines()[2:]:
        if not line.startswith("|"):
            break
        rows.append([cell.strip() for cell in line.strip("|").split(" | ")])
    return rows


def expected_rows() -> list[list[str]]:
    return [[f"`{k['name']}`", value_text(k), k["meaning"], k["default"]]
            for k in source_keywords()]


def test_readme_keyword_table_is_the_source_table():
    expected = expected_rows()
    assert len(expected) >= 26
    table = "\n".join("| " + " | ".join(row) + " |" for row in expected)
    assert readme_rows() == expected, "fixes/README.md should read:\n" + table


def test_every_keyword_is_parsed_from_the_table():
    """The fix has no keyword outside the table: the constructor parses through it alone."""
    source = (FIXES / "src" / "fix_mbs_flow.cpp").read_text()
    assert "parse_keywords(narg - 5, arg + 5, settings)" in source
    assert "strcmp(key," not in source
    names = [k["name"] for k in source_keywords()]
    assert len(names) == len(set(names))
