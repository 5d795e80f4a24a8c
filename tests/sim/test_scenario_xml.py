"""Scenario XML: includes, configPath, errors with file/element/line, hostile XML refused."""

from __future__ import annotations

from pathlib import Path

import pytest

from crowdkit.errors import ScenarioError
from crowdkit.sim import behaviour_table, load_scenario_spec, plot_policy_comparison
from crowdkit.sim.__main__ import main
from crowdkit.sim.plot import compare_policies

SCEN = Path(__file__).resolve().parents[2] / "crowdkit" / "sim" / "scenarios"

GOOD = """<?xml version="1.0"?>
<Simulation delta_time="0.1" end_time="1">
  <World type="Infinite" />
  <Policies>
    <Policy id="0" OptimizationMethod="gradient" RelaxationTime="0.5">
      <costfunction name="GoalReachingForce" />
    </Policy>
  </Policies>
  <Agents>
    <Agent rad="0.3"><pos x="0" y="0"/><goal x="5" y="0"/><Policy id="0"/></Agent>
  </Agents>
</Simulation>
"""


def _write(tmp_path, text, name="s.xml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_includes_and_defaults():
    sc = load_scenario_spec(SCEN / "Corridor-Karamouzas.xml")
    pol = sc.policies[0]
    assert pol.method == "sampling" and pol.sampling.speed_samples == 15
    assert pol.sampling.angle_samples == 19 and pol.sampling.include_base
    assert pol.sampling.n_candidates() == 1 + 14 * 19
    assert len(sc.obstacles) == 2 and len(sc.agents) == 18 and sc.n_steps() == 400
    assert sc.agents[0].radius_m == 0.3 and sc.agents[0].max_acceleration == 5.0


def test_config_path_redirect():
    sc = load_scenario_spec(SCEN / "Circle25.xml")
    assert sc.name == "Circle25" and len(sc.agents) == 25 and sc.policies[0].method == "global"


@pytest.mark.parametrize("old, new, line, what", [
    ('<World type="Infinite" />', '<World type="Infinite" colour="red"/>', 3, "unknown attribute"),
    ('<costfunction name="GoalReachingForce" />', '<costfunction name="Nope" />', 6,
     "unknown cost function"),
    ('<costfunction name="GoalReachingForce" />', '<costfunction name="ORCA" tau="3"/>', 6,
     "unknown attribute"),
    ('<goal x="5" y="0"/>', '<goal x="5" y="0"/><target/>', 10, "unknown element"),
    ('delta_time="0.1"', 'delta_time="-1"', 2, "positive"),
    ('<Policy id="0"/></Agent>', '<Policy id="3"/></Agent>', 10, "not defined"),
    ('RelaxationTime="0.5"', 'RelaxationTime="0.5" SamplingType="grid"', 5, "SamplingType"),
    ('end_time="1"', 'end_time="1" symmetry_breaking="-0.01"', 2, "symmetry_breaking"),
])
def test_errors_name_file_element_line(tmp_path, old, new, line, what):
    p = _write(tmp_path, GOOD.replace(old, new))
    with pytest.raises(ScenarioError, match=what) as e:
        load_scenario_spec(p)
    assert e.value.line == line and e.value.path == str(p.resolve())


def test_symmetry_breaking_from_xml_argument_and_cli(tmp_path, capsys):
    # ε of the engine's draw: the default 0.01 m/s (0 with umans_bugs), the <Simulation>
    # attribute, and the loader argument / CLI flag over both
    plain = _write(tmp_path, GOOD)
    assert load_scenario_spec(plain).symmetry_breaking_eps == 0.01
    assert load_scenario_spec(plain, umans_bugs=True).symmetry_breaking_eps == 0.0
    own = _write(tmp_path, GOOD.replace('end_time="1"', 'end_time="1" symmetry_breaking="0.03"'),
                 "e.xml")
    assert load_scenario_spec(own).symmetry_breaking_eps == 0.03
    assert load_scenario_spec(own, umans_bugs=True).symmetry_breaking_eps == 0.03
    assert load_scenario_spec(own, symmetry_breaking_mps=0.0).symmetry_breaking_eps == 0.0
    assert main(["-i", str(own), "--symmetry-breaking", "-1"]) == 2
    assert "symmetry_breaking_mps" in capsys.readouterr().err


def test_missing_include(tmp_path):
    p = _write(tmp_path, GOOD.replace('<Agents>', '<Agents file="agents/none.xml"/><Nope>')
               .replace('</Agents>', '</Nope>'))
    with pytest.raises(ScenarioError):
        load_scenario_spec(p)
    p = _write(tmp_path,
               '<Simulation delta_time="0.1"><World/><Policies file="p/none.xml"/></Simulation>')
    with pytest.raises(ScenarioError, match="included file not found") as e:
        load_scenario_spec(p)
    assert e.value.element == "Policies" and e.value.line == 1


def test_billion_laughs_refused(tmp_path):
    bomb = ('<?xml version="1.0"?>\n<!DOCTYPE lolz [<!ENTITY lol "lol">'
            '<!ENTITY lol2 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">]>\n'
            '<Simulation delta_time="0.1">&lol2;</Simulation>')
    with pytest.raises(ScenarioError, match="hostile"):
        load_scenario_spec(_write(tmp_path, bomb))


def test_external_entity_refused(tmp_path):
    secret = _write(tmp_path, "secret", "secret.txt")
    xxe = (f'<?xml version="1.0"?>\n<!DOCTYPE s [<!ENTITY x SYSTEM "file://{secret}">]>\n'
           '<Simulation delta_time="0.1">&x;</Simulation>')
    with pytest.raises(ScenarioError, match="hostile"):
        load_scenario_spec(_write(tmp_path, xxe))


def test_malformed_xml_line(tmp_path):
    with pytest.raises(ScenarioError, match="well-formed") as e:
        load_scenario_spec(_write(tmp_path,
                                  '<Simulation delta_time="0.1">\n<World>\n</Simulation>'))
    assert e.value.line == 3


def test_cli_csv_and_parquet(tmp_path, capsys):
    import pandas as pd

    scen = _write(tmp_path, GOOD)
    assert main(["-i", str(scen), "-o", str(tmp_path / "csv")]) == 0
    assert (tmp_path / "csv" / "output_0.csv").read_text().count("\n") == 10
    assert main(["-i", str(scen), "-o", str(tmp_path / "pq"), "--format", "parquet"]) == 0
    df = pd.read_parquet(tmp_path / "pq" / "s.parquet")
    assert len(df) == 10 and (df["scene"] == "s").all() and (df["dataset"] == "umans").all()
    assert main(["-i", str(tmp_path / "missing.xml")]) == 2
    assert "Computation time used" in capsys.readouterr().out


def test_policy_comparison_figure():
    base = load_scenario_spec(SCEN / "1to1-90Degrees-ORCA.xml")
    names = ["Dutra", "Karamouzas", "Moussaid", "ORCA", "PLEdestrians", "PowerLaw", "RVO",
             "SocialForces"]
    pols = {n: load_scenario_spec(SCEN / f"1to1-90Degrees-{n}.xml").policies[0] for n in names}
    res = compare_policies(scenario=base, policies=pols, n_steps=30)
    goals = {0: (5.0, 0.0), 1: (0.0, 5.0)}
    table = behaviour_table(res)
    fig = plot_policy_comparison(trajectories={k: r.trajectories for k, r in res.items()},
                                 goals=goals, table=table)
    visible = [ax for ax in fig.axes if ax.get_visible()]
    assert [ax.get_title().split("\n")[0] for ax in visible] == names
    assert visible[3].get_title() == "ORCA\n0/2 at goal, 0 overlaps"  # 3 s: nobody there yet
    assert all(len(ax.lines) == 4 for ax in visible)  # 2 agents × (path + goal cross)
    # end disks outlined: not at the goal
    assert all(len(ax.patches) == 2 and ax.patches[0].get_edgecolor()[:3] == (0, 0, 0)
               for ax in visible)


AGENTS_UMANS_STYLE = """<?xml version="1.0" encoding="utf-8"?>
<!------------------------------------->
<Simulation delta_time="0.1" end_time="1"/>
<Agents>
  <!-- two agents --->
  <Agent rad="0.3"><pos x="0" y="0"/><goal x="5" y="0"/><Policy id="0"/></Agent>
  <Agent rad="0.3"><pos x="0" y="2"/><goal x="5" y="2"/><Policy id="0"/></Agent>
</Agents>
"""


def test_umans_tolerances_load_with_warnings_naming_file_and_line(tmp_path, capsys):
    # what TinyXML reads and XML does not: dash-run comments and several top-level elements
    agents = _write(tmp_path, AGENTS_UMANS_STYLE, "agents.xml")
    scen = _write(tmp_path, GOOD.replace(GOOD[GOOD.index("  <Agents>"):GOOD.index("</Simulation>")],
                                         '  <Agents file="agents.xml"/>\n'))
    with pytest.warns(UserWarning) as rec:
        sc = load_scenario_spec(scen)
    assert len(sc.agents) == 2 and sc.agents[1].position == (0.0, 2.0)
    msgs = sorted(str(w.message) for w in rec)
    assert len(msgs) == 3
    assert msgs[0].startswith(f"{agents}:2: comment with '--'")
    assert msgs[1].startswith(f"{agents}:4: 2 top-level elements")
    assert "<Simulation> (line 3), <Agents> (line 4)" in msgs[1]
    assert msgs[2].startswith(f"{agents}:5: comment with '--'")
    # the main file itself may have the same tolerances; the CLI runs it
    main_text = ("<!---- UMANS scenario ---->\n" + GOOD.replace("<?xml version=\"1.0\"?>\n", "")
                 + "<Extra/>\n")
    scen2 = _write(tmp_path, main_text, "main.xml")
    capsys.readouterr()
    assert main(["-i", str(scen2), "-o", str(tmp_path / "out")]) == 0
    assert (tmp_path / "out" / "output_0.csv").read_text().count("\n") == 10
    err = capsys.readouterr().err.splitlines()
    assert err[0] == (f"warning: {scen2}:1: comment with '--' inside, not allowed in XML; "
                      "read as a comment, as UMANS (TinyXML) does")
    assert err[1].startswith(f"warning: {scen2}:13: 2 top-level elements")


@pytest.mark.parametrize("text, what", [
    ('<?xml version="1.0"?>\n<!DOCTYPE Agents>\n<!-------->\n<Agents/>\n<Simulation/>',
     "DTDForbidden"),
    ('<?xml version="1.0"?>\n<!------>\n<!DOCTYPE a [<!ENTITY e "x">]>\n<Agents>&e;</Agents>',
     "DTDForbidden"),
    ('<!DOCTYPE Simulation>\n<Simulation delta_time="0.1"/>', "DTDForbidden"),
])
def test_tolerant_pass_still_refuses_dtds_and_entities(tmp_path, text, what):
    with pytest.raises(ScenarioError, match=f"hostile XML \\({what}"):
        load_scenario_spec(_write(tmp_path, text))


def test_tolerant_pass_keeps_other_errors_with_their_line(tmp_path):
    # a dash-run comment is forgiven, the unclosed element after it is not (and no warning:
    # nothing is loaded)
    text = '<Simulation delta_time="0.1">\n<!----->\n<World>\n</Simulation>'
    with pytest.raises(ScenarioError, match="well-formed") as e:
        load_scenario_spec(_write(tmp_path, text))
    assert e.value.line == 4
