"""The thin command line: parse, call one core function, render. See `pmk --help`."""


from pmk_cli.cli import commands, planning  # noqa: F401 - planning registers its commands

app = commands.app


def main() -> None:
    app(prog_name="pmk")
