"""Writes the example scenarios of this folder (UMANS XML format; the circles are UMANS's own
layouts, the others ours in UMANS's conventions).

Run ``python -m crowdkit.sim.scenarios._generate`` to regenerate; the files are committed.
Conventions follow UMANS's shipped examples: agents rad 0.3 m, pref_speed 1.3, max_speed 1.6,
Δt 0.1 s.
"""

from __future__ import annotations

import math
from pathlib import Path

HERE = Path(__file__).resolve().parent
AGENT = 'rad="0.3" pref_speed="1.3" max_speed="1.6"'

POLICIES = {
    "Dutra": '<Policy id="0" OptimizationMethod="gradient">\n'
             '\t\t<costfunction coeff="20" range="5" name="TtcaDca" sigmaTtca="1" sigmaDca="0.3" '
             'sigmaAngle_goal="2" sigmaSpeed_goal="2" />',
    "Karamouzas": '<Policy id="0" OptimizationMethod="sampling" SamplingType="regular" '
                  'SamplingBase="zero" SamplingBaseDirection="preferred velocity" '
                  'SamplingAngle="180" SpeedSamples="15" AngleSamples="19" '
                  'SamplingRadius="maximum speed" RelaxationTime="0" IncludeBaseAsSample="true">\n'
                  '\t\t<costfunction range="5" name="Karamouzas" />',
    "Moussaid": '<Policy id="0" OptimizationMethod="sampling" SamplingType="regular" '
                'SamplingBase="zero" SamplingBaseDirection="preferred velocity" '
                'SamplingAngle="180" SpeedSamples="5" AngleSamples="19" '
                'SamplingRadius="preferred speed" RelaxationTime="0.5">\n'
                '\t\t<costfunction range="5" name="Moussaid" />',
    "ORCA": '<Policy id="0" OptimizationMethod="global" RelaxationTime="0">\n'
            '\t\t<costfunction range="5" name="ORCA" timeHorizon="5" />',
    # not a UMANS preset: ORCA reacting to neighbours within 2 m only, which avoids the ring
    # standstill of Circle10; with ``--prevent-overlaps`` the circles run without overlaps
    "ORCA-ShortRange": '<Policy id="0" OptimizationMethod="global" RelaxationTime="0">\n'
                       '\t\t<costfunction range="2" name="ORCA" timeHorizon="5" />',
    "PLEdestrians": '<Policy id="0" OptimizationMethod="sampling" SamplingType="regular" '
                    'SamplingBase="zero" SamplingBaseDirection="unit" SamplingAngle="360" '
                    'SpeedSamples="4" AngleSamples="36" SamplingRadius="maximum speed" '
                    'RelaxationTime="0.5">\n'
                    '\t\t<costfunction range="5" name="PLEdestrians" t_min="0.5" t_max="3" />',
    "PowerLaw": '<Policy id="0" OptimizationMethod="gradient" RelaxationTime="0.5">\n'
                '\t\t<costfunction range="5" name="PowerLaw" />\n'
                '\t\t<costfunction name="GoalReachingForce" />',
    "RVO": '<Policy id="0" OptimizationMethod="sampling" SamplingType="random" '
           'SamplingBase="current velocity" SamplingBaseDirection="unit" SamplingAngle="360" '
           'RandomSamples="250" SamplingRadius="maximum acceleration" RelaxationTime="0">\n'
           '\t\t<costfunction range="5" name="RVO" />',
    "SocialForces": '<Policy id="0" OptimizationMethod="gradient" RelaxationTime="0.5">\n'
                    '\t\t<costfunction range="5" name="SocialForcesAvoidance" />\n'
                    '\t\t<costfunction name="GoalReachingForce" />',
    "FOEAvoidance": '<Policy id="0" OptimizationMethod="gradient" RelaxationTime="0.5">\n'
                    '\t\t<costfunction coeff="3" range="5" name="FOEAvoidance" />\n'
                    '\t\t<costfunction name="GoalReachingForce" />',
    "Paris": '<Policy id="0" OptimizationMethod="sampling" SamplingType="regular" '
             'SamplingBase="zero" SamplingBaseDirection="unit" SamplingAngle="360" '
             'SpeedSamples="4" AngleSamples="36" SamplingRadius="maximum speed" '
             'RelaxationTime="0">\n'
             '\t\t<costfunction range="5" name="Paris" />',
    "VanToll": '<Policy id="0" OptimizationMethod="sampling" SamplingType="regular" '
               'SamplingBase="zero" SamplingBaseDirection="preferred velocity" SamplingAngle="180" '
               'SpeedSamples="2" AngleSamples="19" SamplingRadius="preferred speed" '
               'RelaxationTime="0.25">\n'
               '\t\t<costfunction range="5" name="VanToll" />',
}
EIGHT = ("Dutra", "Karamouzas", "Moussaid", "ORCA", "PLEdestrians", "PowerLaw", "RVO",
         "SocialForces")


def _agent(x, y, gx, gy, extra=""):
    return (f'\t<Agent {AGENT}{extra}>\n\t\t<pos x="{x:.4f}" y="{y:.4f}" />\n'
            f'\t\t<goal x="{gx:.4f}" y="{gy:.4f}" />\n\t\t<Policy id="0" />\n\t</Agent>\n')


def _agents_file(name, rows):
    text = '<?xml version="1.0" encoding="utf-8"?>\n<Agents>\n' + "".join(rows) + "</Agents>\n"
    (HERE / "agents" / f"{name}.xml").write_text(text)


def _one_to_one(deg):
    t = math.radians(deg)
    dx, dy = math.cos(t), math.sin(t)
    return [_agent(-5, 0, 5, 0), _agent(-5 * dx, -5 * dy, 5 * dx, 5 * dy)]


# UMANS's examples/agents/Circle10.xml as written: radius 5 m, angles of about k·36.05° (not
# 360°/10, so the ring is not symmetric), to 0.1 mm; the last two agents are not exactly on that
# step (4.0681, −2.907 where 324.45° gives 4.0680, −2.9071), hence the table
UMANS_CIRCLE10 = ("5 0", "4.0425 2.9425", "1.5368 4.758", "-1.5575 4.7512", "-4.0553 2.9248",
                  "-5 -0.0218", "-4.0296 -2.9601", "-1.516 -4.7646", "1.5783 -4.7444",
                  "4.0681 -2.907")


def _circle(n):
    """UMANS's circle (its examples/agents/Circle<n>.xml), agent for agent, goal at the antipode
    (the position with both signs flipped). Circle10: the table above. Circle25/50: radius 7.5 m,
    agent at angle k·360°/n, six significant digits, listed as UMANS lists them (the right half of
    the upper half, its mirror image, then the lower half the same way); exactly symmetric."""
    if n == 10:
        xy = [tuple(p.split()) for p in UMANS_CIRCLE10]
    else:
        step, q = 360 / n, n // 4  # q + 1 angles in [0°, 90°)
        order = [*range(q + 1), *range(n // 2, n // 2 - q - 1 + n % 2, -1),
                 *range(n - 1, n - q - 1, -1), *range(n // 2 + 1, n // 2 + q + 1)]
        num = lambda v: "0" if abs(v) < 1e-9 else f"{v:.6g}"  # noqa: E731
        xy = [(num(7.5 * math.cos(math.radians(k * step))),
               num(7.5 * math.sin(math.radians(k * step))))
              for k in order]

    def neg(text):
        return text if text == "0" else text[1:] if text.startswith("-") else "-" + text

    return [f'\t<Agent {AGENT}>\n\t\t<pos x="{x}" y="{y}" />\n'
            f'\t\t<goal x="{neg(x)}" y="{neg(y)}" />\n\t\t<Policy id="0" />\n\t</Agent>\n'
            for x, y in xy]


def _crossing(n_side=5, spacing=1.0, dist=10.0):
    rows = []
    off = (n_side - 1) * spacing / 2
    for r in range(n_side):
        for c in range(n_side):
            u, w = c * spacing - off, r * spacing - off
            rows.append(_agent(-dist + u, w, dist + 10 + u, w))  # heading +x
    for r in range(n_side):
        for c in range(n_side):
            u, w = c * spacing - off, r * spacing - off
            rows.append(_agent(u, -dist + w, u, dist + 10 + w))  # heading +y
    return rows


def _one_way(n_rows=5, n_cols=8):
    return [_agent(-15 + 1.0 * c, -2 + 1.0 * r, 15 + 1.0 * c, -2 + 1.0 * r,
                   ' remove_at_goal="true"')
            for r in range(n_rows) for c in range(n_cols)]


def _corridor():
    rows = [_agent(-12 + 1.5 * k, -1.0 + (k % 3) * 1.0, 18, -1.0 + (k % 3) * 1.0) for k in range(9)]
    rows += [_agent(12 - 1.5 * k, -1.0 + ((k + 1) % 3) * 1.0, -18, -1.0 + ((k + 1) % 3) * 1.0)
             for k in range(9)]
    return rows


def _toric():
    return [_agent(-4 + 2.0 * c, -4 + 2.0 * r, 1000.0, -4 + 2.0 * r) for r in range(5)
            for c in range(4)]


def _simulation(agents, policy, end=100, world='<World type="Infinite" />'):
    return ('<?xml version="1.0" encoding="utf-8"?>\n'
            f'<Simulation delta_time="0.1" end_time="{end}">\n\t{world}\n'
            f'\t<Policies file="policies/{policy}.xml" />\n'
            f'\t<Agents file="agents/{agents}.xml" />\n</Simulation>\n')


def main() -> None:
    (HERE / "policies").mkdir(exist_ok=True)
    (HERE / "agents").mkdir(exist_ok=True)
    (HERE / "obstacles").mkdir(exist_ok=True)
    for name, body in POLICIES.items():
        (HERE / "policies" / f"{name}.xml").write_text(
            '<?xml version="1.0" '
            f'encoding="utf-8"?>\n<Policies>\n\t{body}\n\t</Policy>\n</Policies>\n')
    for deg in (90, 135, 180):
        _agents_file(f"1to1-{deg}Degrees", _one_to_one(deg))
    for n in (10, 25, 50):
        _agents_file(f"Circle{n}", _circle(n))
    _agents_file("25to25-90Degrees", _crossing())
    _agents_file("OneWayFlow40", _one_way())
    _agents_file("Corridor18", _corridor())
    _agents_file("Toric20", _toric())
    walls = ('<?xml version="1.0" encoding="utf-8"?>\n<Obstacles>\n'
             '\t<Obstacle>\n\t\t<Point x="-20" y="3" />\n\t\t<Point x="20" y="3" />\n'
             '\t\t<Point x="20" y="3.5" />\n\t\t<Point x="-20" y="3.5" />\n\t</Obstacle>\n'
             '\t<Obstacle>\n\t\t<Point x="-20" y="-3.5" />\n\t\t<Point x="20" y="-3.5" />\n'
             '\t\t<Point x="20" y="-3" />\n\t\t<Point x="-20" y="-3" '
             '/>\n\t</Obstacle>\n</Obstacles>\n')
    (HERE / "obstacles" / "Corridor.xml").write_text(walls)
    scenarios = {
        "1to1-90Degrees": ("1to1-90Degrees", 20), "1to1-135Degrees": ("1to1-135Degrees", 20),
        "1to1-180Degrees": ("1to1-180Degrees", 100), "Circle10": ("Circle10", 100),
        "Circle25": ("Circle25", 100), "Circle50": ("Circle50", 100),
        "25to25-90Degrees": ("25to25-90Degrees", 40), "OneWayFlow40": ("OneWayFlow40", 40),
    }
    for scen, (agents, end) in scenarios.items():
        for pol in EIGHT:
            (HERE / f"{scen}-{pol}.xml").write_text(_simulation(agents, pol, end))
    for n in (10, 25, 50):  # circles run to UMANS's end_time of 100 s
        (HERE / f"Circle{n}-ORCA-ShortRange.xml").write_text(_simulation(f"Circle{n}",
                                                                         "ORCA-ShortRange", 100))
    for n in (25, 50):  # as UMANS: the three other policies on Circle25 and Circle50
        for pol in ("FOEAvoidance", "Paris", "VanToll"):
            (HERE / f"Circle{n}-{pol}.xml").write_text(_simulation(f"Circle{n}", pol, 100))
    corridor_world = ('<World type="Infinite">\n\t\t<Obstacles file="obstacles/Corridor.xml" '
                      '/>\n\t</World>')
    for pol in EIGHT:
        (HERE / f"Corridor-{pol}.xml").write_text(_simulation("Corridor18", pol, 40,
                                                              corridor_world))
    (HERE / "Toric-ORCA.xml").write_text(
        _simulation("Toric20", "ORCA", 30, '<World type="Toric" width="10" height="10" />'))
    (HERE / "Toric-SocialForces.xml").write_text(
        _simulation("Toric20", "SocialForces", 30, '<World type="Toric" width="10" height="10" />'))
    (HERE / "Circle25.xml").write_text(
        '<?xml version="1.0" encoding="utf-8"?>\n<configPath path="Circle25-ORCA.xml" />\n')


if __name__ == "__main__":
    main()
