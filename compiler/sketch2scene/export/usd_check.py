"""usd-core's own validation framework over an exported stage."""
from __future__ import annotations

from pathlib import Path


def usd_validation_errors(path: Path) -> list[str]:
    """Messages of every error reported by all registered pxr.UsdValidation validators."""
    from pxr import Usd, UsdValidation

    stage = Usd.Stage.Open(str(path))
    registry = UsdValidation.ValidationRegistry()
    context = UsdValidation.ValidationContext(registry.GetOrLoadAllValidators())
    return [f"{e.GetName()}: {e.GetMessage()}" for e in context.Validate(stage)
            if e.GetType() == UsdValidation.ValidationErrorType.Error]
