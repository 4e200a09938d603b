"""A user's robot model file, ready for Drake's Parser: the record the io layer prepares
(:func:`drake_tail.io.model_import.prepare_model`) and the Drake layer parses
(:mod:`drake_tail.drake.robot_model`).

A URDF arrives as ``text`` with its vendor quirks repaired and every mesh filename made absolute
(so Drake parses it from a string); an SDF or MJCF file is parsed from ``filename`` with the
package paths. Numpy-free, Drake-free: plain data.
"""

from dataclasses import dataclass, field

__all__ = ["MODEL_FORMATS", "ModelSource"]

#: File suffix -> Drake Parser file type.
MODEL_FORMATS = {".urdf": "urdf", ".sdf": "sdf", ".xml": "xml"}


@dataclass(frozen=True)
class ModelSource:
    """One model file to parse.

    Attributes:
        filename: the model file's absolute path (named in every error and warning).
        format: ``"urdf"``, ``"sdf"`` or ``"xml"`` (MJCF), Drake's file types.
        text: the URDF after the quirk repairs (``None``: parse ``filename`` as it is).
        packages: ``(name, directory)`` pairs for Drake's PackageMap (``package://`` URLs).
        warnings: what the preparation repaired or noticed (each names the link or line).
    """

    filename: str
    format: str
    text: "str | None" = None
    packages: tuple = ()
    warnings: tuple = field(default_factory=tuple)
