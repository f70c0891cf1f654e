"""`pmk lab`: check a lab file, print the Turtle it compiles to, write the knowledge base's labs
back as a lab file, list them. Same shape as :mod:`commands`."""

from typing import Annotated

import typer

from pmk_cli.cli.commands import app
from pmk_cli.cli.options import KbOpt, PackagePathOpt, command, use_package_path

lab_app = typer.Typer(help="Labs: a workplace (robots, sensors, furniture, regions, classes, tasks) described in YAML.",
                      no_args_is_help=True)
app.add_typer(lab_app, name="lab")
FileArg = Annotated[str, typer.Argument(metavar="FILE", help="A lab file (YAML or JSON) or a bundled lab's name (ioc-lab); '-' reads standard input.")]


@lab_app.command("check")
@command
def lab_check(file: FileArg, package_path: PackagePathOpt = None):
    """Check a lab file: every problem at once, with line and key path (exit 2), or what it describes.

    Example: pmk lab check my-lab.yaml
    """
    from pmk_cli.lab.answers import check_lab

    use_package_path(package_path)
    return check_lab(file)


@lab_app.command("compile")
@command
def lab_compile(file: FileArg, package_path: PackagePathOpt = None):
    """Print the Turtle a lab file compiles to (the ontology's schema and instance layers).

    Example: pmk lab compile my-lab.yaml > my-lab.ttl
    """
    from pmk_cli.lab.answers import compile_file

    use_package_path(package_path)
    return compile_file(file)


@lab_app.command("export")
@command
def lab_export(kb: KbOpt = None):
    """Write the knowledge base's labs (lab files and OWL ones) as one lab file, on stdout.

    Asserting a scene with it in a new knowledge base gives the same answers.

    Example: pmk lab export > my-lab.yaml; pmk assert --kb new.kb --lab my-lab.yaml scene.yaml
    """
    from pmk_cli.lab.export import export_labs

    return export_labs(kb)


@lab_app.command("list")
@command
def lab_list(kb: KbOpt = None):
    """The labs and ontology files the knowledge base holds, and the bundled labs.

    Example: pmk lab list
    """
    from pmk_cli.lab.answers import list_labs

    return list_labs(kb)
