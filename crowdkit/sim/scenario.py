"""UMANS scenario XML, read as UMANS's ``CrowdSimulator::FromConfigFile`` does.

    <Simulation delta_time="0.1" end_time="100">
      <World type="Infinite|Toric" width=".." height="..">
      <Obstacles file=".."/> | <Obstacles><Obstacle><Point x y/>…
      <Policies file=".."/> | <Policies><Policy id OptimizationMethod … ><costfunction name coeff
                                range …/>
      <Agents file=".."/>   | <Agents><Agent id rad pref_speed max_speed max_acceleration
                                remove_at_goal start_time><pos x y/><goal x y/><Policy id/></Agent>
    </Simulation>

or a file holding only ``<configPath path=".."/>``; ``file=`` and ``path=`` are relative to the
including file. Parsing goes through ``defusedxml``'s SAX parser (no DTDs, entities or external
references) with a locator: unlike UMANS, which warns and goes on, an unknown element,
attribute, cost function or parameter, a bad value or a missing include is a
:class:`ScenarioError` naming the file, element and line. Two things TinyXML-2 accepts in real
UMANS files (several top-level elements; comments holding ``--``) are rewritten by a pre-pass
that keeps line numbers and emits a :class:`UmansFileWarning`. Accepted extras: ``mass`` and
``<color r g b/>`` on agents (ignored); ``symmetry_breaking`` on ``<Simulation>`` (ε, m/s).
"""

from __future__ import annotations

import dataclasses
import io
import re
import warnings
import xml.sax
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from defusedxml import DefusedXmlException
from defusedxml.expatreader import DefusedExpatParser

from crowdkit.errors import InputError, ScenarioError
from crowdkit.sim.costs import REGISTRY
from crowdkit.sim.model import AgentSpec, Scenario, World
from crowdkit.sim.policy import (
    OPTIMISATION_METHODS,
    SAMPLING_BASES,
    SAMPLING_DIRECTIONS,
    SAMPLING_RADII,
    SAMPLING_TYPES,
    Policy,
    SamplingParameters,
)

_MAX_INCLUDE_DEPTH = 16
MAX_SCENARIO_BYTES = 64 * 2**20  # a scenario file larger than this is refused unread
MAX_COORDINATE_M = 1.0e6  # |x|, |y| of positions, goals, obstacle points and the world's size


@dataclass
class _Node:
    tag: str
    attrib: dict[str, str]
    line: int
    path: Path
    children: list[_Node] = field(default_factory=list)

    def error(self, msg: str) -> ScenarioError:
        return ScenarioError(msg, path=self.path, element=self.tag, line=self.line)


class _Builder(xml.sax.ContentHandler):
    def __init__(self, path: Path):
        super().__init__()
        self.path = path
        self.stack: list[_Node] = []
        self.root: _Node | None = None

    def startElement(self, name, attrs):
        line = self._locator.getLineNumber() if self._locator else None
        node = _Node(name, {k: attrs[k] for k in attrs.getNames()}, line, self.path)
        if self.stack:
            self.stack[-1].children.append(node)
        else:
            self.root = node
        self.stack.append(node)

    def endElement(self, name):
        self.stack.pop()


class ScenarioWarning(UserWarning):
    """Something in a scenario that is legal but probably not meant (e.g. no agents)."""


class UmansFileWarning(ScenarioWarning):
    """A file that is not well-formed XML but that UMANS reads, read as UMANS reads it."""


@dataclass
class _Includes:
    """The files a scenario references (in reading order) and the folder they must stay in."""

    root: Path
    allow_outside: bool
    files: list[Path] = field(default_factory=list)

    def add(self, node: _Node, name: str, what: str) -> Path:
        """The file ``name`` (relative to ``node``'s file) that ``node`` includes, checked."""
        target = (node.path.parent / name).resolve()
        if not self.allow_outside and not target.is_relative_to(self.root):
            raise node.error(f"{what} {name} (resolved to {target}) lies outside the scenario's "
                             f"folder {self.root} (--allow-outside-includes permits it)")
        if not target.is_file():
            raise node.error(f"{what} not found: {name} (resolved to {target})")
        self.files.append(target)
        return target


_WRAPPER = "crowdkit-umans-top-level"
_COMMENT = re.compile(rb"<!--(.*?)-->", re.S)
_DECLARATION = re.compile(rb"\A(\xef\xbb\xbf)?\s*<\?xml[^>]*\?>")


def _line_of(data: bytes, offset: int) -> int:
    return data.count(b"\n", 0, offset) + 1


def _umans_tolerant(data: bytes, path: Path) -> tuple[bytes, list[str]]:
    """The two TinyXML tolerances (module docstring) as a rewrite of the bytes, with the notes
    to warn about; the bytes come back unchanged when neither applies."""
    notes: list[str] = []

    def fix_comment(m: re.Match) -> bytes:
        body = m.group(1)
        if b"--" not in body and not body.endswith(b"-"):
            return m.group(0)
        notes.append(f"{path}:{_line_of(data, m.start())}: comment with '--' inside, not allowed "
                     "in XML; read as a comment, as UMANS (TinyXML) does")
        return b"<!--" + body.replace(b"-", b" ") + b"-->"

    out = _COMMENT.sub(fix_comment, data)
    tops = _top_level_elements(out)
    if len(tops) > 1 and b"<!DOCTYPE" not in _COMMENT.sub(b"", out):
        decl = _DECLARATION.match(out)
        cut = decl.end() if decl else 0
        out = out[:cut] + f"<{_WRAPPER}>".encode() + out[cut:] + f"</{_WRAPPER}>".encode()
        listed = ", ".join(f"<{t}> (line {ln})" for t, ln in tops)
        notes.append(f"{path}:{tops[1][1]}: {len(tops)} top-level elements, XML allows one: "
                     f"{listed}; UMANS (TinyXML) takes the first of the name it looks for")
    return out, notes


def _top_level_elements(data: bytes) -> list[tuple[str, int]]:
    """(tag, line) of the elements at depth 0, by a plain scan (comments already well-formed)."""
    tops, depth, k = [], 0, 0
    tag = re.compile(rb"<(/?)([A-Za-z_][\w.:-]*)[^>]*?(/?)>|<!--.*?-->|<\?.*?\?>"
                     rb"|<!\[CDATA\[.*?\]\]>", re.S)
    for m in tag.finditer(data, k):
        if m.group(2) is None:
            continue
        closing, name, empty = m.group(1), m.group(2).decode("utf-8", "replace"), m.group(3)
        if closing:
            depth -= 1
            continue
        if depth == 0:
            tops.append((name, _line_of(data, m.start())))
        if not empty:
            depth += 1
    return tops


def _sax(data: bytes, path: Path) -> _Builder:
    builder = _Builder(path)
    parser = DefusedExpatParser(forbid_dtd=True, forbid_entities=True, forbid_external=True)
    parser.setFeature(xml.sax.handler.feature_external_ges, False)
    parser.setFeature(xml.sax.handler.feature_external_pes, False)
    parser.setContentHandler(builder)
    parser.parse(io.BytesIO(data))
    return builder


def _parse(path: Path, want: tuple[str, ...] = ()) -> _Node:
    """The root element of ``path``; for a file with several top-level elements (UMANS
    tolerance), the first whose tag is in ``want``, else the first."""
    try:
        if not path.is_file():
            raise ScenarioError("not a regular file" if path.exists() else "file not found",
                                path=path)
        if path.stat().st_size > MAX_SCENARIO_BYTES:
            raise ScenarioError(f"{path.stat().st_size} bytes: larger than a scenario can be "
                                f"({MAX_SCENARIO_BYTES} bytes)", path=path)
        data = path.read_bytes()
    except OSError as exc:
        raise ScenarioError(f"cannot read file: {exc.strerror or exc}", path=path) from exc
    try:
        try:
            builder = _sax(data, path)
        except xml.sax.SAXParseException:
            fixed, notes = _umans_tolerant(data, path)
            if fixed == data:
                raise
            builder = _sax(fixed, path)  # what is still wrong is reported with its line
            for note in notes:
                warnings.warn(note, UmansFileWarning, stacklevel=2)
    except DefusedXmlException as exc:
        raise ScenarioError(f"refused hostile XML ({type(exc).__name__}: {exc})", path=path,
                            line=getattr(exc, "lineno", None)) from exc
    except xml.sax.SAXParseException as exc:
        raise ScenarioError(f"not well-formed XML: {exc.getMessage()}", path=path,
                            line=exc.getLineNumber()) from exc
    root = builder.root
    if root is None:
        raise ScenarioError("empty XML document", path=path)
    if root.tag == _WRAPPER:
        if not root.children:
            raise ScenarioError("empty XML document", path=path)
        root = next((c for c in root.children if c.tag in want), root.children[0])
    return root


# -- attribute helpers -----------------------------------------------------------------------
def _check_attrs(node: _Node, allowed) -> None:
    extra = sorted(set(node.attrib) - set(allowed))
    if extra:
        raise node.error(f"unknown attribute(s) {extra}; allowed: {sorted(allowed)}")


def _float(node: _Node, key: str, default=None, *, required=False, positive=False,
           nonnegative=False, bound=None):
    """A finite number (> 0 with ``positive``, >= 0 with ``nonnegative``, |v| <= ``bound``)."""
    if key not in node.attrib:
        if required:
            raise node.error(f"missing mandatory attribute '{key}'")
        return default
    try:
        v = float(node.attrib[key])
    except ValueError:
        raise node.error(f"attribute '{key}' = {node.attrib[key]!r} is not a number") from None
    if not np.isfinite(v) or (positive and v <= 0) or (nonnegative and v < 0):
        kind = "a positive" if positive else "a non-negative" if nonnegative else "a finite"
        raise node.error(f"attribute '{key}' = {node.attrib[key]!r} must be {kind} number")
    if bound is not None and abs(v) > bound:
        raise node.error(f"attribute '{key}' = {node.attrib[key]!r} lies beyond +-{bound:g}")
    return v


def _int(node: _Node, key: str, default=None, *, required=False):
    v = _float(node, key, None, required=required)
    if v is None:
        return default
    if v != int(v):
        raise node.error(f"attribute '{key}' = {node.attrib[key]!r} is not an integer")
    return int(v)


def _bool(node: _Node, key: str, default: bool) -> bool:
    if key not in node.attrib:
        return default
    v = node.attrib[key].strip().lower()
    if v in ("true", "1"):
        return True
    if v in ("false", "0"):
        return False
    raise node.error(f"attribute '{key}' = {node.attrib[key]!r} is not a boolean (true/false)")


def _choice(node: _Node, key: str, default: str, allowed) -> str:
    v = node.attrib.get(key, default)
    if v not in allowed:
        raise node.error(f"attribute '{key}' = {v!r} is not one of {list(allowed)}")
    return v


def _only_children(node: _Node, allowed) -> None:
    for c in node.children:
        if c.tag not in allowed:
            raise c.error(f"unknown element inside <{node.tag}>; allowed: {sorted(allowed)}")


def _xy(node: _Node) -> tuple[float, float]:
    _check_attrs(node, ("x", "y"))
    return (_float(node, "x", required=True, bound=MAX_COORDINATE_M),
            _float(node, "y", required=True, bound=MAX_COORDINATE_M))


# -- blocks ----------------------------------------------------------------------------------
def _block(node: _Node, tag: str, depth: int, includes: _Includes) -> _Node:
    """Resolve ``<Tag file="..."/>`` into the root element of the included file."""
    if "file" not in node.attrib:
        return node
    _check_attrs(node, ("file",))
    if node.children:
        raise node.error("an element with file= must not have children")
    if depth > _MAX_INCLUDE_DEPTH:
        raise node.error("too many nested includes")
    inc = includes.add(node, node.attrib["file"], "included file")
    root = _parse(inc, (tag,))
    if root.tag != tag:
        raise root.error(f"included file must have root <{tag}>")
    return _block(root, tag, depth + 1, includes)


_POLICY_ATTRS = ("id", "OptimizationMethod", "RelaxationTime", "ContactForceScale", "SamplingType",
                 "SamplingBase", "SamplingBaseDirection", "SamplingRadius", "SamplingAngle",
                 "SpeedSamples", "AngleSamples", "RandomSamples", "IncludeBaseAsSample")


# Cost-function parameters (by XML name, any function) that are durations, distances, masses or
# widths: negative (or zero) values make no sense and would make agents jitter in place.
_POSITIVE_COST_PARAMS = {"timeHorizon", "agentMass", "t_max", "d_max", "max_distance", "tau0",
                         "dt", "sigma", "sigmaTtca", "sigmaDca", "sigmaAngle_goal",
                         "sigmaSpeed_goal"}
_NON_NEGATIVE_COST_PARAMS = {"range", "timeHorizonObst", "maxNeighbors", "t_min", "R"}
_INTEGER_COST_PARAMS = {"maxNeighbors"}


def _cost_function(node: _Node, umans_bugs: bool):
    name = node.attrib.get("name")
    if name is None:
        raise node.error("missing mandatory attribute 'name'")
    cls = REGISTRY.get(name)
    if cls is None:
        raise node.error(f"unknown cost function {name!r}; known: {sorted(REGISTRY)}")
    allowed = cls.xml_params()
    _check_attrs(node, ("name",) + allowed)
    params = {k: _float(node, k, positive=k in _POSITIVE_COST_PARAMS,
                        nonnegative=k in _NON_NEGATIVE_COST_PARAMS)
              for k in node.attrib if k != "name"}
    for k in _INTEGER_COST_PARAMS & set(params):
        _int(node, k)
    try:
        return cls.from_xml(params, umans_bugs=umans_bugs)
    except (TypeError, ValueError) as exc:
        raise node.error(f"invalid parameters for {name}: {exc}") from exc


def _policy(node: _Node, umans_bugs: bool) -> Policy:
    _check_attrs(node, _POLICY_ATTRS)
    _only_children(node, ("costfunction",))
    pid = _int(node, "id", required=True)
    method = node.attrib.get("OptimizationMethod")
    if method not in OPTIMISATION_METHODS:
        raise node.error(f"OptimizationMethod = {method!r} must be one of "
                         f"{list(OPTIMISATION_METHODS)}")
    d = SamplingParameters()
    sampling = SamplingParameters(
        type=_choice(node, "SamplingType", d.type, SAMPLING_TYPES),
        base=_choice(node, "SamplingBase", d.base, SAMPLING_BASES),
        base_direction=_choice(node, "SamplingBaseDirection", d.base_direction,
                               SAMPLING_DIRECTIONS),
        radius=_choice(node, "SamplingRadius", d.radius, SAMPLING_RADII),
        angle_deg=_float(node, "SamplingAngle", d.angle_deg, positive=True, bound=360.0),
        speed_samples=_int(node, "SpeedSamples", d.speed_samples),
        angle_samples=_int(node, "AngleSamples", d.angle_samples),
        random_samples=_int(node, "RandomSamples", d.random_samples),
        include_base=_bool(node, "IncludeBaseAsSample", d.include_base),
    )
    for key in ("SpeedSamples", "AngleSamples", "RandomSamples"):
        if key in node.attrib and int(float(node.attrib[key])) < 1:
            raise node.error(f"attribute '{key}' must be ≥ 1")
    costs = tuple(_cost_function(c, umans_bugs) for c in node.children)
    if not costs:
        raise node.error(f"policy {pid} needs at least one <costfunction>")
    return Policy(id=pid, costs=costs, method=method, sampling=sampling,
                  relaxation_time_s=_float(node, "RelaxationTime", 0.0, nonnegative=True),
                  contact_force_scale=_float(node, "ContactForceScale", 5000.0, nonnegative=True))


_AGENT_ATTRS = ("id", "rad", "pref_speed", "max_speed", "max_acceleration", "remove_at_goal",
                "start_time", "mass")


def _agent(node: _Node, policies: dict[int, Policy]) -> AgentSpec:
    _check_attrs(node, _AGENT_ATTRS)
    _only_children(node, ("pos", "goal", "Policy", "color"))
    kids = {}
    for c in node.children:
        if c.tag in kids:
            raise c.error(f"duplicate <{c.tag}> in <Agent>")
        kids[c.tag] = c
    if "pos" not in kids:
        raise node.error("an <Agent> needs a <pos> element")
    if "Policy" not in kids:
        raise node.error("an <Agent> needs a <Policy id=.../> element")
    pol = kids["Policy"]
    _check_attrs(pol, ("id",))
    pid = _int(pol, "id", required=True)
    if pid not in policies:
        raise pol.error(f"policy id {pid} is not defined; defined: {sorted(policies)}")
    if "color" in kids:
        _check_attrs(kids["color"], ("r", "g", "b"))
    d = AgentSpec(position=(0.0, 0.0))
    return AgentSpec(
        position=_xy(kids["pos"]), goal=_xy(kids["goal"]) if "goal" in kids else None,
        policy_id=pid, id=_int(node, "id"),
        radius_m=_float(node, "rad", d.radius_m, positive=True, bound=MAX_COORDINATE_M),
        pref_speed=_float(node, "pref_speed", d.pref_speed, nonnegative=True),
        max_speed=_float(node, "max_speed", d.max_speed, nonnegative=True),
        max_acceleration=_float(node, "max_acceleration", d.max_acceleration, nonnegative=True),
        remove_at_goal=_bool(node, "remove_at_goal", d.remove_at_goal),
        start_time_s=_float(node, "start_time", d.start_time_s),
    )


def _obstacle(node: _Node) -> np.ndarray:
    _check_attrs(node, ())
    _only_children(node, ("Point",))
    if not node.children:
        raise node.error("an <Obstacle> needs at least one <Point>")
    return np.array([_xy(p) for p in node.children], dtype=np.float64)


def load_scenario_spec(path: str | Path, *, umans_bugs: bool = False,
                       symmetry_breaking_mps: float | None = None,
                       allow_outside_includes: bool = True) -> Scenario:
    """Parse a UMANS scenario file into a :class:`Scenario` (no simulation state).

    ε of the symmetry-breaking draw (``Scenario.symmetry_breaking_mps``, m/s): the argument when
    given, else the ``<Simulation symmetry_breaking="...">`` attribute (not UMANS's), else the
    default (0.01, 0 with ``umans_bugs``). ``allow_outside_includes=False`` refuses included
    files (``file=``, ``configPath``) outside the folder of ``path`` and its subfolders (the
    console and the pipeline do); ``Scenario.files`` lists every file read."""
    path = Path(path).resolve()
    includes = _Includes(path.parent, allow_outside_includes)
    includes.files.append(path)
    root = _parse(path, ("Simulation", "configPath"))
    for _ in range(_MAX_INCLUDE_DEPTH):
        if root.tag != "configPath":
            break
        _check_attrs(root, ("path",))
        if "path" not in root.attrib:
            raise root.error("missing mandatory attribute 'path'")
        target = includes.add(root, root.attrib["path"], "configPath target")
        root = _parse(target, ("Simulation", "configPath"))
    if root.tag != "Simulation":
        raise root.error("root element must be <Simulation> or <configPath>")
    _check_attrs(root, ("delta_time", "end_time", "symmetry_breaking"))
    _only_children(root, ("World", "Policies", "Agents"))
    dt = _float(root, "delta_time", required=True, positive=True)
    end = _float(root, "end_time", None, positive=True)
    if symmetry_breaking_mps is None:
        symmetry_breaking_mps = _float(root, "symmetry_breaking", None)
        if symmetry_breaking_mps is not None and symmetry_breaking_mps < 0:
            raise root.error("attribute 'symmetry_breaking' = "
                             f"{root.attrib['symmetry_breaking']!r} must be ≥ 0 (m/s)")
    tags = [c.tag for c in root.children]
    for t in set(tags):
        if tags.count(t) > 1:
            raise root.error(f"more than one <{t}> element")
    by_tag = {c.tag: c for c in root.children}
    if "World" not in by_tag:
        raise root.error("missing <World> element")
    wnode = by_tag["World"]
    _check_attrs(wnode, ("type", "width", "height"))
    _only_children(wnode, ("Obstacles",))
    kind = wnode.attrib.get("type", "Infinite").strip().lower()
    if kind not in ("infinite", "toric"):
        raise wnode.error(f"World type {wnode.attrib.get('type')!r} must be Infinite or Toric")
    if kind == "toric":
        world = World("toric", _float(wnode, "width", required=True, positive=True,
                                      bound=2 * MAX_COORDINATE_M),
                      _float(wnode, "height", required=True, positive=True,
                             bound=2 * MAX_COORDINATE_M))
    else:
        world = World()
    obstacles: list[np.ndarray] = []
    for onode in wnode.children:
        block = _block(onode, "Obstacles", 1, includes)
        _only_children(block, ("Obstacle",))
        obstacles += [_obstacle(o) for o in block.children]
    if "Policies" not in by_tag:
        raise root.error("missing <Policies> element: a simulation needs at least one policy")
    pblock = _block(by_tag["Policies"], "Policies", 1, includes)
    _only_children(pblock, ("Policy",))
    policies: dict[int, Policy] = {}
    for pn in pblock.children:
        p = _policy(pn, umans_bugs)
        if p.id in policies:
            raise pn.error(f"policy id {p.id} is defined twice")
        policies[p.id] = p
    if not policies:
        raise pblock.error("no <Policy> defined")
    agents: list[AgentSpec] = []
    if "Agents" in by_tag:
        ablock = _block(by_tag["Agents"], "Agents", 1, includes)
        _only_children(ablock, ("Agent",))
        seen: dict[int, _Node] = {}
        for an in ablock.children:
            a = _agent(an, policies)
            if a.id is not None:
                if a.id in seen:
                    raise an.error(f"agent id {a.id} is used twice")
                seen[a.id] = an
            agents.append(a)
    return Scenario(name=path.stem, dt_s=dt, end_time_s=end, world=world, policies=policies,
                    agents=tuple(agents), obstacles=tuple(obstacles), source=str(path),
                    umans_bugs=umans_bugs, symmetry_breaking_mps=symmetry_breaking_mps,
                    files=tuple(str(f) for f in dict.fromkeys(includes.files)))


def load_scenario(path: str | Path, *, seed: int = 0, threads: int = 1, umans_bugs: bool = False,
                  prevent_overlaps: bool = False, symmetry_breaking_mps: float | None = None,
                  allow_outside_includes: bool = True):
    """Read a UMANS scenario file and return a ready :class:`~crowdkit.sim.simulation.Simulation`.

    ``umans_bugs=True`` reproduces UMANS's known bugs in the cost functions (see each module) and
    its single-precision state (see ``simulation``);
    ``prevent_overlaps=True`` adds the engine's non-penetration projection (see ``simulation``);
    ``symmetry_breaking_mps``, ``allow_outside_includes``: see :func:`load_scenario_spec`.
    """
    from crowdkit.sim.simulation import Simulation

    spec = load_scenario_spec(path, umans_bugs=umans_bugs,
                              symmetry_breaking_mps=symmetry_breaking_mps,
                              allow_outside_includes=allow_outside_includes)
    try:
        return Simulation(spec, seed=seed, threads=threads, prevent_overlaps=prevent_overlaps)
    except InputError as exc:
        raise ScenarioError(str(exc), path=spec.source or path) from exc


def with_policy(scenario: Scenario, policy: Policy) -> Scenario:
    """The same scenario with every agent on ``policy`` (used to compare policies)."""
    agents = tuple(dataclasses.replace(a, policy_id=policy.id) for a in scenario.agents)
    return dataclasses.replace(scenario, policies={policy.id: policy}, agents=agents)
