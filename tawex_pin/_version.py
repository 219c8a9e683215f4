"""The package version (one place; read by the CLI, the URDF headers and the reports)."""

__version__ = "0.1.0"
