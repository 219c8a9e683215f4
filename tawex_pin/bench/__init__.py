"""Benchmarks of the package (issue 11); each module has ``run(quick) -> dict`` and a CLI."""
