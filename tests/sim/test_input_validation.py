"""The simulator validates its input before simulating: bad numbers name file, line, element
and attribute; the console checks -i and -o first, caps runs, warns about empty scenarios and
keeps includes inside the scenario's folder; the simulate stage hashes the files a scenario
references, and only those."""

from __future__ import annotations

from pathlib import Path

import pytest

from crowdkit.errors import InputError, ScenarioError
from crowdkit.sim import AgentSpec, load_scenario_spec
from crowdkit.sim.__main__ import main
from crowdkit.sim.model import MAX_STEPS

ORCA = """<?xml version="1.0"?>
<Simulation delta_time="0.1" end_time="{end}">
  <World type="Infinite" />
  <Policies>
    <Policy id="0" OptimizationMethod="global" {policy}>
      <costfunction name="ORCA" {cost} />
    </Policy>
  </Policies>
  <Agents>
{agents}
  </Agents>
</Simulation>
"""
AGENT = '    <Agent {attrs}><pos x="{x}" y="0"/><goal x="5" y="0"/><Policy id="0"/></Agent>'


def _scenario(tmp_path, *, agent="", x="0", cost='range="5" timeHorizon="5"', policy="",
              end="1", n_agents=1, name="s.xml") -> Path:
    agents = "\n".join(AGENT.format(attrs=agent, x=x) for _ in range(n_agents))
    p = tmp_path / name
    p.write_text(ORCA.format(end=end, policy=policy, cost=cost, agents=agents))
    return p


@pytest.mark.parametrize("attrs, attribute, element", [
    ('pref_speed="-1"', "pref_speed", "Agent"),
    ('max_speed="-0.5"', "max_speed", "Agent"),
    ('max_acceleration="-5"', "max_acceleration", "Agent"),
    ('max_speed="inf"', "max_speed", "Agent"),
    ('rad="-0.3"', "rad", "Agent"),
    ('rad="nan"', "rad", "Agent"),
])
def test_bad_agent_numbers_name_file_line_element_and_attribute(tmp_path, attrs, attribute,
                                                                element):
    p = _scenario(tmp_path, agent=attrs)
    with pytest.raises(ScenarioError, match=f"{p}:10 <{element}>: attribute '{attribute}'"):
        load_scenario_spec(p)


@pytest.mark.parametrize("cost, policy, attribute, element", [
    ('range="-5" timeHorizon="5"', "", "range", "costfunction"),
    ('range="5" timeHorizon="-1"', "", "timeHorizon", "costfunction"),
    ('range="5" timeHorizon="0"', "", "timeHorizon", "costfunction"),
    ('range="5" maxNeighbors="2.5"', "", "maxNeighbors", "costfunction"),
    ('range="5"', 'RelaxationTime="-1"', "RelaxationTime", "Policy"),
    ('range="5"', 'SamplingAngle="720"', "SamplingAngle", "Policy"),
])
def test_out_of_range_policy_parameters_are_refused(tmp_path, cost, policy, attribute, element):
    p = _scenario(tmp_path, cost=cost, policy=policy)
    with pytest.raises(ScenarioError, match=f"<{element}>: attribute '{attribute}'"):
        load_scenario_spec(p)


def test_a_coordinate_beyond_a_million_metres_is_refused(tmp_path):
    with pytest.raises(ScenarioError, match="<pos>: attribute 'x' = '1e300' lies beyond"):
        load_scenario_spec(_scenario(tmp_path, x="1e300"))


def test_agent_records_refuse_negative_speeds_naming_the_field():
    with pytest.raises(InputError, match="pref_speed") as exc:
        AgentSpec(position=(0.0, 0.0), pref_speed=-1.0)
    assert exc.value.argument == "pref_speed"


def test_console_refuses_a_device_as_input_before_reading_it(capsys):
    assert main(["-i", "/dev/zero"]) == 2
    assert capsys.readouterr().err.strip() == "error: /dev/zero: not a regular file"


def test_console_refuses_a_file_as_output_folder_before_simulating(tmp_path, capsys):
    taken = tmp_path / "taken"
    taken.write_text("x")
    assert main(["-i", str(_scenario(tmp_path)), "-o", str(taken)]) == 2
    out = capsys.readouterr()
    assert "Time simulated" not in out.out
    assert out.err.strip() == f"error: {taken}: -o must be a folder, and this is a file"


def test_console_caps_a_huge_end_time_and_warns_about_no_agents(tmp_path, capsys):
    p = _scenario(tmp_path, end="1e12", n_agents=0)
    assert main(["-i", str(p), "--max-steps", "3"]) == 0
    out = capsys.readouterr()
    assert f"warning: {p}: the scenario has no agents" in out.err
    assert "running the first 3 (--max-steps)" in out.err
    assert "Time simulated: 0.3 seconds." in out.out


def test_the_default_step_cap_is_stated(capsys):
    with pytest.raises(SystemExit):
        main(["--help"])
    assert f"default {MAX_STEPS}" in capsys.readouterr().out


def test_includes_stay_inside_the_scenario_folder_unless_allowed(tmp_path, capsys):
    (tmp_path / "outside.xml").write_text(
        '<Policies><Policy id="0" OptimizationMethod="global">'
        '<costfunction name="ORCA" range="5"/></Policy></Policies>')
    (tmp_path / "scen").mkdir()
    p = tmp_path / "scen" / "s.xml"
    p.write_text('<Simulation delta_time="0.1" end_time="0.2"><World/>'
                 '<Policies file="../outside.xml"/></Simulation>')
    assert main(["-i", str(p)]) == 2
    assert "lies outside the scenario's folder" in capsys.readouterr().err
    assert main(["-i", str(p), "--allow-outside-includes"]) == 0
    assert load_scenario_spec(p).files == (str(p), str(tmp_path / "outside.xml"))


def test_simulate_stage_hashes_exactly_the_referenced_files(compose, tmp_path):
    from pipelines.run import build_stages

    scen = tmp_path / "scen"
    for sub in ("policies", "agents"):
        (scen / sub).mkdir(parents=True)
    src = Path(__file__).resolve().parents[2] / "crowdkit" / "sim" / "scenarios"
    for rel in ("Circle10-ORCA.xml", "policies/ORCA.xml", "agents/Circle10.xml"):
        (scen / rel).write_bytes((src / rel).read_bytes())
    (scen / "unrelated.xml").symlink_to(tmp_path / "missing.xml")  # unreadable, not referenced
    stages = build_stages(compose(["pipeline=[simulate]",
                                   f"sim.scenario={scen}/Circle10-ORCA.xml"]))
    assert [s.files for s in stages if s.name.startswith("simulate/")] == [
        (scen / "Circle10-ORCA.xml", scen / "policies" / "ORCA.xml", scen / "agents"
         / "Circle10.xml")]
