from pmk_cli.cli import main

main()
