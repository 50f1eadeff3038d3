"""hexocp.bench.callgrind.dump_total reads a dump's instruction count from its summary or totals line."""

from hexocp.bench.callgrind import dump_total

HEADER = "# callgrind format\nversion: 1\ndesc: Trigger: Client Request: tick_12\nevents: Ir\n"


def test_the_summary_line_gives_the_count():
    assert dump_total(HEADER + "summary: 20230\nfn=(1) main\n16 5\ntotals: 20230\n") == 20230


def test_a_dump_with_only_totals_gives_those():
    assert dump_total(HEADER + "fn=(1) main\n16 5\ntotals: 31807\n") == 31807


def test_a_text_without_either_gives_none():
    assert dump_total(HEADER + "fn=(1) main\n16 5\n") is None
    assert dump_total("") is None
