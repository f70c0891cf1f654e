"""Every bad input of scene-format.md: exit 2, one message naming file, object and field, and
the knowledge base byte for byte as it was."""

import pytest

GOOD = "  - {id: cup9, class: Cup, pose: {position: [0.4, 0.45, 0.1]}}\n"
CASES = {
    "not yaml": ("pmk: 1\nobjects: [\n", "not valid YAML"),
    "not json": ('{"pmk": 1, "objects": [}', "not valid JSON"),
    "pmk missing": ("objects: []\n", "field 'pmk': missing"),
    "pmk true": ("pmk: true\nobjects: []\n", "must be the integer 1"),
    "pmk string": ('pmk: "1"\nobjects: []\n', "must be the integer 1"),
    "pmk 2": ("pmk: 2\nobjects: []\n", "must be the integer 1"),
    "objects missing": ("pmk: 1\n", "field 'objects': missing"),
    "objects not a list": ("pmk: 1\nobjects: {a: 1}\n", "field 'objects': must be a list"),
    "id missing": ("pmk: 1\nobjects:\n  - {class: Cup, pose: {position: [0, 0, 0]}}\n", "objects[0], field 'id': missing"),
    "id malformed": ("pmk: 1\nobjects:\n  - {id: 9cup, class: Cup, pose: {position: [0, 0, 0]}}\n", "is not an id"),
    "id duplicated": ("pmk: 1\nobjects:\n" + GOOD + GOOD, "duplicated"),
    "unknown class": ("pmk: 1\nobjects:\n  - {id: c, class: Cupp, pose: {position: [0, 0, 0]}}\n", "unknown class 'Cupp' (did you mean 'Cup'?)"),
    "robot class": ("pmk: 1\nobjects:\n  - {id: c, class: YuMi, pose: {position: [0, 0, 0]}, size: [1, 1, 1]}\n", "not in the WSubject branch"),
    "region class": ("pmk: 1\nobjects:\n  - {id: c, class: PlacementRegion, pose: {position: [0, 0, 0]}, size: [1, 1, 1]}\n", "not in the WSubject branch"),
    "abstract class": ("pmk: 1\nobjects:\n  - {id: c, class: Pose, pose: {position: [0, 0, 0]}, size: [1, 1, 1]}\n", "not in the WSubject branch"),
    "id of an arm": ("pmk: 1\nobjects:\n  - {id: yumi_left_arm, class: Cup, pose: {position: [0, 0, 0]}}\n", "already names a robot or a part of one (YuMiArm)"),
    "position two numbers": ("pmk: 1\nobjects:\n  - {id: c, class: Cup, pose: {position: [0, 0]}}\n", "field 'pose.position': must be a list of 3 numbers"),
    "position nan": ("pmk: 1\nobjects:\n  - {id: c, class: Cup, pose: {position: [0, .nan, 0]}}\n", "not finite"),
    "position inf json": ('{"pmk": 1, "objects": [{"id": "c", "class": "Cup", "pose": {"position": [0, Infinity, 0]}}]}', "NaN and infinity"),
    "position string": ("pmk: 1\nobjects:\n  - {id: c, class: Cup, pose: {position: [0, '0.4', 0]}}\n", "numbers are never quoted"),
    "position bool": ("pmk: 1\nobjects:\n  - {id: c, class: Cup, pose: {position: [0, true, 0]}}\n", "is a boolean, not a number"),
    "quaternion three": ("pmk: 1\nobjects:\n  - {id: c, class: Cup, pose: {position: [0, 0, 0], orientation: [0, 0, 1]}}\n", "list of 4 numbers"),
    "quaternion norm": ("pmk: 1\nobjects:\n  - {id: c, class: Cup, pose: {position: [0, 0, 0], orientation: [0, 0, 0, 2]}}\n", "norm is 2"),
    "orientation and rpy": ("pmk: 1\nobjects:\n  - {id: c, class: Cup, pose: {position: [0, 0, 0], orientation: [0, 0, 0, 1], rpy: [0, 0, 0]}}\n", "not both"),
    "size negative": ("pmk: 1\nobjects:\n  - {id: c, class: Cup, pose: {position: [0, 0, 0]}, size: [0.1, -1, 0.1]}\n", "field 'size': -1 is not positive"),
    "mass zero": ("pmk: 1\nobjects:\n  - {id: c, class: Cup, pose: {position: [0, 0, 0]}, mass: 0}\n", "field 'mass': 0 is not positive"),
    "mass string": ("pmk: 1\nobjects:\n  - {id: c, class: Cup, pose: {position: [0, 0, 0]}, mass: '0.4'}\n", "numbers are never quoted"),
    "unknown key": ("pmk: 1\nobjects:\n  - {id: c, class: Cup, pose: {positon: [0, 0, 0]}}\n", "unknown key 'positon' (did you mean 'position'?)"),
    "pose missing": ("pmk: 1\nobjects:\n  - {id: c, class: Cup}\n", "field 'pose': missing"),
    "no default size": ("pmk: 1\nobjects:\n  - {id: c, class: Artifact, pose: {position: [0, 0, 0]}}\n", "has no default size"),
    "class missing unknown id": ("pmk: 1\nobjects:\n  - {id: newthing, pose: {position: [0, 0, 0]}}\n", "not known to the knowledge base"),
    "python tag": ("pmk: 1\nobjects: !!python/object/apply:os.system ['true']\n", "not valid YAML"),
    "unknown frame": ("pmk: 1\nframe: nowhere\nobjects: []\n", "unknown frame 'nowhere'"),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_bad_scene_is_refused_and_kb_untouched(run, tmp_path, case, scene_file):
    run("assert", scene_file("serve-wineglass"))
    before = run.kb.read_bytes()
    text, expected = CASES[case]
    path = tmp_path / ("scene.json" if text.startswith("{") else "scene.yaml")
    path.write_text(text)
    result = run("assert", str(path))
    assert result.exit_code == 2, result.output
    assert expected in result.stderr, result.stderr
    assert str(path) in result.stderr
    assert "Traceback" not in result.stderr and result.stdout == ""
    assert run.kb.read_bytes() == before


def test_every_problem_is_listed(run, tmp_path):
    path = tmp_path / "many.yaml"
    path.write_text("pmk: 1\nobjects:\n  - {id: a, class: Cupp, pose: {position: [0, 0]}}\n"
                    "  - {id: b, class: Cup, pose: {position: [0, 0, 0]}, mass: -1}\n")
    result = run("assert", str(path))
    assert result.exit_code == 2
    assert "object 'a', field 'pose.position'" in result.stderr
    assert "object 'b', field 'mass'" in result.stderr


def test_file_over_the_size_limit(run, tmp_path):
    path = tmp_path / "big.yaml"
    path.write_text("pmk: 1\nobjects: []\n" + "#" * 200 + "\n")
    result = run("assert", str(path), "--max-bytes", "100")
    assert result.exit_code == 2 and "100-byte limit" in result.stderr


def test_a_failed_first_assert_creates_no_kb(tmp_path):
    from conftest import Run

    path = tmp_path / "bad.yaml"
    path.write_text("pmk: 1\nobjects:\n  - {id: a, class: Cupp, pose: {position: [0, 0, 0]}}\n")
    run = Run(tmp_path / "new.kb")
    assert run("assert", str(path)).exit_code == 2
    assert not (tmp_path / "new.kb").exists()
    assert list(tmp_path.iterdir()) == [path]
