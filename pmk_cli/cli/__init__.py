"""The thin command line: parse, call one core function, render. See `pmk --help`."""


from pmk_cli.cli import commands

app = commands.app


def main() -> None:
    app(prog_name="pmk")
