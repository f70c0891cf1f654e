"""pmk: Perception and Manipulation Knowledge for robot manipulation planning.

The package is split in two: :mod:`pmk_cli.core` is the knowledge base and its reasoning
families (pure Python, no CLI library), :mod:`pmk_cli.cli` is the thin Typer front end.
"""

__version__ = "0.1.0"
