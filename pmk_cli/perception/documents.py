"""YAML as pmk reads it: scene files, ROS echo dumps and lab files share one loader.

libyaml's parser where PyYAML has it (4x faster on a 10,000-object scene), with the safe
constructors either way: only plain scalars, lists and mappings are built (`!!python/...` is
refused). Numbers and booleans follow YAML 1.2, as users write them: PyYAML's YAML 1.1 resolver reads
`1e3`, `1.0e3` and `1e-3` as strings (it wants a point and a signed exponent), and `on`, `yes`,
`off`, `no` as booleans; a user who wrote a number meant a number, and `on:` is a key.
"""

from __future__ import annotations

import functools
import re

# YAML 1.2's core-schema float, and .inf/.nan (which the checks after loading refuse by name)
FLOAT_12 = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^[-+]?\.(inf|Inf|INF)$|^\.(nan|NaN|NAN)$")


BOOL_12 = re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$")


@functools.cache
def loader(strict: bool = True) -> type:
    """A safe YAML loader class; ``strict`` refuses duplicate keys and non-scalar keys (scene and
    lab files: a key written twice is a mistake), which echo dumps do not need."""
    import yaml

    class Loader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):  # type: ignore[misc]
        pass

    # YAML 1.2's booleans are true and false only: YAML 1.1's yes/no/on/off are words (a lab's
    # region is `on: mainTable`, not True: mainTable)
    Loader.yaml_implicit_resolvers = {first: [(tag, rx) for tag, rx in resolvers if tag != "tag:yaml.org,2002:bool"]
                                      for first, resolvers in Loader.yaml_implicit_resolvers.items()}
    Loader.add_implicit_resolver("tag:yaml.org,2002:bool", BOOL_12, list("tTfF"))
    Loader.add_implicit_resolver("tag:yaml.org,2002:float", FLOAT_12, list("-+0123456789."))
    if strict:
        def mapping(loader: yaml.SafeLoader, node: yaml.MappingNode, deep: bool = False) -> dict[object, object]:
            seen = set()
            for key_node, _ in node.value:
                key = loader.construct_object(key_node, deep=deep)
                if isinstance(key, (list, dict)):
                    raise yaml.constructor.ConstructorError(None, None, "a mapping key must be a plain value", key_node.start_mark)
                if key in seen:
                    raise yaml.constructor.ConstructorError(None, None, f"duplicate key '{key}'", key_node.start_mark)
                seen.add(key)
            return yaml.constructor.SafeConstructor.construct_mapping(loader, node, deep)

        Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, mapping)
    return Loader


def kind(value: object) -> str:
    """A value as an error message names it: null, true, a mapping, a list, 'text', 3.5."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return f"a list of {len(value)}" if value else "an empty list"
    if isinstance(value, str):
        return f"'{value}'"
    return repr(value)
