"""The config-key table in docs/workflow.md is the one the code validates against."""

from pathlib import Path

from mbs.workflow.config import SCHEMA, keys_markdown

DOC = Path(__file__).resolve().parents[2] / "docs" / "workflow.md"


def test_docs_list_every_config_key_as_the_schema_has_it():
    text = DOC.read_text()
    assert keys_markdown() in text, "docs/workflow.md is stale: paste the output of `mbs keys`"
    for section, keys in SCHEMA.items():
        for name in keys:
            assert f"`{section}.{name}" in text
