"""Parameters of the physics check: the ``[physics]`` section of ``pipeline.toml``.

The section's fields, defaults and bounds are defined once, on
:class:`~pipeline.config.PhysicsSettings`; the physics functions take that section.
:func:`physics_params` accepts the project's ``Settings`` (uses ``settings.physics``),
the section itself, a mapping of its fields or None (defaults), so the physics
functions can be called with any of them.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from pydantic import ValidationError

from pipeline.config import PhysicsSettings, validation_message
from pipeline.errors import ConfigError


def physics_params(settings: Any = None) -> PhysicsSettings:
    """Return the ``[physics]`` section from ``Settings``, the section, a mapping, or defaults.

    Parameters
    ----------
    settings : Settings, PhysicsSettings, mapping, other object or None
        A ``Settings`` (its ``physics``) or a ``PhysicsSettings`` is used as it is;
        from a mapping or another object, the keys / attributes named like
        ``PhysicsSettings`` fields are read (missing ones keep their defaults) and
        validated; None gives the defaults.

    Returns
    -------
    PhysicsSettings

    Raises
    ------
    ConfigError
        A value out of the section's bounds (one line naming the key).
    """
    if settings is None:
        return PhysicsSettings()
    section = getattr(settings, "physics", settings)
    if isinstance(section, PhysicsSettings):
        return section
    names = PhysicsSettings.model_fields
    if isinstance(section, Mapping):
        values = {k: v for k, v in section.items() if k in names}
    else:
        values = {k: getattr(section, k) for k in names if hasattr(section, k)}
    if "stiffnesses" in values:
        values["stiffnesses"] = [float(s) for s in values["stiffnesses"]]
    try:
        return PhysicsSettings.model_validate(values)
    except ValidationError as exc:
        raise ConfigError(validation_message(exc, PhysicsSettings.section_name)) from None


__all__ = ["PhysicsSettings", "physics_params"]
