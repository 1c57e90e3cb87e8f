"""The keyword table of fixes/README.md is the fix's own: parsed from the one table in
fixes/src/mbs_flow_keywords.cpp (name, kind, range, words, unit, meaning, default, config key),
row for row, with the allowed values stated as the fix states them in its errors (value_text).
And one default, one name: every keyword that `mbs run` sets from a config key has that key's
name and its default (workflow/config.py SCHEMA), so that a fix line without the keyword does what
`mbs run` does without the key; the deck templates pass each key to its keyword."""

import re
from pathlib import Path

from mbs import physics
from mbs.workflow import config as cfg

FIXES = Path(__file__).resolve().parents[2] / "fixes"
TOKEN = re.compile(r'"(?:[^"\\]|\\.)*"|&?[A-Za-z_][\w:]*|-?\d+(?:\.\d*)?(?:e-?\d+)?|[{},]')
FIELDS = ["name", "kind", "lower", "lo", "upper", "hi", "words", "unit", "meaning", "default",
          "derived", "config", "real", "integer"]
TEMPLATES = Path(__file__).resolve().parents[2] / "inputs" / "templates"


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
    start = text.index("| keyword | value | meaning | default | config key |")
    rows = []
    for line in text[start:].splitlines()[2:]:
        if not line.startswith("|"):
            break
        rows.append([cell.strip() for cell in line.strip("|").split(" | ")])
    return rows


def expected_rows() -> list[list[str]]:
    return [[f"`{k['name']}`", value_text(k), k["meaning"], k["default"],
             f"`{k['config']}`" if k["config"] else "-"] for k in source_keywords()]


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


def schema_default(keyword: dict):
    """The fix's default as the config writes it: a number, a bool or a word."""
    text = keyword["default"]
    if keyword["kind"] == "KIND_SWITCH":
        return text == "yes"
    if keyword["kind"] == "KIND_CHOICE":
        return text
    return int(text) if keyword["kind"] == "KIND_COUNT" else float(text)


def test_one_name_and_one_default_with_the_workflow():
    """Each keyword with a config key is named as the key, and without it the fix does what the
    workflow does without the key: the same default, or (a default the fix derives from the
    grains) the key's 0, which `mbs run` leaves to the fix."""
    mapped = [k for k in source_keywords() if k["config"]]
    assert len(mapped) >= 20
    for keyword in mapped:
        section, key = keyword["config"].split(".")
        assert key in cfg.SCHEMA[section], keyword["config"]
        assert key == keyword["name"], f"fix keyword {keyword['name']} is config key {keyword['config']}"
        default = cfg.SCHEMA[section][key].default
        if keyword["derived"] == "true":
            assert default == 0, f"{keyword['config']}: 0 (the fix's own default), got {default!r}"
        else:
            assert schema_default(keyword) == default, (
                f"fix {keyword['name']} defaults to {keyword['default']}, "
                f"config {keyword['config']} to {default!r}")
    # the keywords without a key: the workflow's value is the fix's default, or no keyword
    unmapped = {k["name"]: k for k in source_keywords() if not k["config"]}
    assert float(unmapped["g"]["default"]) == physics.GRAVITY
    turbulence_h = (FIXES / "src" / "mbs_flow_turbulence.h").read_text()
    frequency = re.search(r"constexpr double DRAW_FREQUENCY = ([0-9.]+);", turbulence_h).group(1)
    assert float(frequency) == physics.TURBULENCE_FREQUENCY


def fix_lines_of_templates() -> dict[str, str]:
    lines = {}
    for path in sorted(TEMPLATES.rglob("*.j2")):
        for line in path.read_text().splitlines():
            if re.match(r"^fix\s+flow\s+mobile\s+mbs_flow\s", line):
                lines[str(path.relative_to(TEMPLATES))] = line
    return lines


def test_the_decks_pass_each_config_key_to_its_keyword():
    """In the run decks' fix line each keyword takes the value of its own config key."""
    keywords = {k["name"]: k for k in source_keywords()}
    lines = fix_lines_of_templates()
    assert sorted(lines) == ["liggghts/system.lmp.j2", "system.lmp.j2"]
    for path, line in lines.items():
        words = re.sub(r"\{%.*?%\}", " ", line.split("mbs_flow", 1)[1])    # the template's tags
        pairs = re.findall(r"(?:^|\s)([a-z_]+) (\{\{[^}]*\}\}|[a-z]+)", words)
        named = {name for name, _ in pairs}
        assert "fluid" in named, f"{path}: the deck names its flow mode"
        for name, value in pairs:
            if name == "ustar":
                continue
            assert name in keywords, f"{path}: {name} is no fix keyword"
            config = keywords[name]["config"]
            if config and value.startswith("{{"):
                assert config.split(".")[1] in value, f"{path}: {name} takes {value}, not {config}"
