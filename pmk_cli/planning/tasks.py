"""The task model (section 5.9): a Task made of ordered sub-tasks, each with the atomic
functions that carry it out and its preconditions and effects, all from the Action class of
the ontology (a step inherits them from its sub-task class by OWL RL)."""

from __future__ import annotations

from pmk_cli.errors import NotFoundError
from pmk_cli.results import Result, Table
from pmk_cli.storage import terms as t
from pmk_cli.storage.reader import KB, opened
from pmk_cli.world.model import World

TASK, SUBTASK = t.pmk("Task"), t.pmk("SubTask")


def query_task(path: KB, task: str) -> Result:
    with opened(path) as reader:
        world = World.of(reader)
        v = world.view
        term = world.resolve(task, "task")
        if TASK not in v.types(term):
            tasks = sorted(t.local_name(s) for _, s in world.store.subjects(t.TYPE, TASK))
            raise NotFoundError(f"'{task}' is not a task", hint=f"tasks: {', '.join(tasks) or 'none'}")
        steps = []
        for s in v.values(term, t.pmk("hasSubTask")):
            order = v.number(s, t.pmk("order"))
            kinds = [c for c in v.asserted_types(s) if c != SUBTASK]
            steps.append({"subtask": t.local_name(s), "order": int(order) if order is not None else None,
                          "type": v.label(kinds[0]) if kinds else None,
                          "atomic_functions": sorted(t.local_name(f) for f in v.values(s, t.pmk("hasAtomicFunction"))),
                          "preconditions": sorted(str(t.value(p)) for p in v.values(s, t.pmk("precondition"))),
                          "effects": sorted(str(t.value(e)) for e in v.values(s, t.pmk("effect")))})
        label = v.label(term)
        target = v.value(term, t.pmk("targetClass"))
    steps.sort(key=lambda s: (s["order"] is None, s["order"] or 0, s["subtask"]))
    data = {"task": t.local_name(term), "label": label, "target": t.local_name(target) if target else None, "subtasks": steps}
    rows = [[s["order"], s["subtask"], s["type"], s["atomic_functions"], " ".join(s["preconditions"]) or None,
             " ".join(s["effects"]) or None] for s in steps]
    table = Table(["#", "subtask", "type", "atomic functions", "preconditions", "effects"], rows, title=f"task {data['task']}: {label}")
    return Result(data, [table])
