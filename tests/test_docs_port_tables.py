"""Port tables in docs/*.md are generated from the declarations, never typed by hand.

A table sits between ``<!-- ports: TYPE -->`` and ``<!-- /ports -->``; regenerate it with
``cosim blocks TYPE --markdown``. A hand-written table of ports outside such markers fails.
"""
from __future__ import annotations

import re
from pathlib import Path

import pytest

from cosim.describe import port_table

DOCS = sorted((Path(__file__).resolve().parents[1] / "docs").glob("*.md"))
EMBED = re.compile(r"<!-- ports: (\w+) -->\n(.*?)\n<!-- /ports -->", re.S)


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: p.name)
def test_embedded_port_tables_match_the_declarations(doc):
    text = doc.read_text()
    for type_name, table in EMBED.findall(text):
        assert table == port_table(type_name), (
            f"{doc.name}: the {type_name} port table is stale; regenerate it with "
            f"`cosim blocks {type_name} --markdown`")
    outside = EMBED.sub("", text)
    assert not re.search(r"^\| *port *\| *(dir|size)", outside, re.M), (
        f"{doc.name}: a hand-written port table; embed `cosim blocks TYPE --markdown` "
        "between <!-- ports: TYPE --> and <!-- /ports --> instead")
