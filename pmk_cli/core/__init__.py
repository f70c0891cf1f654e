"""The pmk core: knowledge base, reasoning and queries. Never imports Typer or rich."""
