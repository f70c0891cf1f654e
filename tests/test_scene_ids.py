"""Scene ids the ontology already names (issue 29): an individual only a user's classes type
(directly, through a domain or range, a hasValue class or an allValuesFrom) may become a scene
object; a robot, arm, sensor or region may not, and the refusal names its class; a user class
disjoint with the scene's is an inconsistency, reported, not a refusal."""

import json

from conftest import PREFIXES, Run

USER = PREFIXES + """@prefix ex: <https://example.org/ids#> .
ex:Gadget a owl:Class . ex:Holder a owl:Class . ex:Widget a owl:Class .
ex:thing1 a ex:Gadget .
ex:holds a owl:ObjectProperty ; rdfs:domain ex:Holder ; rdfs:range ex:Gadget .
ex:rack ex:holds ex:thing2 .
ex:Red a owl:Class ; owl:equivalentClass [ a owl:Restriction ; owl:onProperty ex:colour ; owl:hasValue ex:red ] .
ex:thing3 ex:colour ex:red .
ex:Crate a owl:Class ; rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:holds ; owl:allValuesFrom ex:Widget ] .
ex:crate1 a ex:Crate ; ex:holds ex:thing4 .
ex:Lidar rdfs:subClassOf pmk:Sensor . ex:lidar1 a ex:Lidar .
ex:drives a owl:ObjectProperty ; rdfs:domain pmk:Robot . ex:bot ex:drives ex:thing1 .
"""
DISJOINT = PREFIXES + """@prefix ex: <https://example.org/ids#> .
ex:Gadget a owl:Class ; owl:disjointWith ioc:Cup . ex:thing1 a ex:Gadget .
"""


def _scene(tmp_path, name: str, ids: list[str], cls: str | None = "Cup") -> str:
    lines = [f"  - {{id: {i}, {f'class: {cls}, ' if cls else 'size: [0.1, 0.1, 0.1], '}pose: {{position: [{0.1 * k:.1f}, 0.45, 0.1]}}}}"
             for k, i in enumerate(ids)]
    path = tmp_path / name
    path.write_text("pmk: 1\nobjects:\n" + "\n".join(lines) + "\n")
    return str(path)


def test_ids_a_users_classes_type_are_scene_objects(kb, tmp_path):
    onto = tmp_path / "user.ttl"
    onto.write_text(USER)
    run = Run(kb)
    ids = ["rack", "thing1", "thing2", "thing3", "thing4"]  # direct, domain, range, hasValue, allValuesFrom
    result = run("assert", "--ontology", str(onto), _scene(tmp_path, "things.yaml", ids), "--json")
    assert result.exit_code == 0, result.output
    assert json.loads(result.stdout)["asserted"] == ids and json.loads(result.stdout)["inconsistencies"] == []
    classes = run.json("query", "features", "thing1")["classes"]
    assert "Cup" in classes and "Gadget" in classes
    assert {"Red", "Widget"} <= set(run.json("query", "features", "thing3")["classes"]) | set(run.json("query", "features", "thing4")["classes"])


def test_robots_arms_sensors_and_regions_are_refused_by_their_class(kb, tmp_path):
    onto = tmp_path / "user.ttl"
    onto.write_text(USER)
    run = Run(kb)
    assert run("assert", "--ontology", str(onto)).exit_code == 0
    before = kb.read_bytes()
    result = run("assert", _scene(tmp_path, "taken.yaml", ["yumi", "yumi_left_arm", "fixedCam", "PR1", "lidar1", "bot"]))
    assert result.exit_code == 2, result.output
    for name, kind in [("yumi", "a robot or a part of one (YuMi)"), ("yumi_left_arm", "a robot or a part of one (YuMiArm)"),
                       ("fixedCam", "a sensor (Camera2D)"), ("PR1", "a region (PlacementRegion)"), ("lidar1", "a sensor (Lidar)"),
                       ("bot", "a robot or a part of one (Robot)")]:  # a domain's class, never "()"
        assert f"object '{name}', field 'id': '{name}' already names {kind}, which is ontology knowledge, not a scene object; " \
               "choose another id" in result.stderr, result.stderr
    assert "()" not in result.stderr and "Traceback" not in result.stderr
    assert kb.read_bytes() == before


def test_an_id_known_only_by_a_users_class_needs_a_class(kb, tmp_path):
    onto = tmp_path / "user.ttl"
    onto.write_text(USER)
    before_onto = Run(kb)("assert", "--ontology", str(onto))
    assert before_onto.exit_code == 0
    before = kb.read_bytes()
    result = Run(kb)("assert", _scene(tmp_path, "bare.yaml", ["thing1"], cls=None))
    assert result.exit_code == 2
    assert "object 'thing1', field 'class': missing, and 'thing1' is known to the knowledge base as Gadget, " \
           "not as an object of the WSubject branch; say what it is (class: Cup, say)" in result.stderr
    assert kb.read_bytes() == before


def test_a_user_class_disjoint_with_the_scenes_is_an_inconsistency(kb, tmp_path):
    onto = tmp_path / "disjoint.ttl"
    onto.write_text(DISJOINT)
    run = Run(kb)
    scene = _scene(tmp_path, "thing.yaml", ["thing1"])
    before = kb.read_bytes()
    refused = run("assert", "--ontology", str(onto), scene, "--refuse-inconsistent")
    assert refused.exit_code == 2 and kb.read_bytes() == before
    result = run("assert", "--ontology", str(onto), scene, "--json")
    assert result.exit_code == 0, result.output
    message = "cax-dw: thing1 is a member of the disjoint classes Gadget and Cup"
    assert f"warning: {message}" in result.stderr
    assert json.loads(result.stdout)["inconsistencies"] == [{"rule": "cax-dw", "message": message, "nodes": ["thing1", "Gadget", "Cup"],
                                                           "part": "scenes"}]
