"""The errors highway-sumo raises on purpose: each names what is wrong and where."""


class HighwaySumoError(Exception):
    """Base class: an error a user can act on, printed without a traceback by the CLI."""


class ConfigError(HighwaySumoError, ValueError):
    """A configuration key is unknown, missing or out of range (the message names the key)."""


class SumoError(HighwaySumoError, RuntimeError):
    """SUMO is missing, refused the scenario, or a second simulation was asked for in one process."""
