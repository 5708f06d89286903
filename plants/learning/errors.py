"""Errors of :mod:`plants.learning` (all subclass :class:`plants.errors.PlantsError`).

Examples
--------
>>> from plants.learning.errors import ConfigError, LearningError
>>> issubclass(ConfigError, LearningError) and issubclass(ConfigError, ValueError)
True
"""

from __future__ import annotations

from ..errors import PlantsError

__all__ = ["ConfigError", "DatasetError", "LearningError", "ModelFileError"]


class LearningError(PlantsError):
    """Base class of the learning pipeline's input errors."""


class ConfigError(LearningError):
    """A configuration field is missing, unknown, of the wrong type or out of range."""


class DatasetError(LearningError):
    """A dataset file is missing, corrupted, truncated or inconsistent."""


class ModelFileError(LearningError):
    """A weights (``.npz``) or ONNX file is malformed or of the wrong shape."""
