"""The errors highway-sumo raises on purpose: each names what is wrong and where."""


class HighwaySumoError(Exception):
    """Base class: an error a user can act on, printed without a traceback by the CLI."""


class ConfigError(HighwaySumoError, ValueError):
    """A configuration key is unknown, missing or out of range (the message names the key)."""


class ArgumentError(ConfigError):
    """A function's argument is out of range. The message names the argument as the function does
    (``workers=0: ...``); the command line, whose flags carry the same names, says ``--workers 0: ...``."""

    def __init__(self, argument: str, value, reason: str):
        self.argument, self.value, self.reason = argument, value, reason
        super().__init__(f"{argument}={value}: {reason}")

    def as_flag(self) -> str:
        return f"--{self.argument.replace('_', '-')} {self.value}: {self.reason}"


class SumoError(HighwaySumoError, RuntimeError):
    """SUMO is missing, refused the scenario, or a second simulation was asked for in one process."""
