"""The error the environment raises for settings it cannot use."""


class EnvSettingsError(ValueError):
    """Env or command settings that cannot be used (an unknown reward, a push force without a push time, a
    negative gain); the message is one line."""
