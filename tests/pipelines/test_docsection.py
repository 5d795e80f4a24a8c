import re

import pytest

from pipelines.docsection import replace_section, write_command_section


def test_a_section_is_replaced_and_the_rest_kept(tmp_path):
    doc = tmp_path / "d.md"
    doc.write_text("intro\n<!-- t: begin -->\nold 1.0\n<!-- t: end -->\nafter\n")
    replace_section(doc, "t", "new 2.0\n")
    assert doc.read_text() == "intro\n<!-- t: begin -->\nnew 2.0\n<!-- t: end -->\nafter\n"


def test_a_missing_section_is_appended_under_its_heading_or_refused(tmp_path):
    doc = tmp_path / "d.md"
    doc.write_text("# Results\n")
    replace_section(doc, "r.x", "table", heading="x")
    assert doc.read_text() == "# Results\n\n## x\n\n<!-- r.x: begin -->\ntable\n<!-- r.x: end -->\n"
    doc.write_text("one marker only\n<!-- t: begin -->\n")
    with pytest.raises(SystemExit, match=r"d\.md: needs one line '<!-- t: begin -->'"):
        replace_section(doc, "t", "x")
    assert doc.read_text() == "one marker only\n<!-- t: begin -->\n"


def test_the_results_command_names_an_unknown_section(tmp_path, capsys):
    from pipelines import results

    doc = tmp_path / "results.md"
    for argv in (["imputation", "occlusionn", "paths.output_dir=x"], ["paths.output_dir=x"]):
        with pytest.raises(SystemExit):
            results.main([*argv, "--out", str(doc)])
    err = capsys.readouterr().err
    assert "unknown section 'occlusionn'" in err and "no section named" in err
    assert not doc.exists()                                      # refused before anything ran


def test_a_command_section_names_its_command_and_revision(tmp_path, monkeypatch):
    doc = tmp_path / "doc.md"
    doc.write_text("intro\n<!-- t: begin -->\nold\n<!-- t: end -->\nrest\n")
    monkeypatch.setattr("sys.argv", ["/anywhere/benchmarks/bench_x.py", "--docs"])
    write_command_section(doc, "t", "| a |", about="seed 0")
    text = doc.read_text()
    assert re.search(r"`python benchmarks/bench_x.py --docs` \(revision [0-9a-f]{40}(-dirty)?"
                     r"; seed 0\):\n\n\| a \|\n<!-- t: end -->\nrest\n$", text)
    assert "old" not in text and text.startswith("intro\n")
